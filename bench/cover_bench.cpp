// Obstacle covers on whole tiles (issue 11): per tile and cover, the boxes, boxes per building,
// the free air the raw boxes block at 5 m and the real solid they leave uncovered (measured by
// measure_at_z(), a rasteriser independent of the covers), and the CPU seconds of the cover.
// The map is widened to the buildings' bounds, so nothing is clipped. Then Den Haag's scene as
// shipped (terrain included): load + cover time.
//
//   cover_bench [--repeat N]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "world/cover_measure.h"
#include "world/error.h"
#include "world/obstacle_boxes.h"
#include "planner/scene.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

struct Mode {
  const char* label;
  uavrhc::CoverMode cover;
  int boxes_per_building;
};

}  // namespace

int main(int argc, char** argv) {
  int repeat = 1;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--repeat") repeat = std::max(1, std::atoi(argv[i + 1]));
  }
  const fs::path scenes = fs::path(UAVRHC_SOURCE_DIR) / "scenes";
  const Mode modes[] = {{"bbox", uavrhc::CoverMode::kBbox, 1},
                        {"boxes_per_building 4", uavrhc::CoverMode::kBbox, 4},
                        {"boxes_per_building 8", uavrhc::CoverMode::kBbox, 8},
                        {"footprint, max_error 1", uavrhc::CoverMode::kFootprint, 1},
                        {"footprint, max_error 2", uavrhc::CoverMode::kFootprint, 1}};
  fmt::print("## Obstacle covers on whole tiles (z = 5 m, 0.1 m raster; best of {})\n\n", repeat);
  fmt::print(
      "| tile | cover | buildings | boxes | boxes / building | blocked free air at 5 m | "
      "uncovered real solid | cover CPU s |\n|---|---|---|---|---|---|---|---|\n");
  for (const char* file : {"cities/denhaag.json", "cities/delft.json", "cities/fuerth.json"}) {
    uavrhc::Scene scene;
    try {
      scene = uavrhc::load_scene(scenes / file);
    } catch (const uavrhc::Error& e) {
      fmt::print("| {} | skipped: {} | | | | | | |\n", file, e.what());
      continue;
    }
    // Buildings only (the whole-tile comparison of the covers); the map becomes their bounds.
    std::vector<uavrhc::Building> buildings;
    for (const auto& b : scene.world.buildings) {
      if (!b.terrain) buildings.push_back(b);
    }
    scene.world.buildings = buildings;
    Eigen::AlignedBox3d tile;
    for (const auto& b : buildings) tile.extend(b.mesh.bounds());
    scene.world.map = Eigen::AlignedBox3d(tile.min() - Eigen::Vector3d(1, 1, 1),
                                    tile.max() + Eigen::Vector3d(1, 1, 1));
    for (const Mode& m : modes) {
      scene.world.obstacles.cover = m.cover;
      scene.world.obstacles.boxes_per_building = m.boxes_per_building;
      scene.world.obstacles.max_error_m =
          std::string(m.label).find("max_error 2") != std::string::npos ? 2.0 : 1.0;
      double best = 1e9;
      uavrhc::ObstacleSet set;
      for (int r = 0; r < repeat; ++r) {
        const double t0 = cpu_now();
        set = uavrhc::extract_obstacles(scene);
        best = std::min(best, cpu_now() - t0);
      }
      std::vector<Eigen::AlignedBox3d> raw;
      for (const auto& b : set.boxes) raw.push_back(b.raw);
      const uavrhc::AltitudeCoverage at =
          uavrhc::measure_at_z(scene.world.buildings, raw, scene.world.map, 5.0, 0.1);
      fmt::print("| {} | {} | {} | {} | {:.1f} | {:.2f} % | {:.3f} % ({:.1f} m^2) | {:.2f} |\n",
                 scene.world.name, m.label, buildings.size(), set.boxes.size(),
                 static_cast<double>(set.boxes.size()) / static_cast<double>(buildings.size()),
                 100.0 * at.blocked_fraction(), 100.0 * at.uncovered_fraction(), at.uncovered_m2,
                 best);
    }
    fmt::print(
        "| {} | extent of the buildings | min [{:.1f}, {:.1f}, {:.1f}] max [{:.1f}, {:.1f}, "
        "{:.1f}] | | | | | |\n",
        scene.world.name, tile.min().x(), tile.min().y(), tile.min().z(), tile.max().x(), tile.max().y(),
        tile.max().z());
  }

  fmt::print("\n## Den Haag as shipped, terrain included: load + cover (best of {})\n\n", repeat);
  fmt::print(
      "| scene | cover | boxes | terrain columns | load CPU s | cover CPU s | total wall s "
      "|\n|---|---|---|---|---|---|---|\n");
  for (const Mode& m : {modes[0], modes[3]}) {
    for (const char* map : {"scene map", "whole tile"}) {
      double best_load = 1e9, best_cover = 1e9, best_wall = 1e9;
      uavrhc::ObstacleSet set;
      try {
        for (int r = 0; r < repeat; ++r) {
          const auto w0 = Clock::now();
          const double t0 = cpu_now();
          uavrhc::Scene scene = uavrhc::load_scene(scenes / "cities/denhaag.json");
          const double t1 = cpu_now();
          scene.world.obstacles.cover = m.cover;
          if (std::string(map) == "whole tile") {
            Eigen::AlignedBox3d all;
            for (const auto& b : scene.world.buildings) all.extend(b.mesh.bounds());
            scene.world.map = Eigen::AlignedBox3d(Eigen::Vector3d(all.min().x(), all.min().y(), 0),
                                            Eigen::Vector3d(all.max().x(), all.max().y(), 40));
          }
          set = uavrhc::extract_obstacles(scene);
          const double t2 = cpu_now();
          best_load = std::min(best_load, t1 - t0);
          best_cover = std::min(best_cover, t2 - t1);
          best_wall = std::min(best_wall, std::chrono::duration<double>(Clock::now() - w0).count());
        }
      } catch (const uavrhc::Error& e) {
        fmt::print("| denhaag | skipped: {} | | | | | |\n", e.what());
        break;
      }
      fmt::print("| denhaag ({}) | {} | {} | {} | {:.2f} | {:.2f} | {:.2f} |\n", map, m.label,
                 set.boxes.size(), set.terrain_boxes, best_load, best_cover, best_wall);
    }
  }
  fmt::print("\n");
  return 0;
}
