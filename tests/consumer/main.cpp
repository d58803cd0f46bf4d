// Loads a scene through the installed uavrhc::world and prints its size, then solves a small
// MILP through the installed uavrhc::planner's solver (the installed worker process): proves
// that find_package(uavrhc) gives usable libraries without any third-party headers.
#include <iostream>

#include <uavrhc/planner/milp_solver.h>
#include <uavrhc/world/error.h>
#include <uavrhc/world/obstacle_boxes.h>
#include <uavrhc/world/scene.h>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer SCENE\n";
    return 2;
  }
  try {
    const uavrhc::Scene scene = uavrhc::load_scene(argv[1]);
    const uavrhc::ObstacleSet boxes = uavrhc::extract_obstacles(scene);
    std::cout << scene.name << ": " << scene.buildings.size() << " buildings, "
              << boxes.boxes.size() << " boxes\n";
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
