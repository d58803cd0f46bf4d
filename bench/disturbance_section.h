#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace uavrhc::bench {

/// What `planner_bench --only disturbance` flies (issue 32).
struct DisturbanceOptions {
  int pairs = 0;  ///< street pairs per real tile (Delft, Den Haag, Fuerth); 0: paper scenes only
  int seeds = 2;  ///< gust seeds per flight (the issue's grid: 5)
  bool grid = false;  ///< the issue's whole grid of disturbances (else a documented subset)
};

/// Section "disturbance" of planner_bench (issue 32): fixed N = 8 flown under wind, Dryden
/// gusts and acceleration error, with and without robust tightening, on the paper's two scenes
/// (and street pairs of the real tiles with `pairs`), each disturbance with `seeds` gust seeds
/// (the wind's direction drawn from the seed too). Every flown path is judged at its fine step
/// against the real triangles and against the planner's inflated boxes. Per row: reach,
/// collisions, flights that entered the margin, minimum clearance, arrival against the calm
/// flight, in-flight solve times and infeasible in-flight solves. Prints Markdown.
nlohmann::json disturbance_section(const std::filesystem::path& root,
                                   const DisturbanceOptions& options);

}  // namespace uavrhc::bench
