# Catch2's main with the skip protocol of support/skip.h. Unoptimised: it only runs the cases,
# and optimising Catch's runner costs most of its compile time (measured, one TU: Release 18.6 s
# at -O3 against 10.0 s; ASan + UBSan 40.4 s at -O2 against 16.8 s; TSan 23.8 s against 8.5 s).
add_library(uavrhc_test_main STATIC support/test_main.cpp)
target_compile_options(uavrhc_test_main PRIVATE -O0)
target_link_libraries(uavrhc_test_main PUBLIC Catch2::Catch2)
target_include_directories(uavrhc_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)

add_subdirectory(world)
add_subdirectory(planner)
add_subdirectory(render)
add_subdirectory(app)
add_subdirectory(sweep)
add_subdirectory(regression)
add_subdirectory(hardening)
