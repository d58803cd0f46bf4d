uavrhc_add_library(render
  SOURCES
    chart.cpp
    image.cpp
    internal/axes.cpp
    internal/canvas.cpp
    offscreen_context.cpp
    scene_view.cpp
    viewer_html.cpp
  HEADERS
    chart.h
    image.h
    offscreen_context.h
    scene_view.h
    viewer_html.h
  PUBLIC_DEPS uavrhc::world Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::OSMESA PkgConfig::STB PNG::PNG fmt::fmt nlohmann_json::nlohmann_json)
# libOSMesa exports every GL entry point; libGL must never be linked next to it (all GL calls
# would go nowhere).
target_compile_definitions(uavrhc_render PRIVATE GL_GLEXT_PROTOTYPES)

# The interactive viewer (viewer_html.cpp): its HTML/JS template and three.js r111 (Debian's
# libjs-three, MIT licence in viewer/THREE_LICENSE) are compiled into the library, so the
# writer works from the build tree and after install, and every viewer.html is self-contained.
set(UAVRHC_THREE_JS_DIR "/usr/share/javascript/three" CACHE PATH
    "three.js r111 (Debian libjs-three): three.min.js and examples/js/controls/OrbitControls.js")
set(_three_min "${UAVRHC_THREE_JS_DIR}/three.min.js")
set(_orbit "${UAVRHC_THREE_JS_DIR}/examples/js/controls/OrbitControls.js")
foreach(_f IN ITEMS "${_three_min}" "${_orbit}")
  if(NOT EXISTS "${_f}")
    message(FATAL_ERROR "three.js not found: ${_f} is missing. Install Debian's libjs-three "
                        "(bash scripts/install-deps.sh) or set UAVRHC_THREE_JS_DIR.")
  endif()
endforeach()
add_executable(uavrhc_embed_files tools/embed_files.cpp)
uavrhc_set_warnings(uavrhc_embed_files)
set(_assets_cpp "${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp")
set(_viewer_sources
  "${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.html"
  "${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.js"
  "${CMAKE_CURRENT_SOURCE_DIR}/viewer/THREE_LICENSE")
add_custom_command(
  OUTPUT "${_assets_cpp}"
  COMMAND uavrhc_embed_files "${_assets_cpp}" uavrhc::render_detail
          "viewer_template_html=${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.html"
          "viewer_js=${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.js"
          "three_license=${CMAKE_CURRENT_SOURCE_DIR}/viewer/THREE_LICENSE"
          "three_min_js=${_three_min}"
          "orbit_controls_js=${_orbit}"
  DEPENDS uavrhc_embed_files ${_viewer_sources} "${_three_min}" "${_orbit}"
  COMMENT "Embedding the viewer template and three.js"
  VERBATIM)
target_sources(uavrhc_render PRIVATE "${_assets_cpp}")
