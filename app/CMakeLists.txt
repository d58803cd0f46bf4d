find_package(SQLite3 REQUIRED)
# The parts more than one program uses (uavrhc, uavrhc-ompl, the fuzz harnesses of tests/fuzz
# and the benchmarks, which record runs and solves with report.cpp's serializer), compiled
# once: a static library, so that each program takes only what it calls. Internal: not
# installed.
add_library(uavrhc_app_core STATIC names.cpp output_stage.cpp ompl_args.cpp report.cpp
                                   sweep_plan.cpp internal/sweep_files.cpp
                                   internal/verification_json.cpp)
target_include_directories(uavrhc_app_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uavrhc_app_core PUBLIC uavrhc::planner uavrhc::world CLI11::CLI11 fmt::fmt
                                             nlohmann_json::nlohmann_json)
uavrhc_set_warnings(uavrhc_app_core)

# The uavrhc program as a library (cli_main, app/cli.h): the program is its main(), and a test
# builds a uavrhc with a strategy of its own registered (tests/app/test_strategy_main.cpp).
add_library(uavrhc_cli STATIC cli.cpp figures.cpp viewer_output.cpp preflight.cpp
                              sweep_collect.cpp sweep_run.cpp internal/sqlite_db.cpp)
target_link_libraries(uavrhc_cli PUBLIC uavrhc_app_core uavrhc::planner uavrhc::render
                                        uavrhc::world CLI11::CLI11 fmt::fmt
                                        nlohmann_json::nlohmann_json SQLite::SQLite3)
target_include_directories(uavrhc_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(uavrhc_cli PRIVATE
  UAVRHC_SWEEP_SNAKEFILE="${PROJECT_SOURCE_DIR}/workflows/sweep.smk")
uavrhc_set_warnings(uavrhc_cli)

add_executable(uavrhc main.cpp)
target_link_libraries(uavrhc PRIVATE uavrhc_cli)
uavrhc_set_warnings(uavrhc)
install(TARGETS uavrhc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The OMPL peer (issue 14), built when Debian's libompl-dev (1.5.2) is found. OMPL's config
# sets variables, not targets; its headers stay in this one program. Only libompl itself is
# linked: the config also lists libboost_serialization.so, a file of libboost-serialization-dev,
# which libompl-dev does not pull in (libompl.so links the Boost runtime itself).
find_package(ompl QUIET)
if(OMPL_FOUND)
  list(GET OMPL_LIBRARIES 0 _ompl_library)
  add_executable(uavrhc_ompl ompl_peer.cpp)
  set_target_properties(uavrhc_ompl PROPERTIES OUTPUT_NAME uavrhc-ompl)
  target_include_directories(uavrhc_ompl PRIVATE ${PROJECT_SOURCE_DIR})
  target_include_directories(uavrhc_ompl SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(uavrhc_ompl PRIVATE uavrhc_app_core uavrhc::planner uavrhc::world
                                            CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                                            ${_ompl_library})
  uavrhc_set_warnings(uavrhc_ompl)
  install(TARGETS uavrhc_ompl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  message(STATUS "OMPL ${OMPL_VERSION}: building uavrhc-ompl")
else()
  message(STATUS "OMPL not found: uavrhc-ompl not built (Debian: libompl-dev)")
endif()
