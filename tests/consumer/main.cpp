// Loads a scene through the installed uavrhc::planner and prints its size and the strategies:
// proves that find_package(uavrhc) gives usable libraries without any third-party headers.
#include <iostream>

#include <uavrhc/planner/scene.h>
#include <uavrhc/planner/strategy.h>
#include <uavrhc/world/error.h>
#include <uavrhc/world/obstacle_boxes.h>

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
  return 0;
}
