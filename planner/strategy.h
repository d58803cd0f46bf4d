#pragma once

#include <memory>
#include <string>
#include <vector>

#include "planner/planner.h"

namespace uavrhc {

/// What a strategy is made from: its registry name and, for `fixed`, the horizon N.
struct StrategySpec {
  std::string name = "adaptive";
  int horizon = 0;  ///< N of `fixed` (>= 1); ignored by the others
};

/// A horizon strategy of PAPER.md sections 3-4: how N is chosen before and during the flight.
/// One class per strategy behind this interface, made by name through make_strategy().
/// Strategies hold only their parameters: one object may run any number of scenes, from any
/// number of threads. Non-copyable (held by pointer, like OMPL's planners).
class Strategy {
 public:
  virtual ~Strategy() = default;
  Strategy(const Strategy&) = delete;
  Strategy& operator=(const Strategy&) = delete;

  /// The registry name ("full", "fixed", ...).
  virtual std::string name() const = 0;
  /// The fixed N the strategy was made with, when it has one.
  virtual std::optional<int> fixed_horizon() const { return std::nullopt; }

  /// Plans the scene's query and flies it: validates the query (validate_query()), computes
  /// M_min, builds the cost-to-go where the scene asks for it, then runs the strategy's
  /// receding-horizon loop. Expected failures (not reached, infeasible, no solution within the
  /// time limit) are in the result, not exceptions.
  /// @throws Error for a bad scene.
  RunResult run(const Scene& scene, const ObstacleSet& obstacles,
                const RunOptions& options = {}) const;

  /// What a strategy's flight works on (defined in planner/internal/flight.h).
  struct Flight;

 protected:
  Strategy() = default;

 private:
  /// The strategy's own part, after run()'s common set-up; writes into flight's result.
  virtual void fly(Flight& flight) const = 0;
};

/// The registry's names, in the order the CLI lists them.
const std::vector<std::string>& strategy_names();

/// The strategy `spec` names.
/// @throws Error for an unknown name (listing the known ones) or `fixed` with N < 1.
std::unique_ptr<Strategy> make_strategy(const StrategySpec& spec);

/// make_strategy(spec)->run(scene, obstacles, options).
RunResult run_strategy(const StrategySpec& spec, const Scene& scene, const ObstacleSet& obstacles,
                       const RunOptions& options = {});

}  // namespace uavrhc
