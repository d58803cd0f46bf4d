# Catch2's prebuilt main (the main TU takes ~25 s to compile).
add_library(uavrhc_test_main INTERFACE)
target_link_libraries(uavrhc_test_main INTERFACE Catch2::Catch2WithMain)

add_subdirectory(world)
add_subdirectory(planner)
add_subdirectory(render)
add_subdirectory(app)
add_subdirectory(regression)
