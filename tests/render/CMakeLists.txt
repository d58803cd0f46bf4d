uavrhc_add_test(render_test
  SOURCES image_test.cpp offscreen_context_test.cpp scene_view_test.cpp chart_test.cpp
  LIBS uavrhc::render uavrhc::world)
