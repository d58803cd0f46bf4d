# The CBC seam, shared by the planner library and the solver worker (built once).
add_library(uavrhc_cbc_core OBJECT
  internal/cbc_in_process.cpp
  internal/milp_wire.cpp
  milp_model.cpp)
target_include_directories(uavrhc_cbc_core PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(uavrhc_cbc_core PRIVATE PkgConfig::CBC)
target_compile_features(uavrhc_cbc_core PRIVATE cxx_std_17)
uavrhc_set_warnings(uavrhc_cbc_core)

uavrhc_add_library(planner
  SOURCES
    city_generator.cpp
    closed_loop.cpp
    cost.cpp
    disturbed_plant.cpp
    internal/adaptive.cpp
    internal/cbc_in_process.h
    internal/cbc_solver.cpp
    internal/cbc_worker_solver.cpp
    internal/cbc_worker_solver.h
    internal/cost_to_go.cpp
    internal/defaults.cpp
    internal/json_field.cpp
    internal/avoidance_boxes.cpp
    internal/horizon_problem.cpp
    internal/horizon_readback.cpp
    internal/reachable_sets.cpp
    internal/robust_margins.cpp
    internal/terminal_tie.cpp
    internal/limit_polytope.cpp
    internal/milp_wire.h
    internal/receding_horizon.cpp
    internal/terminal_target.cpp
    min_steps.cpp
    planner.cpp
    scene.cpp
    scene_file.cpp
    strategy.cpp
  HEADERS
    city_generator.h
    closed_loop.h
    cost.h
    disturbance.h
    disturbed_plant.h
    milp_model.h
    milp_solver.h
    min_steps.h
    planner.h
    planner_settings.h
    planner_types.h
    scene.h
    scene_limits.h
    strategy.h
    termination.h
  PUBLIC_DEPS uavrhc::world Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::CBC nlohmann_json::nlohmann_json fmt::fmt)
target_sources(uavrhc_planner PRIVATE $<TARGET_OBJECTS:uavrhc_cbc_core>)

# The solver worker (not a user command): in the build tree at libexec/uavrhc/, installed to
# <prefix>/libexec/uavrhc/; the library looks in both (and beside <prefix>/bin programs).
add_executable(uavrhc-solver-worker internal/solver_worker_main.cpp
                                    $<TARGET_OBJECTS:uavrhc_cbc_core>
                                    $<TARGET_OBJECTS:uavrhc_fd_io>)
target_include_directories(uavrhc-solver-worker PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(uavrhc-solver-worker PRIVATE PkgConfig::CBC)
uavrhc_set_warnings(uavrhc-solver-worker)
set_target_properties(uavrhc-solver-worker PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/libexec/uavrhc)
install(TARGETS uavrhc-solver-worker RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/uavrhc)
add_dependencies(uavrhc_planner uavrhc-solver-worker)
set_source_files_properties(internal/cbc_solver.cpp PROPERTIES COMPILE_DEFINITIONS
  "UAVRHC_BUILD_SOLVER_WORKER=\"${PROJECT_BINARY_DIR}/libexec/uavrhc/uavrhc-solver-worker\";UAVRHC_INSTALLED_SOLVER_WORKER=\"${CMAKE_INSTALL_FULL_LIBEXECDIR}/uavrhc/uavrhc-solver-worker\"")
