// Obstacle covers on whole tiles (issue 11): per tile and cover, the boxes, boxes per building,
// the free air the raw boxes block at 5 m and the real solid they leave uncovered (measured by
// measure_at_z(), a rasteriser independent of the covers), and the CPU seconds of the cover.
// The map is widened to the buildings' bounds, so nothing is clipped. Then Den Haag's scene as
// shipped (terrain included): load + cover time.
//
//   cover_bench [--repeat N] [--tile NAME] [--footprint-only] [--diagnose] [--no-bound]
//
// --tile runs the tiles whose scene file names contain NAME (and skips the shipped-scene
// timing); --diagnose prints, per footprint row, where the blocked air and the boxes come from;
// --no-bound skips the lower bound on the boxes (about 4 minutes over the four tiles).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "planner/scene.h"
#include "world/cover_bound.h"
#include "world/cover_measure.h"
#include "world/error.h"
#include "world/footprint_cover.h"
#include "world/obstacle_boxes.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

struct Mode {
  const char* label;
  uavrhc::CoverMode cover;
  int boxes_per_building;
  double max_error = 1.0;
  uavrhc::BoxOrientation orientation = uavrhc::BoxOrientation::kAxes;
};

void apply(const Mode& m, uavrhc::ObstacleSettings& o) {
  o.cover = m.cover;
  o.boxes_per_building = m.boxes_per_building;
  o.max_error_m = m.max_error;
  o.orientation = m.orientation;
}

// Where the blocked air and the boxes come from: blocked cells at z over a roof lower than z
// (the solid ends within max_error below: height excess) or beside a wall (staircases), and
// the buildings with the most boxes and the most blocked air.
void diagnose_tile(const uavrhc::Scene& scene, const uavrhc::ObstacleSet& set, double z,
                   double max_error) {
  std::vector<uavrhc::TurnedBox> raw;
  for (const auto& b : set.boxes) raw.push_back(b.raw);
  const double cell = 0.1;
  const uavrhc::AltitudeRaster at =
      uavrhc::raster_at_z(scene.world.buildings, raw, scene.world.map, z, cell);
  const uavrhc::AltitudeRaster below =
      uavrhc::raster_at_z(scene.world.buildings, std::vector<uavrhc::TurnedBox>{}, scene.world.map,
                          z - max_error, cell);
  const std::size_t n = at.solid.size();
  std::vector<int> owner(n, -1);
  std::vector<double> blocked(scene.world.buildings.size(), 0.0);
  double over_roof = 0.0, beside_wall = 0.0;
  const double a = cell * cell;
  for (const auto& ob : set.boxes) {
    if (!(z >= ob.raw.local().min().z() && z <= ob.raw.local().max().z())) continue;
    const auto idx = [&](double v, double o, int lim) {
      return std::clamp(static_cast<int>(std::ceil((v - o) / cell - 0.5)), 0, lim);
    };
    const Eigen::AlignedBox3d bb = ob.raw.bounds();
    const int i0 = idx(bb.min().x(), scene.world.map.min().x(), at.nx);
    const int i1 = idx(bb.max().x(), scene.world.map.min().x(), at.nx);
    const int j0 = idx(bb.min().y(), scene.world.map.min().y(), at.ny);
    const int j1 = idx(bb.max().y(), scene.world.map.min().y(), at.ny);
    for (int j = j0; j < j1; ++j) {
      for (int i = i0; i < i1; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * static_cast<std::size_t>(at.nx) +
                              static_cast<std::size_t>(i);
        if (at.solid[k] || at.enclosed[k] || owner[k] >= 0) continue;
        const Eigen::Vector3d centre(scene.world.map.min().x() + (i + 0.5) * cell,
                                     scene.world.map.min().y() + (j + 0.5) * cell, z);
        if (!ob.raw.contains(centre)) continue;
        owner[k] = ob.building_index;
        if (ob.building_index >= 0) blocked[static_cast<std::size_t>(ob.building_index)] += a;
        (below.solid[k] ? over_roof : beside_wall) += a;
      }
    }
  }
  fmt::print(
      "\n  blocked at {} m: {:.0f} m^2 over a roof within {} m below, {:.0f} m^2 beside "
      "walls\n",
      z, over_roof, max_error, beside_wall);
  // Boxes that stand on their building's base and boxes that start higher up (roof parts).
  int standing = 0, raised = 0;
  for (const auto& ob : set.boxes) {
    if (ob.building_index < 0) continue;
    const double base =
        scene.world.buildings[static_cast<std::size_t>(ob.building_index)].mesh.bounds().min().z();
    (ob.raw.local().min().z() <= base + max_error ? standing : raised) += 1;
  }
  fmt::print("  boxes: {} stand on their building's base (within {} m), {} start higher\n",
             standing, max_error, raised);
  std::vector<std::size_t> order(scene.world.buildings.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return set.buildings[x].boxes > set.buildings[y].boxes;
  });
  fmt::print("  most boxes:");
  for (std::size_t k = 0; k < 8 && k < order.size(); ++k) {
    const auto& b = scene.world.buildings[order[k]];
    const Eigen::Vector3d s = b.mesh.bounds().sizes();
    fmt::print(" {} ({} boxes, {:.0f}x{:.0f}x{:.0f} m, {} tri);", b.name,
               set.buildings[order[k]].boxes, s.x(), s.y(), s.z(), b.mesh.triangles.size());
  }
  std::sort(order.begin(), order.end(),
            [&](std::size_t x, std::size_t y) { return blocked[x] > blocked[y]; });
  fmt::print("\n  most blocked air:");
  for (std::size_t k = 0; k < 8 && k < order.size(); ++k) {
    const auto& b = scene.world.buildings[order[k]];
    const Eigen::Vector3d s = b.mesh.bounds().sizes();
    fmt::print(" {} ({:.0f} m^2, {} boxes, {:.0f}x{:.0f}x{:.0f} m);", b.name, blocked[order[k]],
               set.buildings[order[k]].boxes, s.x(), s.y(), s.z());
  }
  fmt::print("\n\n");
}

// How far the footprint cover is from the fewest boxes any cover with its guarantee can have:
// per group of touching buildings (the groups the cover is computed for), the footprint cover's
// boxes against cover_lower_bound() (certified pairwise-conflicting surface points).
void bound_tile(const uavrhc::Scene& scene, double max_error) {
  const auto clusters = uavrhc::cover_clusters(scene.world.buildings, scene.world.map);
  long boxes = 0, bound = 0;
  int buildings = 0;
  double bound_cpu = 0.0;
  struct Gap {
    std::string name;
    long boxes, bound;
  };
  std::vector<Gap> gaps;
  for (const auto& c : clusters) {
    std::vector<const uavrhc::TriangleMesh*> meshes;
    for (std::size_t i : c) meshes.push_back(&scene.world.buildings[i].mesh);
    buildings += static_cast<int>(c.size());
    const long n = static_cast<long>(uavrhc::footprint_cover(meshes, max_error).boxes.size());
    const double t0 = cpu_now();
    const long b = uavrhc::cover_lower_bound(meshes, max_error).boxes;
    bound_cpu += cpu_now() - t0;
    boxes += n;
    bound += b;
    gaps.push_back({scene.world.buildings[c.front()].name, n, b});
  }
  std::sort(gaps.begin(), gaps.end(),
            [](const Gap& x, const Gap& y) { return x.boxes - x.bound > y.boxes - y.bound; });
  std::string worst;
  for (std::size_t k = 0; k < 3 && k < gaps.size(); ++k) {
    worst += fmt::format("{}{} ({} vs >= {})", k ? ", " : "", gaps[k].name, gaps[k].boxes,
                         gaps[k].bound);
  }
  fmt::print("| {} | {} | {} | {} | {:.1f} | {} | {:.1f} | {:.2f} | {:.2f} | {} |\n",
             scene.world.name, max_error, buildings, clusters.size(),
             static_cast<double>(boxes) / std::max(1, buildings), bound,
             static_cast<double>(bound) / std::max(1, buildings),
             static_cast<double>(boxes) / std::max(1L, bound), bound_cpu, worst);
}

struct Options {
  int repeat = 1;
  bool diagnose = false;
  bool footprint_only = false;
  bool bound = true;
  std::string only_tile;
  bool skips(const char* file) const {
    return !only_tile.empty() && std::string(file).find(only_tile) == std::string::npos;
  }
};

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--repeat" && i + 1 < argc) {
      o.repeat = std::max(1, std::atoi(argv[i + 1]));
    }
    if (std::string(argv[i]) == "--diagnose") o.diagnose = true;
    if (std::string(argv[i]) == "--tile" && i + 1 < argc) o.only_tile = argv[i + 1];
    if (std::string(argv[i]) == "--footprint-only") o.footprint_only = true;
    if (std::string(argv[i]) == "--no-bound") o.bound = false;
  }
  return o;
}

constexpr auto kWalls = uavrhc::BoxOrientation::kWalls;
const Mode kModes[] = {
    {"bbox", uavrhc::CoverMode::kBbox, 1},
    {"boxes_per_building 4", uavrhc::CoverMode::kBbox, 4},
    {"boxes_per_building 8", uavrhc::CoverMode::kBbox, 8},
    {"footprint, max_error 1", uavrhc::CoverMode::kFootprint, 1, 1.0},
    {"footprint, max_error 2", uavrhc::CoverMode::kFootprint, 1, 2.0},
    {"bbox, walls", uavrhc::CoverMode::kBbox, 1, 1.0, kWalls},
    {"footprint, max_error 1, walls", uavrhc::CoverMode::kFootprint, 1, 1.0, kWalls},
    {"footprint, max_error 2, walls", uavrhc::CoverMode::kFootprint, 1, 2.0, kWalls}};

const fs::path& scenes_dir() {
  static const fs::path dir = fs::path(UAVRHC_SOURCE_DIR) / "scenes";
  return dir;
}

// Buildings only (the whole-tile comparison of the covers); the map becomes their bounds, 1 m
// wider, and `tile` their extent.
void keep_buildings_only(uavrhc::Scene& scene, Eigen::AlignedBox3d& tile) {
  std::vector<uavrhc::Building> buildings;
  for (const auto& b : scene.world.buildings) {
    if (!b.terrain) buildings.push_back(b);
  }
  scene.world.buildings = buildings;
  for (const auto& b : buildings) tile.extend(b.mesh.bounds());
  scene.world.map = Eigen::AlignedBox3d(tile.min() - Eigen::Vector3d(1, 1, 1),
                                        tile.max() + Eigen::Vector3d(1, 1, 1));
}

// One row of the whole-tile table: the cover `m` of the tile (best CPU time of the repeats).
void cover_row(uavrhc::Scene& scene, const Mode& m, const Options& o) {
  apply(m, scene.world.obstacles);
  double best = 1e9;
  uavrhc::ObstacleSet set;
  for (int r = 0; r < o.repeat; ++r) {
    const double t0 = cpu_now();
    set = uavrhc::extract_obstacles(scene);
    best = std::min(best, cpu_now() - t0);
  }
  std::vector<uavrhc::TurnedBox> raw;
  for (const auto& b : set.boxes) raw.push_back(b.raw);
  const uavrhc::AltitudeCoverage at =
      uavrhc::measure_at_z(scene.world.buildings, raw, scene.world.map, 5.0, 0.1);
  const std::size_t buildings = scene.world.buildings.size();
  fmt::print("| {} | {} | {} | {} | {:.1f} | {:.2f} % | {:.3f} % ({:.1f} m^2) | {:.2f} |\n",
             scene.world.name, m.label, buildings, set.boxes.size(),
             static_cast<double>(set.boxes.size()) / static_cast<double>(buildings),
             100.0 * at.blocked_fraction(), 100.0 * at.uncovered_fraction(), at.uncovered_m2, best);
  if (o.diagnose && m.cover == uavrhc::CoverMode::kFootprint) {
    diagnose_tile(scene, set, 5.0, scene.world.obstacles.max_error_m);
  }
}

// The whole tiles, every cover; returns the tiles (buildings only, maps widened) for the bound.
std::vector<uavrhc::Scene> whole_tiles_section(const Options& o) {
  fmt::print("## Obstacle covers on whole tiles (z = 5 m, 0.1 m raster; best of {})\n\n", o.repeat);
  fmt::print(
      "| tile | cover | buildings | boxes | boxes / building | blocked free air at 5 m | "
      "uncovered real solid | cover CPU s |\n|---|---|---|---|---|---|---|---|\n");
  std::vector<uavrhc::Scene> tiles;
  for (const char* file : {"cities/denhaag.json", "cities/delft.json", "cities/fuerth.json",
                           "cities/gazebo_block.json"}) {
    if (o.skips(file)) continue;
    uavrhc::Scene scene;
    try {
      scene = uavrhc::load_scene(scenes_dir() / file);
    } catch (const uavrhc::Error& e) {
      fmt::print("| {} | skipped: {} | | | | | | |\n", file, e.what());
      continue;
    }
    Eigen::AlignedBox3d tile;
    keep_buildings_only(scene, tile);
    for (const Mode& m : kModes) {
      if (o.footprint_only && m.cover != uavrhc::CoverMode::kFootprint) continue;
      cover_row(scene, m, o);
    }
    fmt::print(
        "| {} | extent of the buildings | min [{:.1f}, {:.1f}, {:.1f}] max [{:.1f}, {:.1f}, "
        "{:.1f}] | | | | | |\n",
        scene.world.name, tile.min().x(), tile.min().y(), tile.min().z(), tile.max().x(),
        tile.max().y(), tile.max().z());
    tiles.push_back(scene);
  }
  return tiles;
}

void bound_section(const std::vector<uavrhc::Scene>& tiles) {
  fmt::print(
      "\n## Fewest boxes possible: the footprint cover against a certified lower bound\n\n"
      "Per group of touching buildings, cover_lower_bound() (for axis-aligned covers): surface "
      "points no two of which one "
      "box within max_error can hold.\n\n| tile | max_error m | buildings | groups | footprint "
      "boxes / building | lower bound, boxes | lower bound / building | footprint / bound | "
      "bound CPU s | largest gaps (group: boxes vs bound) |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  for (const uavrhc::Scene& scene : tiles) {
    for (double max_error : {1.0, 2.0}) bound_tile(scene, max_error);
  }
}

// The street scenes (maps of 8 to 16 m ceilings): the boxes the planner gets per cover.
void street_section(const Options& o) {
  fmt::print(
      "\n## Street scenes: the planner's boxes\n\n| scene | cover | boxes | of them terrain | "
      "contained, removed | cover CPU s |\n|---|---|---|---|---|---|\n");
  for (const char* file :
       {"cities/denhaag_street.json", "cities/delft_street.json", "cities/fuerth_street.json"}) {
    if (o.skips(file)) continue;
    uavrhc::Scene scene;
    try {
      scene = uavrhc::load_scene(scenes_dir() / file);
    } catch (const uavrhc::Error& e) {
      fmt::print("| {} | skipped: {} | | | | |\n", file, e.what());
      continue;
    }
    for (const Mode& m : {kModes[0], kModes[3], kModes[5], kModes[6]}) {
      if (o.footprint_only && m.cover != uavrhc::CoverMode::kFootprint) continue;
      apply(m, scene.world.obstacles);
      const double t0 = cpu_now();
      const uavrhc::ObstacleSet set = uavrhc::extract_obstacles(scene);
      const double t1 = cpu_now();
      fmt::print("| {} | {} | {} | {} | {} | {:.2f} |\n", scene.world.name, m.label,
                 set.boxes.size(), set.terrain_boxes, set.removed_contained, t1 - t0);
    }
  }
}

// One row of the shipped scene's table: cover `m` over `map` ("scene map" or "whole tile");
// false when the scene could not be read.
bool shipped_row(const Mode& m, const char* map, const Options& o) {
  double best_load = 1e9, best_cover = 1e9, best_wall = 1e9;
  uavrhc::ObstacleSet set;
  try {
    for (int r = 0; r < o.repeat; ++r) {
      const auto w0 = Clock::now();
      const double t0 = cpu_now();
      uavrhc::Scene scene = uavrhc::load_scene(scenes_dir() / "cities/denhaag.json");
      const double t1 = cpu_now();
      apply(m, scene.world.obstacles);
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
    return false;
  }
  fmt::print("| denhaag ({}) | {} | {} | {} | {:.2f} | {:.2f} | {:.2f} |\n", map, m.label,
             set.boxes.size(), set.terrain_boxes, best_load, best_cover, best_wall);
  return true;
}

void shipped_section(const Options& o) {
  fmt::print("\n## Den Haag as shipped, terrain included: load + cover (best of {})\n\n", o.repeat);
  fmt::print(
      "| scene | cover | boxes | terrain columns | load CPU s | cover CPU s | total wall s "
      "|\n|---|---|---|---|---|---|---|\n");
  for (const Mode& m : {kModes[0], kModes[3], kModes[6]}) {
    for (const char* map : {"scene map", "whole tile"}) {
      if (!shipped_row(m, map, o)) break;
    }
  }
  fmt::print("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse_options(argc, argv);
  const std::vector<uavrhc::Scene> tiles = whole_tiles_section(o);
  if (o.bound) bound_section(tiles);
  street_section(o);
  if (!o.only_tile.empty()) return 0;
  shipped_section(o);
  return 0;
}
