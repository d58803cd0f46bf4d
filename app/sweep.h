// `uavrhc sweep plan|collect|run`: grids of runs (issue 14). README, "Sweeps".
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace uavrhc::app {

/// OMPL planners the adapter (`uavrhc-ompl`) and a sweep spec accept: OMPL 1.5.2's
/// asymptotically optimal geometric planners.
inline constexpr const char* kOmplPlanners[] = {
    "rrtstar", "informed_rrtstar", "bitstar", "abitstar", "aitstar",
    "prmstar", "lazyprmstar",      "fmt",     "lbtrrt",   "sst"};

/// The largest seed uavrhc-ompl takes: OMPL 1.5.2 keeps 32 bits of it (and takes 0 as 1, so
/// the smallest is 1).
constexpr std::uint64_t kMaxOmplSeed = 4294967295ULL;

/// Most runs a spec may expand to (a hostile or mistyped grid is refused before it expands).
constexpr long long kMaxSweepRuns = 100000;

/// Reads SPEC, draws the start/goal pairs, writes DIR/runs.json and DIR/patches/<id>.json.
/// `programs_dir` is where `uavrhc` and `uavrhc-ompl` are (recorded in runs.json).
/// @throws Error naming the spec file and the JSON pointer of a bad field.
int sweep_plan(const std::filesystem::path& spec_file, const std::filesystem::path& out_dir,
               const std::filesystem::path& programs_dir, bool quiet);

/// Merges DIR/runs/<id>/{outcome.json,summary.json,steps.csv,trajectory.csv} into
/// DIR/results.sqlite, DIR/results.csv, DIR/summary.md and DIR/figures/*.png; prints the
/// side-by-side table.
int sweep_collect(const std::filesystem::path& dir, bool no_render, bool quiet);

/// Runs snakemake on DIR's plan (local cores, or Slurm with `slurm` holding sbatch's extra
/// arguments), then sweep_collect().
int sweep_run(const std::filesystem::path& dir, int cores, const std::optional<std::string>& slurm,
              int jobs, const std::filesystem::path& snakefile, bool no_render, bool quiet);

}  // namespace uavrhc::app
