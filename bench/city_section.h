#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "planner/scene.h"

namespace uavrhc::bench {

/// Section "city" of planner_bench (issue 10): per whole real tile at street level and per
/// generated street-grid city, `pairs` seeded start/goal pairs at street level; fixed N in
/// {5, 8, 12} and adaptive, with `goal` and `cost_to_go` side by side: reach rate, arrival M
/// against a reference (a grid shortest path's time at the limits, computed here, independently
/// of the planner's graph), M_min, in-flight solve max / median, pre-flight time (graph build
/// included), fallbacks and in-flight infeasibility. Every flight is verified against the real
/// triangles. Prints Markdown tables; returns the records.
/// `only`: one city by name (denhaag, delft, fuerth, grid1, grid2, grid3); empty: all.
/// `configs`: a comma-separated subset of the configurations, each `5`, `8`, `12` or
/// `adaptive`, optionally with `:goal` or `:cost_to_go` (empty: all eight). `settings`:
/// planner settings applied to every scene, "key=value,..." (apply_settings(); empty: the
/// scenes' own).
nlohmann::json city_section(const std::filesystem::path& root, int pairs,
                            const std::string& only = "", const std::string& configs = "",
                            const std::string& settings = "");

/// Applies "key=value,..." to `scene`: candidates, metric (inf_l1|l1|limits), time_limit,
/// preflight, rest (0|1), n_max, gap ([0, 1]), cover (bbox|footprint) and max_error ([0.1,
/// 100]). Throws std::runtime_error naming the key and what it expected.
void apply_settings(const std::string& settings, Scene& scene);

}  // namespace uavrhc::bench
