// uavrhc-ompl's command line, apart from OMPL so that the fuzz harness (tests/fuzz/
// ompl_args_fuzz.cpp) reaches the same parser the program uses.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>

namespace uavrhc::app {

/// Shortest and longest `--time`, s.
inline constexpr double kMinOmplTime = 1e-3;
inline constexpr double kMaxOmplTime = 3600.0;

struct OmplArgs {
  std::string scene_file;
  std::string planner = "rrtstar";
  double time_s = 1.0;     ///< finite, in [kMinOmplTime, kMaxOmplTime]
  std::uint64_t seed = 1;  ///< in [1, kMaxOmplSeed]
  std::optional<std::string> patch;
  std::string out;
  bool quiet = false;
  bool verbose = false;
};

/// Adds uavrhc-ompl's options to `cli`, bound to `args`: strict numbers (no NaN, no sign on
/// the seed, nothing past its range), the planner one of kOmplPlanners.
void add_ompl_options(CLI::App* cli, OmplArgs* args);

}  // namespace uavrhc::app
