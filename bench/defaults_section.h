#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace uavrhc::bench {

/// What `planner_bench --only defaults` flies (issue 30).
struct DefaultsOptions {
  int pairs = 20;          ///< seeded start/goal pairs per tile
  std::string only;        ///< one tile by name (denhaag, delft, fuerth, grid1..3, or an
                           ///< extra scene's name); empty: all
  std::string strategies;  ///< comma list of fixed8, adaptive, fuel, realtime; empty: all
  std::string covers;      ///< comma list of bbox, footprint; empty: both
  std::vector<std::filesystem::path> scenes;  ///< further tiles (e.g. a city nobody tuned for)
  std::filesystem::path out;                  ///< where the figures go (defaults_*.png)
};

/// Section "defaults" of planner_bench (issue 30): scenes that give only the map, the buildings,
/// start and goal (the shipped street tiles, the generated street cities and `options.scenes`),
/// flown with every planner setting at its default: fixed N = 8, adaptive, fuel and realtime,
/// each with `bbox` and with `footprint` covers (the generated cities' boxes are their own
/// cover: one row). Per row: reach, collisions against the real triangles, arrival against
/// M_kin and the grid reference M_ref (bench/street_pairs.h, independent of the planner),
/// in-flight max and median solve, pre-flight (graph included), solves stopped by their time
/// limit, the horizons flown, and the spread of every value the planner chose. Prints Markdown
/// tables, writes the figures, returns every flight's record.
nlohmann::json defaults_section(const std::filesystem::path& root, const DefaultsOptions& options);

}  // namespace uavrhc::bench
