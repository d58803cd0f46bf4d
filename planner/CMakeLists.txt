uavrhc_add_library(planner
  SOURCES
    adaptive.cpp
    cbc_solver.cpp
    cost.cpp
    cost_to_go.cpp
    deadline.cpp
    horizon_problem.cpp
    limit_polytope.cpp
    milp_model.cpp
    min_steps.cpp
    planner.cpp
    receding_horizon.cpp
  HEADERS
    adaptive.h
    cbc_solver.h
    cost.h
    cost_to_go.h
    deadline.h
    horizon_problem.h
    limit_polytope.h
    milp_model.h
    min_steps.h
    planner.h
    planner_types.h
    receding_horizon.h
  PUBLIC_DEPS uavrhc::world Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::CBC)
