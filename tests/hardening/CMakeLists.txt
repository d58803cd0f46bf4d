# Issue 13: hostile inputs (library level and end to end through the uavrhc program).
uavrhc_add_test(hardening_test SOURCES hardening_test.cpp
  LIBS uavrhc::planner uavrhc::world nlohmann_json::nlohmann_json)
uavrhc_add_test(hardening_cli_test SOURCES hardening_cli_test.cpp
  LIBS uavrhc::planner uavrhc::world nlohmann_json::nlohmann_json)
target_compile_definitions(hardening_cli_test PRIVATE UAVRHC_EXE="$<TARGET_FILE:uavrhc>")
add_dependencies(hardening_cli_test uavrhc)
# Issue 34, the world's items (covers, terrain, meshes, trajectories, verification).
uavrhc_add_test(world_hardening_test SOURCES world_hardening_test.cpp
  LIBS uavrhc::planner uavrhc::world nlohmann_json::nlohmann_json)
uavrhc_add_test(world_hardening_cli_test SOURCES world_hardening_cli_test.cpp
  LIBS uavrhc::world nlohmann_json::nlohmann_json)
target_compile_definitions(world_hardening_cli_test PRIVATE UAVRHC_EXE="$<TARGET_FILE:uavrhc>")
add_dependencies(world_hardening_cli_test uavrhc)
uavrhc_add_test(thread_test SOURCES thread_test.cpp LIBS uavrhc::planner uavrhc::world)
find_package(Threads REQUIRED)
target_link_libraries(thread_test PRIVATE Threads::Threads)
# Issue 12: the solver worker (deadlines, crashes, the wire format).
uavrhc_add_test(solver_worker_test SOURCES solver_worker_test.cpp LIBS uavrhc::planner)
find_package(Threads REQUIRED)
target_link_libraries(solver_worker_test PRIVATE Threads::Threads)
