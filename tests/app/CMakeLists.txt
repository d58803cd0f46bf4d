# End-to-end tests of the uavrhc program: exit codes, output files, error messages.
uavrhc_add_test(app_cli_test SOURCES cli_test.cpp LIBS uavrhc::planner uavrhc::world nlohmann_json::nlohmann_json)
target_compile_definitions(app_cli_test PRIVATE UAVRHC_EXE="$<TARGET_FILE:uavrhc>")
add_dependencies(app_cli_test uavrhc)

# The installed CMake package: find_package(uavrhc) from a consumer project.
add_test(NAME install_consumer_find_package
         COMMAND ${PROJECT_SOURCE_DIR}/tests/consumer/run_consumer_test.sh
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_consumer_find_package PROPERTIES TIMEOUT 600)

# `uavrhc boxes` bounds, defects and --at-z (issue 11).
uavrhc_add_test(app_boxes_cli_test SOURCES boxes_cli_test.cpp LIBS uavrhc::planner uavrhc::world nlohmann_json::nlohmann_json)
target_compile_definitions(app_boxes_cli_test PRIVATE UAVRHC_EXE="$<TARGET_FILE:uavrhc>")
add_dependencies(app_boxes_cli_test uavrhc)

# A uavrhc with a strategy defined only in a test file (issue 31), in a folder of its own so
# that the sweeps it plans run it.
add_executable(uavrhc_with_test_strategy test_strategy_main.cpp)
target_link_libraries(uavrhc_with_test_strategy PRIVATE uavrhc_cli)
target_include_directories(uavrhc_with_test_strategy PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(uavrhc_with_test_strategy PROPERTIES
  OUTPUT_NAME uavrhc RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/with_test_strategy)
uavrhc_set_warnings(uavrhc_with_test_strategy)
uavrhc_add_test(app_test_strategy_test SOURCES test_strategy_test.cpp
                LIBS uavrhc::world nlohmann_json::nlohmann_json)
target_compile_definitions(app_test_strategy_test PRIVATE
  UAVRHC_TEST_STRATEGY_EXE="$<TARGET_FILE:uavrhc_with_test_strategy>")
add_dependencies(app_test_strategy_test uavrhc_with_test_strategy)

# The app's serializer (app/report.h): figures, summary.json, steps.csv and their records.
uavrhc_add_test(app_report_test SOURCES report_test.cpp LIBS uavrhc_app_core nlohmann_json::nlohmann_json)
