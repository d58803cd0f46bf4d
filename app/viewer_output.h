#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "app/report.h"
#include "planner/scene.h"
#include "world/obstacle_boxes.h"
#include "world/trajectory.h"

namespace uavrhc::app {

/// What the viewer of this scene would refuse (its caps: render/viewer_html.h), checked
/// before planning. The paths of a run or a comparison stay within the caps by the scene's own
/// limits (max_steps, the number of strategies).
/// @throws Error as check_viewer_request().
void check_viewer_scene(const Scene& scene, const ObstacleSet& obstacles);

/// `run`: viewer.html with the executed path (the colour of its PNG figures).
void write_run_viewer(const Scene& scene, const ObstacleSet& obstacles,
                      const StrategyOutcome& outcome, const std::filesystem::path& dir);

/// `compare`: viewer.html with every strategy, in the colours of paths_iso.png.
void write_compare_viewer(const Scene& scene, const ObstacleSet& obstacles,
                          const std::vector<StrategyOutcome>& outcomes,
                          const std::filesystem::path& dir);

/// `view`: the scene and any trajectories (labels: their folder names) as one HTML file.
void write_view(const Scene& scene, const ObstacleSet& obstacles,
                const std::vector<std::pair<Trajectory, std::string>>& paths, bool translucent,
                const std::string& title, const std::filesystem::path& file);

}  // namespace uavrhc::app
