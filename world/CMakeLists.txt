# Reads, writes and waits retried across signals: the world library, the mesh reader and the
# planner's solver worker (planner/CMakeLists.txt) each take these objects (compiled once).
add_library(uavrhc_fd_io OBJECT internal/fd_io.cpp)
target_include_directories(uavrhc_fd_io PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_features(uavrhc_fd_io PRIVATE cxx_std_17)
uavrhc_set_warnings(uavrhc_fd_io)

uavrhc_add_library(world
  SOURCES
    collision_check.cpp
    cover_bound.cpp
    cover_measure.cpp
    file_io.cpp
    flight_limits.cpp
    footprint_cover.cpp
    free_points.cpp
    internal/contained_boxes.cpp
    internal/cover_columns.cpp
    internal/cover_greedy.cpp
    internal/gltf_reader.cpp
    internal/helper_process.cpp
    internal/json_limits.cpp
    internal/mesh_wire.cpp
    internal/obstacle_index.cpp
    internal/solid_bounds.cpp
    kinematics.cpp
    mesh.cpp
    mesh_import.cpp
    obstacle_boxes.cpp
    solidity.cpp
    terrain.cpp
    trajectory.cpp
    vertex_weld.cpp
  HEADERS
    collision_check.h
    cover_bound.h
    cover_measure.h
    enum_names.h
    error.h
    file_io.h
    flight_limits.h
    footprint_cover.h
    free_points.h
    kinematics.h
    mesh.h
    mesh_import.h
    mission.h
    obstacle_boxes.h
    parabola.h
    solidity.h
    terrain.h
    trajectory.h
    turned_box.h
    vertex_weld.h
    world.h
    xy_grid.h
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt fcl ccd)
target_sources(uavrhc_world PRIVATE $<TARGET_OBJECTS:uavrhc_fd_io>)

# The mesh reader (not a user command): assimp in its own process, run by import_mesh per file
# (world/internal/mesh_reader_main.cpp). In the build tree at libexec/uavrhc/, installed to
# <prefix>/libexec/uavrhc/; import_mesh looks in both (and beside <prefix>/bin programs).
add_executable(uavrhc-mesh-reader internal/mesh_reader_main.cpp internal/mesh_wire.cpp
                                  $<TARGET_OBJECTS:uavrhc_fd_io>)
target_include_directories(uavrhc-mesh-reader PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(uavrhc-mesh-reader PRIVATE assimp::assimp Eigen3::Eigen)
uavrhc_set_warnings(uavrhc-mesh-reader)
set_target_properties(uavrhc-mesh-reader PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/libexec/uavrhc)
install(TARGETS uavrhc-mesh-reader RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/uavrhc)
add_dependencies(uavrhc_world uavrhc-mesh-reader)
set_source_files_properties(mesh_import.cpp PROPERTIES COMPILE_DEFINITIONS
  "UAVRHC_BUILD_MESH_READER=\"${PROJECT_BINARY_DIR}/libexec/uavrhc/uavrhc-mesh-reader\";UAVRHC_INSTALLED_MESH_READER=\"${CMAKE_INSTALL_FULL_LIBEXECDIR}/uavrhc/uavrhc-mesh-reader\"")
