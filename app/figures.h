#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/report.h"
#include "planner/scene.h"
#include "world/obstacle_boxes.h"
#include "world/trajectory.h"

namespace uavrhc::app {

/// The files write_run_figures() writes into its folder.
std::vector<std::string> run_figure_files();

/// The files write_compare_figures() writes, with these fixed horizons and an adaptive run.
std::vector<std::string> compare_figure_files(const std::vector<int>& horizons);

/// `run`: iso.png, top.png and front.png of the executed path.
void write_run_figures(const Scene& scene, const ObstacleSet& obstacles,
                       const StrategyOutcome& outcome, const std::filesystem::path& dir);

/// `compare`: every strategy overlaid (the paper's Figure 1, iso and top), the adaptive path
/// against each fixed N (Figure 2), and the cost / mean-solve-time chart (Figure 3).
void write_compare_figures(const Scene& scene, const ObstacleSet& obstacles,
                           const std::vector<StrategyOutcome>& outcomes,
                           const std::filesystem::path& dir);

/// `render`: one view of the scene and the given trajectories.
void write_render(const Scene& scene, const std::optional<ObstacleSet>& boxes,
                  const std::vector<std::pair<Trajectory, std::string>>& paths,
                  const std::string& view, int width, int height, bool translucent,
                  const std::string& title, const std::filesystem::path& file);

}  // namespace uavrhc::app
