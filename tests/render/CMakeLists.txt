uavrhc_add_test(render_test
  SOURCES image_test.cpp offscreen_context_test.cpp scene_view_test.cpp chart_test.cpp
          viewer_html_test.cpp
  LIBS uavrhc::render uavrhc::planner uavrhc::world nlohmann_json::nlohmann_json)

# The interactive viewer in a real browser (headless Chromium, SwiftShader WebGL): a fixture
# writes scene one's comparison once; each case starts Chromium (~3 s) and reports skipped
# (exit 77) when Chromium is not installed.
# Debian's python3 first (standard library only; a pyenv shim on PATH needs its own set-up).
find_program(UAVRHC_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT UAVRHC_PYTHON3)
  find_program(UAVRHC_PYTHON3 NAMES python3)
endif()
if(UAVRHC_PYTHON3)
  set(_viewer_dir "${CMAKE_CURRENT_BINARY_DIR}/viewer_compare")
  set(_scene "${PROJECT_SOURCE_DIR}/scenes/paper_scene_one.json")
  add_test(NAME viewer_browser_fixture
           COMMAND uavrhc compare "${_scene}" --horizons 5,8,14 --no-render --quiet
                   --out "${_viewer_dir}")
  set_tests_properties(viewer_browser_fixture PROPERTIES FIXTURES_SETUP viewer_compare
                                                         TIMEOUT 300)
  foreach(_case offline screenshot marker legend cli names)
    add_test(NAME viewer_browser_${_case}
             COMMAND "${UAVRHC_PYTHON3}"
                     "${CMAKE_CURRENT_SOURCE_DIR}/viewer_browser_test.py" ${_case}
                     --exe $<TARGET_FILE:uavrhc> --source "${PROJECT_SOURCE_DIR}"
                     --dir "${_viewer_dir}" --scene "${_scene}")
    set_tests_properties(viewer_browser_${_case} PROPERTIES
                         FIXTURES_REQUIRED viewer_compare SKIP_RETURN_CODE 77 TIMEOUT 300)
  endforeach()
endif()
