#pragma once

#include <functional>
#include <optional>
#include <string>

namespace uavrhc {

/// Runs `work` in a forked child process and returns the bytes it produced, or nothing when it
/// did not finish within `seconds` of wall-clock time (the child is then killed).
///
/// Why: CBC 2.10 does not check its time limit while it solves the root LP or generates root
/// cuts (coin-or/Cbc issues 231, 487, 514); on large box sets a solve with `-sec 5` was seen to
/// run for minutes. A child process can be stopped at any point without leaving the solver's
/// state behind, so the limit holds whatever CBC is doing.
/// @pre seconds > 0. `work` must not rely on threads of the parent (only the calling thread
///      exists in the child).
/// @throws SolverFailure when the process cannot be forked or the child fails without a result.
std::optional<std::string> run_with_deadline(const std::function<std::string()>& work,
                                             double seconds);

}  // namespace uavrhc
