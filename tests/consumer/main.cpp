// Loads a scene through the installed uavrhc::world and prints its size: proves that
// find_package(uavrhc) gives a usable library without any third-party headers.
#include <iostream>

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
  return 0;
}
