#pragma once

#include <functional>
#include <memory>
#include <optional>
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

  /// The registry name ("full", "fixed", ...): its row's, given when make_strategy() made it.
  const std::string& name() const { return name_; }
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

  friend std::unique_ptr<Strategy> make_strategy(const StrategySpec& spec);

 protected:
  Strategy() = default;

 private:
  /// The strategy's own part, after run()'s common set-up; writes into flight's result.
  virtual void fly(Flight& flight) const = 0;

  std::string name_;
};

/// One row of the strategy registry: a strategy described by data (issue 31). The programs
/// read everything they show or choose about a strategy from its row, never from its name;
/// adding a strategy is one file (its class) and one row.
struct StrategyInfo {
  std::string name;  ///< registry and command-line name, e.g. "fixed"
  /// In tables and legends; "{N}" stands for the horizon flown: "N = {N}", "Fuel (N = {N})".
  std::string label;
  /// In charts of many categories: the label without its horizon ("Fuel"); empty: `label`.
  std::string short_label;
  bool fixed_horizon = false;  ///< made with a horizon N (--horizon, a sweep's `horizon`)
  /// `compare` flies it after its fixed horizons, in this order (1, 2, ...); 0: not at all.
  int compare_order = 0;
  bool against_fixed = false;  ///< `compare` draws its path against each fixed N (Figure 2)
  /// Makes the strategy; `horizon` is N for a fixed-horizon row (else 0).
  /// @throws Error for a bad N.
  std::function<std::unique_ptr<Strategy>(int horizon)> make;
};

/// The registry, in the order the programs list it: full, fixed, adaptive, fuel, realtime, then
/// the rows register_strategy() added.
const std::vector<StrategyInfo>& strategy_registry();

/// The row of `name`. @throws Error for an unknown name, listing the known ones.
const StrategyInfo& strategy_info(const std::string& name);

/// Adds a row (a strategy of a test's or of a program that links the library), before any run
/// starts: lookups are not synchronised with it.
/// @throws Error for an empty or taken name, an empty label or no factory.
void register_strategy(StrategyInfo info);

/// The row's label for a run that flew `horizon` ("{N}" replaced; "-" without one).
std::string strategy_label(const StrategyInfo& info, const std::optional<int>& horizon);

/// The registry's names, in its order.
std::vector<std::string> strategy_names();

/// The strategy `spec` names.
/// @throws Error for an unknown name (listing the known ones) or `fixed` with N < 1.
std::unique_ptr<Strategy> make_strategy(const StrategySpec& spec);

/// make_strategy(spec)->run(scene, obstacles, options).
RunResult run_strategy(const StrategySpec& spec, const Scene& scene, const ObstacleSet& obstacles,
                       const RunOptions& options = {});

}  // namespace uavrhc
