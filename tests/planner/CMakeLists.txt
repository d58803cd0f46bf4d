uavrhc_add_test(planner_test
  SOURCES
    milp_model_test.cpp
    min_steps_test.cpp
    horizon_problem_test.cpp
    glpk_crosscheck_test.cpp
    strategy_test.cpp
    paper_findings_test.cpp
    levers_test.cpp
    cost_to_go_test.cpp
    turned_box_test.cpp
    defaults_test.cpp
    scene_limits_test.cpp
    closed_loop_test.cpp
    disturbance_test.cpp
  LIBS uavrhc::planner uavrhc::world)

