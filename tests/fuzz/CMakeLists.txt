# libFuzzer harnesses (clang only: configure with -DUAVRHC_FUZZ=ON, see the Makefile's
# `fuzz` and `sanitize` targets). Each links the world library, built with ASan + UBSan and
# coverage instrumentation (fuzzer-no-link) in that configuration.
foreach(harness scene gltf trajectory assimp)
  add_executable(${harness}_fuzz ${harness}_fuzz.cpp)
  target_link_libraries(${harness}_fuzz PRIVATE uavrhc::planner uavrhc::world)
  target_compile_options(${harness}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(${harness}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
