// What `run` and `compare` check before they plan (README, "Command line"): the horizons, every
// output name, the viewer's caps. See app/output_stage.h for the rule.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "app/output_stage.h"
#include "planner/scene.h"
#include "world/obstacle_boxes.h"

namespace uavrhc::app {

/// Longest horizon `--horizon` and `--horizons` take: the sweep spec's cap. A horizon is also
/// at most the scene's `planner.max_steps` (a longer one plans steps the run never flies).
inline constexpr int kMaxHorizon = 1000;
/// Most entries `compare --horizons` takes (a longer list is a sweep).
inline constexpr int kMaxCompareHorizons = 20;

/// `option` (--horizon) holds `n`: an integer in [1, min(kMaxHorizon, planner.max_steps)].
/// @throws Error naming the option, the value and the range.
void require_horizon(const std::string& option, long long n, const Scene& scene);

/// `--horizons`: each as require_horizon(), no value twice (each has one output folder), at
/// most kMaxCompareHorizons of them.
/// @throws Error naming the option.
void require_horizons(const std::string& option, const std::vector<int>& horizons,
                      const Scene& scene);

/// Before `run` plans into `dir`: every output name free for a file (not a folder), and the
/// viewer's caps when it is written.
/// @throws Error naming the path or the cap.
void require_run_outputs(const Scene& scene, const ObstacleSet& obstacles,
                         const std::filesystem::path& dir, bool no_render, bool no_viewer);

/// The same for `compare`: one folder per strategy (`folders`), its table files, its figures
/// (for these fixed `horizons`) and its viewer.
void require_compare_outputs(const Scene& scene, const ObstacleSet& obstacles,
                             const std::filesystem::path& dir,
                             const std::vector<std::string>& folders,
                             const std::vector<int>& horizons, bool no_render, bool no_viewer);

}  // namespace uavrhc::app
