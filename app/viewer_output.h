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
