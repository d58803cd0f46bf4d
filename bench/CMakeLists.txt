# Benchmarks: timings and ratios printed as Markdown tables (`make bench` runs them all).
# Never tests: nothing here asserts a time.
function(uavrhc_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} fmt::fmt)
  target_compile_definitions(${name} PRIVATE UAVRHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             UAVRHC_SHARED_DATA_DIR="${UAVRHC_SHARED_DATA_DIR}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  uavrhc_set_warnings(${name})
endfunction()

uavrhc_add_bench(load_bench SOURCES load_bench.cpp LIBS uavrhc::planner uavrhc::world)
uavrhc_add_bench(verify_bench SOURCES verify_bench.cpp LIBS uavrhc::planner uavrhc::world)
uavrhc_add_bench(render_bench SOURCES render_bench.cpp LIBS uavrhc::render uavrhc::planner uavrhc::world)
# planner_bench records runs and solves with the app's serializer (app/report.h), so that a
# field of bench.json is written by the code that writes summary.json and steps.csv.
if(TARGET uavrhc_app_core)
  uavrhc_add_bench(planner_bench SOURCES planner_bench.cpp city_section.cpp defaults_section.cpp disturbance_section.cpp street_pairs.cpp kino_reference.cpp solver_section.cpp
                   LIBS uavrhc_app_core uavrhc::planner uavrhc::render uavrhc::world nlohmann_json::nlohmann_json)
else()
  message(STATUS "planner_bench not built: it needs the app (UAVRHC_BUILD_APP)")
endif()
uavrhc_add_bench(cover_bench SOURCES cover_bench.cpp LIBS uavrhc::planner uavrhc::world)
uavrhc_add_bench(viewer_bench SOURCES viewer_bench.cpp LIBS uavrhc::render uavrhc::planner uavrhc::world)
if(TARGET uavrhc)
  target_compile_definitions(viewer_bench PRIVATE UAVRHC_EXE="$<TARGET_FILE:uavrhc>")
  add_dependencies(viewer_bench uavrhc)
endif()
