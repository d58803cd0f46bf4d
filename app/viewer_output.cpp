#include "app/viewer_output.h"

#include <fmt/format.h>

#include "render/viewer_html.h"

namespace uavrhc::app {
namespace {

// The scene's terrain entries (`"terrain": true`) are the terrain layer.
ViewerRequest request_for(const Scene& scene, const ObstacleSet& obstacles) {
  ViewerRequest request;
  request.world = &scene.world;
  request.mission = &scene.mission;
  request.boxes = &obstacles;
  request.translucent_buildings = true;
  for (const Building& b : scene.world.buildings) {
    if (b.terrain) request.terrain.push_back(b.mesh);
  }
  return request;
}

}  // namespace

void check_viewer_scene(const Scene& scene, const ObstacleSet& obstacles) {
  check_viewer_request(request_for(scene, obstacles));
}

void write_run_viewer(const Scene& scene, const ObstacleSet& obstacles,
                      const StrategyOutcome& outcome, const std::filesystem::path& dir) {
  ViewerRequest request = request_for(scene, obstacles);
  request.paths = {PathInput{outcome.result.trajectory, strategy_label(outcome.result), {}}};
  request.title = fmt::format("{}: {}", scene.world.name, strategy_label(outcome.result));
  write_viewer_html(dir / "viewer.html", request);
}

void write_compare_viewer(const Scene& scene, const ObstacleSet& obstacles,
                          const std::vector<StrategyOutcome>& outcomes,
                          const std::filesystem::path& dir) {
  ViewerRequest request = request_for(scene, obstacles);
  for (const StrategyOutcome& o : outcomes) {
    request.paths.push_back(PathInput{o.result.trajectory, strategy_label(o.result), {}});
  }
  request.title = fmt::format("{}: all strategies", scene.world.name);
  write_viewer_html(dir / "viewer.html", request);
}

void write_view(const Scene& scene, const ObstacleSet& obstacles,
                const std::vector<std::pair<Trajectory, std::string>>& paths, bool translucent,
                const std::string& title, const std::filesystem::path& file) {
  ViewerRequest request = request_for(scene, obstacles);
  for (const auto& [trajectory, label] : paths) request.paths.push_back({trajectory, label, {}});
  request.translucent_buildings = translucent;
  request.title = title;
  write_viewer_html(file, request);
}

}  // namespace uavrhc::app
