#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

namespace uavrhc {

/// When work must stop (OMPL's PlannerTerminationCondition): a wall-clock deadline and, for a
/// flight, its step limits. One object carries them from the flight down to every
/// MilpSolver::solve(): a solve stops at the earlier of its own limit and the caller's
/// deadline (sooner()). A plain value: copy it freely.
///
/// @code
///   const Termination flight = Termination{}.with_steps(200, 20);
///   const Termination solve = flight.sooner(0.4);  // this solve: 0.4 s from now at the latest
///   options.termination = solve;
/// @endcode
class Termination {
 public:
  using Clock = std::chrono::steady_clock;

  /// No deadline and no step limit.
  Termination() = default;

  /// A deadline `seconds` from now (<= 0 or NaN: already passed; huge: capped at a year).
  static Termination after(double seconds) { return Termination{}.sooner(seconds); }

  /// This termination with its deadline no later than `seconds` from now.
  Termination sooner(double seconds) const {
    Termination t = *this;
    const double s = std::isnan(seconds) ? 0.0 : std::clamp(seconds, 0.0, kYear);
    const Clock::time_point at = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                    std::chrono::duration<double>(s));
    t.deadline_ = deadline_ ? std::min(*deadline_, at) : at;
    return t;
  }

  /// This termination with a flight's step limits: `max_steps` steps in all, and `stall_steps`
  /// steps without a new closest approach to the goal.
  Termination with_steps(int max_steps, int stall_steps) const {
    Termination t = *this;
    t.max_steps_ = max_steps;
    t.stall_steps_ = stall_steps;
    return t;
  }

  bool has_deadline() const { return deadline_.has_value(); }
  bool expired() const { return deadline_ && Clock::now() >= *deadline_; }
  /// Seconds to the deadline (0 once passed; +infinity without one).
  double seconds_left() const {
    if (!deadline_) return std::numeric_limits<double>::infinity();
    return std::max(0.0, std::chrono::duration<double>(*deadline_ - Clock::now()).count());
  }

  int max_steps() const { return max_steps_; }
  int stall_steps() const { return stall_steps_; }

  /// Why a flight at step `k`, whose last closest approach was at step `best_k`, must end
  /// ("not reached after max_steps ...", "no progress ..."), or nothing.
  std::optional<std::string> ends_flight(int k, int best_k) const {
    if (k >= max_steps_) {
      return "not reached after max_steps = " + std::to_string(max_steps_) + " steps";
    }
    if (k - best_k >= stall_steps_) {
      return "no progress: no closer approach to the goal for " + std::to_string(stall_steps_) +
             " steps (stall_steps)";
    }
    return std::nullopt;
  }

 private:
  static constexpr double kYear = 365.0 * 86400.0;
  std::optional<Clock::time_point> deadline_;
  int max_steps_ = std::numeric_limits<int>::max();
  int stall_steps_ = std::numeric_limits<int>::max();
};

}  // namespace uavrhc
