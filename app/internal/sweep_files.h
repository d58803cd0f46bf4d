// The files of a sweep folder as `sweep plan` writes and `sweep collect` reads them back, each
// parsed from its text and checked field by field (README, "Sweeps"): a hand-edited or damaged
// file is bad input naming the file and the JSON pointer (or the line and column), never an
// internal error. Separate from the commands so that the fuzz harnesses (tests/fuzz/
// sweep_spec_fuzz.cpp, collect_fuzz.cpp) reach the same readers.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace uavrhc::app {

/// Parses and checks a sweep spec's text as `sweep plan` does (scene files resolve against
/// `file`'s folder and must exist); returns the number of runs its grid expands to.
/// @throws Error naming `file` and the JSON pointer.
long long check_sweep_spec(const std::string& text, const std::filesystem::path& file);

/// Largest files `sweep collect` reads (a hostile folder cannot make it read without end):
/// runs.json of 100,000 runs on scene one is 77 MB (its JSON document takes about ten times
/// that while it is read); a run's files are far below theirs (a run has at most 10,001
/// trajectory rows and one steps.csv row a solve).
inline constexpr std::uintmax_t kMaxPlanBytes = 256ull << 20;
inline constexpr std::uintmax_t kMaxRunFileBytes = 64ull << 20;
/// Most solves (steps.csv rows) a collect takes, over every run.
inline constexpr std::size_t kMaxSweepSolves = 10000000;
/// Longest arrival, in steps, that a summary may report (the scene's max_steps is at most
/// 10,000; the OMPL peer's timing may take more).
inline constexpr std::int64_t kMaxArrivalStep = 10000000;

/// One run of runs.json: what collect reads of it.
struct PlannedRun {
  std::string id;       ///< 16 hex digits, unique
  std::string case_id;  ///< 16 hex digits
  std::string scene;
  std::optional<std::int64_t> pair;
  std::optional<Eigen::Vector3d> start, goal;  ///< both or neither
  std::string strategy;
  std::optional<std::int64_t> horizon;  ///< fixed: required
  std::optional<std::string> planner;   ///< ompl: required
  std::optional<double> time_s;         ///< ompl: required
  std::optional<std::int64_t> seed;     ///< ompl: required
  nlohmann::json overrides;             ///< an object
  std::int64_t repeat = 0;
};

struct SweepPlan {
  std::string sweep;             ///< "" when absent
  std::vector<PlannedRun> runs;  ///< at least one, at most kMaxSweepRuns
};

/// runs.json. @throws Error naming `file` and the field.
SweepPlan parse_sweep_plan(const std::string& text, const std::string& file);

/// runs/<id>/outcome.json (workflows/run_one.sh).
struct RunOutcome {
  std::string status;  ///< ok | failed | bad_input | timeout | crashed
  std::int64_t exit_status = 0;
  double wall_s = 0;
};
RunOutcome parse_run_outcome(const std::string& text, const std::string& file);

/// What collect reads of runs/<id>/summary.json (`uavrhc run`, `uavrhc-ompl`).
struct RunSummary {
  bool reached = false;
  std::optional<std::int64_t> arrival_step;
  std::optional<double> cost;
  std::int64_t solves = 0;
  double total_solve_s = 0, mean_solve_s = 0, max_solve_s = 0;
  double dt = 0;
  std::string reason;
  bool collision_free = false, within_limits = false;
  std::optional<double> min_clearance_m;
};
RunSummary parse_run_summary(const std::string& text, const std::string& file);

/// One row of steps.csv, every number finite and in its range.
struct SolveRow {
  std::int64_t k = 0, horizon = 0, obstacles = 0, binaries = 0, constraints = 0;
  std::string status;
  double objective = 0, solve_s = 0;
  std::int64_t nodes = 0, preflight = 0, fallback = 0, rounds = 0;
  double cpu_s = 0;
};

/// steps.csv; `each` is called with every row, in order (rows are not kept: a sweep's solves
/// go to the database as they are read). @throws Error naming `file`, the line and the column.
void parse_steps_csv(const std::string& text, const std::string& file,
                     const std::function<void(const SolveRow&)>& each);

}  // namespace uavrhc::app
