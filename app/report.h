#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "planner/planner.h"
#include "planner/scene.h"
#include "world/collision_check.h"

namespace uavrhc::app {

/// One strategy's outcome as the app reports it: the planner's result and its verification.
struct StrategyOutcome {
  std::string folder;  ///< output sub-folder (compare) or "" (run)
  RunResult result;
  VerificationReport verification;
};

/// The median of `values` (the mean of the middle two for an even count; 0 for none).
double median(std::vector<double> values);

/// Per-solve figures of a run. The adaptive strategy's M* solves happen before take-off: they
/// count in the totals but not in the in-flight (real-time) mean, median and max.
struct SolveFigures {
  int solves = 0;
  double total_s = 0.0;
  double mean_s = 0.0;    ///< in flight
  double median_s = 0.0;  ///< in flight
  double max_s = 0.0;     ///< in flight
  double preflight_s = 0.0;
  double cpu_s = 0.0;  ///< the solver's CPU seconds, all solves
  long nodes = 0;
  int max_binaries = 0;
  double mean_binaries = 0.0;
  int fallbacks = 0;
  int at_limit = 0;  ///< solves that a time limit stopped
};
SolveFigures figures(const RunResult& result);

/// summary.json (DESIGN.md): scene, strategy, horizon, reached, arrival_step, cost, solves,
/// times, m_star, verification, and more.
std::string summary_json(const Scene& scene, const StrategyOutcome& outcome);

/// The fields of summary.json that are the run's alone (strategy to chosen, in its order):
/// what a benchmark records of a run it flew.
nlohmann::ordered_json run_json(const RunResult& result);

/// steps.csv: one row per MILP solved.
std::string steps_csv(const RunResult& result);

/// steps.csv's header: its column names, comma-separated (no newline).
std::string steps_csv_header();

/// One solve as JSON: steps.csv's columns by name (preflight and fallback true or false).
nlohmann::ordered_json solve_json(const SolveRecord& solve);

/// The label of a strategy in tables and legends: "N = 5", "Adaptive", "Full", "Fuel (N = 10)".
std::string strategy_label(const RunResult& result);

/// table.csv: `strategy,horizon,solves,total_solve_s,mean_solve_s,max_solve_s,arrival_step,
/// cost,reached,...`.
std::string table_csv(const std::vector<StrategyOutcome>& outcomes);

/// table.md: the paper's Table 2 layout, plus collision-free and pre-flight columns.
std::string table_markdown(const Scene& scene, const std::vector<StrategyOutcome>& outcomes);

/// One line per value the run chose for itself ("  chosen: /planner/time_limit_s = 0.4 (...)").
std::string chosen_lines(const std::vector<ChosenValue>& chosen);

/// The short human summary `run` prints, the chosen values among its closing lines.
std::string human_summary(const Scene& scene, const StrategyOutcome& outcome);

}  // namespace uavrhc::app
