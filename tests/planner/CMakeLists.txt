uavrhc_add_test(planner_test
  SOURCES
    milp_model_test.cpp
    min_steps_test.cpp
    horizon_problem_test.cpp
    glpk_crosscheck_test.cpp
    strategy_test.cpp
  LIBS uavrhc::planner uavrhc::world)

# Timings are not tests: a small program that prints the strategies' solve times.
add_executable(planner_bench planner_bench.cpp)
target_link_libraries(planner_bench PRIVATE uavrhc::planner uavrhc::world)
uavrhc_set_warnings(planner_bench)
