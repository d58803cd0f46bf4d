// Viewer benchmark (issue 15): writes the interactive viewer for the Den Haag LoD2 tile with
// its terrain (the `"terrain": true` entry of scenes/cities/denhaag.json, as the terrain
// layer) and seven paths, and for scene one's comparison (`uavrhc compare`), prints their
// sizes and write times, then the first frame in headless Chromium
// (bench/viewer_first_frame.py). Targets: Den Haag <= 20 MB and first frame < 3 s; scene one's
// comparison <= 2 MB.
//
//   viewer_bench [--out DIR] [--repeat N]

#include <fmt/format.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bench/bench_paths.h"
#include "planner/scene.h"
#include "render/viewer_html.h"
#include "world/error.h"
#include "world/file_io.h"
#include "world/obstacle_boxes.h"

namespace fs = std::filesystem;
using uavrhc::bench::Clock;
using uavrhc::bench::seconds_since;
using uavrhc::bench::seven_paths;

namespace {

// Den Haag's viewer (terrain, boxes, seven paths) written and timed: a row of the table; the
// file, or nothing when the tile is absent.
std::optional<fs::path> denhaag_viewer(const fs::path& denhaag, const fs::path& out_dir) {
  if (!fs::exists(denhaag)) {
    fmt::print("| Den Haag | skipped: {} not found | | | | |\n", denhaag.string());
    return std::nullopt;
  }
  // denhaag.json has the terrain as its `"terrain": true` entry (issue 11).
  const uavrhc::Scene scene = uavrhc::load_scene(denhaag);
  const uavrhc::ObstacleSet boxes = uavrhc::extract_obstacles(scene);
  uavrhc::ViewerRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  request.boxes = &boxes;
  for (const auto& b : scene.world.buildings) {
    if (b.terrain) request.terrain.push_back(b.mesh);
  }
  for (auto& [label, path] :
       seven_paths(scene.mission.start.position, scene.mission.goal.position)) {
    request.paths.push_back({std::move(path), label, std::nullopt});
  }
  request.title = "Den Haag LoD2 with terrain: seven paths";
  std::size_t triangles = 0, terrain_triangles = 0;
  for (const auto& b : scene.world.buildings) triangles += b.mesh.triangles.size();
  for (const auto& m : request.terrain) terrain_triangles += m.triangles.size();
  const auto t0 = Clock::now();
  const std::string html = uavrhc::viewer_html(request);
  const fs::path file = out_dir / "denhaag_terrain.html";
  uavrhc::write_file_atomically(file, html);
  fmt::print("| {} | {} | {} + {} | 7 | {:.2f} | {:.3f} |\n", file.filename().string(),
             scene.world.buildings.size(), triangles, terrain_triangles, html.size() / 1e6,
             seconds_since(t0));
  return file;
}

// Scene one's comparison, written by the program itself (default horizons): a row of the
// table; its viewer.html, or nothing when the program failed.
std::optional<fs::path> compare_viewer(const fs::path& source, const fs::path& out_dir) {
  const fs::path compare_dir = out_dir / "paper_scene_one";
  const std::string command =
      fmt::format("\"{}\" compare \"{}\" --no-render --quiet --out \"{}\" > /dev/null", UAVRHC_EXE,
                  (source / "scenes" / "paper_scene_one.json").string(), compare_dir.string());
  const auto t1 = Clock::now();
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "viewer_bench: failed: %s\n", command.c_str());
    return std::nullopt;
  }
  const double compare_s = seconds_since(t1);
  const fs::path file = compare_dir / "viewer.html";
  const uavrhc::Scene one = uavrhc::load_scene(source / "scenes" / "paper_scene_one.json");
  std::size_t triangles = 0;
  for (const auto& b : one.world.buildings) triangles += b.mesh.triangles.size();
  fmt::print(
      "| paper_scene_one/viewer.html (`uavrhc compare`) | {} | {} + 0 | 9 | {:.2f} | "
      "(whole compare {:.1f}) |\n",
      one.world.buildings.size(), triangles, fs::file_size(file) / 1e6, compare_s);
  return file;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path out_dir = "output/bench/viewer";
  int repeat = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else if (arg == "--repeat" && i + 1 < argc) {
      repeat = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: viewer_bench [--out DIR] [--repeat N]\n");
      return 2;
    }
  }
  const fs::path source = UAVRHC_SOURCE_DIR;
  std::vector<fs::path> files;
  fmt::print("## Viewer (viewer.html)\n\n");
  fmt::print("| file | buildings | triangles (buildings + terrain) | paths | MB | write s |\n");
  fmt::print("|---|---|---|---|---|---|\n");
  try {
    if (const auto file = denhaag_viewer(source / "scenes" / "cities" / "denhaag.json", out_dir)) {
      files.push_back(*file);
    }
    const auto file = compare_viewer(source, out_dir);
    if (!file) return 1;
    files.push_back(*file);
  } catch (const uavrhc::Error& e) {
    std::fprintf(stderr, "viewer_bench: %s\n", e.what());
    return 2;
  }
  fmt::print("\nFirst frame in headless Chromium (SwiftShader, 1600 x 1000, network offline):\n\n");
  std::fflush(stdout);
  std::string command = fmt::format("python3 \"{}\" --repeat {}",
                                    (source / "bench" / "viewer_first_frame.py").string(), repeat);
  for (const auto& f : files) command += fmt::format(" \"{}\"", f.string());
  const int status = std::system(command.c_str());
  fmt::print("\nFiles in {}\n\n", out_dir.string());
  return status == 0 || WEXITSTATUS(status) == 77 ? 0 : 1;
}
