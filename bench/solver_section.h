#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace uavrhc::bench {

/// Section "solver" of planner_bench (issue 12): the per-solve overhead beyond CBC's own time
/// of each way to run CBC, side by side in one run: the old fork per solve (reproduced here),
/// the persistent worker (the default) and in process. (1) A trivial model's solve wall time;
/// (2) wall minus the solver's CPU per solve over a real receding run (paper scene one,
/// fixed N = 8), whose trajectories must be identical; (3) a hard root (a dense knapsack that
/// keeps CBC in its root for seconds) with a 1 s limit: when each returns. Prints Markdown.
nlohmann::json solver_section(const std::filesystem::path& root, bool quick);

}  // namespace uavrhc::bench
