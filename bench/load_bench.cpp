// Scene loading benchmark: every shipped scene (the real-city ones where ../shared/data is
// present), load_scene (JSON + mesh import) and extract_obstacles, best of N runs.
//
//   load_bench [--repeat N]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "planner/scene.h"
#include "world/error.h"
#include "world/obstacle_boxes.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  int repeat = 5;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--repeat") repeat = std::max(1, std::atoi(argv[i + 1]));
  }
  const fs::path scenes = fs::path(UAVRHC_SOURCE_DIR) / "scenes";
  const std::vector<fs::path> files = {
      scenes / "paper_scene_one.json", scenes / "paper_scene_two.json",
      scenes / "cities/fuerth.json",   scenes / "cities/delft.json",
      scenes / "cities/denhaag.json",  scenes / "cities/gazebo_block.json"};
  fmt::print("## Scene loading (best of {})\n\n", repeat);
  fmt::print("| scene | buildings | triangles | boxes | load s | boxes s | total s |\n");
  fmt::print("|---|---|---|---|---|---|---|\n");
  for (const fs::path& file : files) {
    double best_load = 1e9, best_boxes = 1e9;
    std::size_t buildings = 0, boxes = 0, triangles = 0;
    try {
      for (int r = 0; r < repeat; ++r) {
        const auto t0 = Clock::now();
        const uavrhc::Scene scene = uavrhc::load_scene(file);
        const auto t1 = Clock::now();
        const uavrhc::ObstacleSet set = uavrhc::extract_obstacles(scene);
        const auto t2 = Clock::now();
        best_load = std::min(best_load, std::chrono::duration<double>(t1 - t0).count());
        best_boxes = std::min(best_boxes, std::chrono::duration<double>(t2 - t1).count());
        buildings = scene.world.buildings.size();
        boxes = set.boxes.size();
        triangles = 0;
        for (const auto& b : scene.world.buildings) triangles += b.mesh.triangles.size();
      }
    } catch (const uavrhc::Error& e) {
      fmt::print("| {} | skipped: {} | | | | | |\n", file.filename().string(), e.what());
      continue;
    }
    fmt::print("| {} | {} | {} | {} | {:.3f} | {:.3f} | {:.3f} |\n",
               fs::relative(file, scenes).string(), buildings, triangles, boxes, best_load,
               best_boxes, best_load + best_boxes);
  }
  fmt::print("\n");
  return 0;
}
