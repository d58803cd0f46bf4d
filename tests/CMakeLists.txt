# Catch2's main with the skip protocol of support/skip.h (the TU takes ~25 s to compile, once).
add_library(uavrhc_test_main STATIC support/test_main.cpp)
target_link_libraries(uavrhc_test_main PUBLIC Catch2::Catch2)
target_include_directories(uavrhc_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)

add_subdirectory(world)
add_subdirectory(planner)
add_subdirectory(render)
add_subdirectory(app)
add_subdirectory(sweep)
add_subdirectory(regression)
add_subdirectory(hardening)
