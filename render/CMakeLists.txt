uavrhc_add_library(render
  SOURCES
    chart.cpp
    image.cpp
    internal/axes.cpp
    internal/canvas.cpp
    offscreen_context.cpp
    scene_view.cpp
  HEADERS
    chart.h
    image.h
    offscreen_context.h
    scene_view.h
  PUBLIC_DEPS uavrhc::world Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::OSMESA PkgConfig::STB PNG::PNG fmt::fmt)
# libOSMesa exports every GL entry point; libGL must never be linked next to it (all GL calls
# would go nowhere).
target_compile_definitions(uavrhc_render PRIVATE GL_GLEXT_PROTOTYPES)
