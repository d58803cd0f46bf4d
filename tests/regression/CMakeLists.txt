# Collision-verified regression (issue 4): every scene in scenes/ planned by the main strategies
# and verified against the real building triangles. One test case per scene and avoidance mode
# so that ctest -j runs them in parallel.
uavrhc_add_test(regression_test SOURCES regression_test.cpp LIBS uavrhc::planner uavrhc::world)
# City scale at street level (issue 10).
uavrhc_add_test(street_test SOURCES street_test.cpp LIBS uavrhc::planner uavrhc::world)
