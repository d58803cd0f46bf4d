# libFuzzer harnesses (clang only: configure with -DUAVRHC_FUZZ=ON, see the Makefile's
# `fuzz` and `sanitize` targets). Each links the world library, built with ASan + UBSan and
# coverage instrumentation (fuzzer-no-link) in that configuration. The app's readers they reach
# (the sweep spec, the files collect reads back, uavrhc-ompl's options) come from its internal
# library, uavrhc_app_core (app/CMakeLists.txt).
foreach(harness scene gltf trajectory assimp sweep_spec collect patch viewer ompl_args)
  add_executable(${harness}_fuzz ${harness}_fuzz.cpp)
  target_link_libraries(${harness}_fuzz PRIVATE uavrhc::planner uavrhc::world)
  target_compile_options(${harness}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(${harness}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
foreach(harness sweep_spec collect ompl_args)
  target_link_libraries(${harness}_fuzz PRIVATE uavrhc_app_core)
endforeach()
target_link_libraries(viewer_fuzz PRIVATE uavrhc::render)
