// Render benchmark: a 1600 x 1200 iso view of the Den Haag LoD2 tile (41k triangles) with seven
// paths, rendered and written as PNG; the target is under 2 s. Falls back to a generated
// 40k-triangle city when the tile is absent.
//
//   render_bench [SCENE.json] [--out DIR]

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/bench_paths.h"
#include "planner/city_generator.h"
#include "planner/scene.h"
#include "render/image.h"
#include "render/offscreen_context.h"
#include "render/scene_view.h"
#include "world/error.h"

namespace fs = std::filesystem;
using uavrhc::bench::Clock;
using uavrhc::bench::seconds_since;
using uavrhc::bench::seven_paths;

namespace {

// The scene file's scene, or a generated city of about 40k triangles when there is none; its
// map widened to every building (the figure frames the map box: the whole tile, not just the
// part the scene plans in). `source` says which.
uavrhc::Scene load_or_generate(const fs::path& scene_file, std::string& source) {
  uavrhc::Scene scene;
  if (!scene_file.empty() && fs::exists(scene_file)) {
    scene = uavrhc::load_scene(scene_file);
    source = scene_file.string();
  } else {
    uavrhc::CityOptions options;
    options.buildings = 3400;  // 12 triangles each: ~40k triangles
    options.size_x = 800.0;
    options.size_y = 700.0;
    options.street = 3.0;
    scene = uavrhc::generate_city(options);
    source = "generated city (Den Haag tile not found)";
  }
  Eigen::AlignedBox3d all = scene.world.map;
  for (const auto& b : scene.world.buildings) all.extend(b.mesh.bounds());
  scene.world.map = all;
  return scene;
}

// The iso view of the scene with seven paths.
uavrhc::RenderRequest seven_path_request(const uavrhc::Scene& scene) {
  uavrhc::RenderRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  request.view = uavrhc::View::kIso;
  request.width = 1600;
  request.height = 1200;
  request.title = fmt::format("{}: seven strategies", scene.world.name);
  for (auto& [label, path] :
       seven_paths(scene.mission.start.position, scene.mission.goal.position)) {
    request.paths.push_back({std::move(path), label, std::nullopt});
  }
  return request;
}

// One figure: a fresh context, the render and the PNG, each timed; a row of the table.
void time_figure(uavrhc::RenderRequest& request, uavrhc::View view, bool translucent, bool first,
                 const fs::path& out_dir) {
  request.view = view;
  request.translucent_buildings = translucent;
  const auto t0 = Clock::now();
  uavrhc::OffscreenContext context(request.width, request.height, 4);
  const double context_s = seconds_since(t0);
  const auto t1 = Clock::now();
  const uavrhc::Image image = uavrhc::render_scene(context, request);
  const double render_s = seconds_since(t1);
  const auto t2 = Clock::now();
  const std::string name =
      fmt::format("{}{}.png", uavrhc::to_string(view), translucent ? "_glass" : "");
  uavrhc::write_png(out_dir / name, image);
  const double png_s = seconds_since(t2);
  fmt::print("| {} 1600x1200{}{} | {:.3f} | {:.3f} | {:.3f} | {:.3f} |\n", uavrhc::to_string(view),
             translucent ? " translucent" : "", first ? " (first)" : "", context_s, render_s, png_s,
             seconds_since(t0));
}

}  // namespace

int main(int argc, char** argv) {
  fs::path scene_file;
#ifdef UAVRHC_SOURCE_DIR
  scene_file = fs::path(UAVRHC_SOURCE_DIR) / "scenes" / "cities" / "denhaag.json";
#endif
  fs::path out_dir = fs::temp_directory_path() / "uavrhc_render_bench";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else {
      scene_file = arg;
    }
  }
  try {
    const auto t_load = Clock::now();
    std::string source;
    const uavrhc::Scene scene = load_or_generate(scene_file, source);
    const double load_s = seconds_since(t_load);
    std::size_t triangles = 0;
    for (const auto& b : scene.world.buildings) triangles += b.mesh.triangles.size();
    uavrhc::RenderRequest request = seven_path_request(scene);
    fmt::print("## Rendering: {} ({} buildings, {} triangles; scene loaded in {:.2f} s)\n\n",
               source, scene.world.buildings.size(), triangles, load_s);
    fmt::print(
        "Seven paths, 4x multisampling. The first figure of a process pays Mesa's\n"
        "start-up; target for the iso view: render + PNG write < 2 s.\n\n");
    fmt::print("| figure | context s | render s | PNG s | total s |\n");
    fmt::print("|---|---|---|---|---|\n");
    const uavrhc::View views[] = {uavrhc::View::kIso, uavrhc::View::kTop, uavrhc::View::kFront,
                                  uavrhc::View::kSide};
    for (int repeat = 0; repeat < 2; ++repeat) {
      for (const auto view : views) {
        for (bool translucent : {false, true}) {
          if (repeat == 1 && (view != uavrhc::View::kIso || translucent)) continue;
          const bool first = repeat == 0 && view == uavrhc::View::kIso && !translucent;
          time_figure(request, view, translucent, first, out_dir);
        }
      }
    }
    fmt::print("\nImages in {}\n\n", out_dir.string());
  } catch (const uavrhc::Error& e) {
    std::fprintf(stderr, "render_bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
