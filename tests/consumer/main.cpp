// Loads a scene through the installed uavrhc::planner, prints its size and the strategies of
// the registry, then solves a small MILP through the installed solver (the installed worker
// process): proves that find_package(uavrhc) gives usable libraries without any third-party
// headers.
#include <uavrhc/planner/milp_solver.h>
#include <uavrhc/planner/scene.h>
#include <uavrhc/planner/strategy.h>
#include <uavrhc/world/error.h>
#include <uavrhc/world/obstacle_boxes.h>

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer SCENE\n";
    return 2;
  }
  try {
    const uavrhc::Scene scene = uavrhc::load_scene(argv[1]);
    const uavrhc::ObstacleSet boxes = uavrhc::extract_obstacles(scene);
    std::cout << scene.world.name << ": " << scene.world.buildings.size() << " buildings, "
              << boxes.boxes.size() << " boxes; strategies:";
    for (const std::string& name : uavrhc::strategy_names()) {
      std::cout << " " << uavrhc::make_strategy({name, 1})->name();
    }
    std::cout << "\n";
  } catch (const uavrhc::Error& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  // max x + y s.t. x + 2y <= 3, x, y binary: x = y = 1, objective -2 (minimised).
  uavrhc::MilpModel m;
  const int x = m.add_binary("x", -1.0);
  const int y = m.add_binary("y", -1.0);
  m.add_row("r", {x, y}, {1.0, 2.0}, uavrhc::MilpModel::Sense::kLe, 3.0);
  const auto solver = uavrhc::make_cbc_solver();
  const uavrhc::MilpSolution s = solver->solve(m, uavrhc::SolveOptions{});
  std::cerr << solver->describe() << "\n";
  std::cout << "milp: " << uavrhc::to_string(s.status) << " " << s.objective << "\n";
  return s.status == uavrhc::SolveStatus::kOptimal ? 0 : 1;
}
