#include "app/preflight.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "app/figures.h"
#include "app/viewer_output.h"

namespace fs = std::filesystem;

namespace uavrhc::app {
namespace {

std::string range_text(const Scene& scene) {
  const int hi = std::min(kMaxHorizon, scene.planner.max_steps);
  return fmt::format("[1, {}] (at most {} and at most the scene's planner.max_steps = {})", hi,
                     kMaxHorizon, scene.planner.max_steps);
}

}  // namespace

void require_horizon(const std::string& option, long long n, const Scene& scene) {
  if (n < 1 || n > std::min(kMaxHorizon, scene.planner.max_steps)) {
    throw Error(fmt::format("{}: expected an integer in {}, got {}", option, range_text(scene), n));
  }
}

void require_horizons(const std::string& option, const std::vector<int>& horizons,
                      const Scene& scene) {
  if (horizons.size() > static_cast<std::size_t>(kMaxCompareHorizons)) {
    throw Error(fmt::format(
        "{}: {} horizons: expected at most {} (one flight and one folder each; a larger grid is "
        "a sweep: `uavrhc sweep plan`)",
        option, horizons.size(), kMaxCompareHorizons));
  }
  std::set<int> seen;
  for (const int n : horizons) {
    require_horizon(option, n, scene);
    if (!seen.insert(n).second) {
      throw Error(fmt::format(
          "{}: {} is listed twice: expected each horizon once (each has one folder, fixed_N{})",
          option, n, n));
    }
  }
}

void require_run_outputs(const Scene& scene, const ObstacleSet& obstacles, const fs::path& dir,
                         bool no_render, bool no_viewer) {
  require_outcome_targets(dir);
  if (!no_render) {
    for (const std::string& f : run_figure_files()) require_file_target(dir / f, "a figure");
  }
  if (!no_viewer) {
    require_file_target(dir / "viewer.html", "the viewer");
    check_viewer_scene(scene, obstacles);
  }
}

void require_compare_outputs(const Scene& scene, const ObstacleSet& obstacles, const fs::path& dir,
                             const std::vector<std::string>& folders,
                             const std::vector<int>& horizons, bool no_render, bool no_viewer) {
  for (const std::string& folder : folders) require_outcome_targets(dir / folder);
  for (const char* table : {"table.csv", "table.md"}) {
    require_file_target(dir / table, "the comparison's table");
  }
  if (!no_render) {
    for (const std::string& f : compare_figure_files(horizons)) {
      require_file_target(dir / f, "a figure");
    }
  }
  if (!no_viewer) {
    require_file_target(dir / "viewer.html", "the viewer");
    check_viewer_scene(scene, obstacles);
  }
}

}  // namespace uavrhc::app
