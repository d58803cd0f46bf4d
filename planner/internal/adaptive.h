#pragma once

#include <optional>
#include <string>
#include <vector>

#include "planner/internal/horizon_problem.h"
#include "planner/internal/receding_horizon.h"
#include "planner/planner.h"

namespace uavrhc {

/// Table 1's N_ref by obstacle count and map size (largest side: Small <= 1000 m, Middle
/// <= 5000 m, Big), unless the scene overrides it (planner.adaptive.n_ref).
int reference_horizon(const Scene& scene, int obstacle_count);

/// The optimal plan from the start and its arrival step M* (PAPER.md section 4, step 4).
struct FullPlan {
  std::optional<HorizonPlan> plan;  ///< the reaching plan, when found
  std::optional<int> m_star;
  int horizon = 0;      ///< N of the solve that produced `plan`
  std::string reason;   ///< why there is no plan
  bool proven = false;  ///< every solve proven optimal (or infeasible)
};

/// Finds the plan the paper gets from Algorithm 1 with N_0. Since the cost of P(0, N) on the
/// first N steps of any plan is at most its cost in P(0, N') for N' > N when c <= a, an
/// optimum of P(0, N) that reaches the goal is also an optimum of every longer horizon: so the
/// search solves N = M_min, then N + (obstacle-free steps still missing from the plan's last
/// state), until the plan reaches, up to N_0 * 2^n0_retries. With c > a it solves N_0 directly
/// and doubles it (n0_retries times) when the plan does not reach.
/// Each solve has planner.preflight_time_limit_s. With `graph`, the first solve starts from the
/// graph's path as a MIP start, so that a time-limited solve has a plan to fly. Every solve is
/// appended to `solves`, flagged pre-flight; the last one produced `plan`.
FullPlan find_full_plan(const Scene& scene, const ObstacleSet& obstacles, int m_min, int n0,
                        const SolveContext& context, const CostToGo* graph,
                        std::vector<SolveRecord>& solves);

/// Algorithm 2's horizon update after a non-reaching plan at step k.
struct AdaptiveUpdate {
  int next_horizon = 1;
  double rho_dis = 0.0;
  double rho_obs = 0.0;
  double w_env = 0.0;
  int region_obstacles = 0;  ///< On(k)
};

/// The adaptive horizon's bounds: [min(n_min, ceiling), ceiling] with ceiling = min(n_max,
/// N_0), or N_0 when n_max is 0 (unset values: the paper's 1 and 0).
struct HorizonClamp {
  int floor = 1;
  int ceiling = 1;
};
HorizonClamp horizon_clamp(const AdaptiveSettings& adaptive, int n0);

/// The `auto` preset's horizon rule (issue 30): the horizon follows what its solves cost, so
/// that each stays within its time limit wherever the vehicle is. The cost is read off the
/// model CBC was given, the binaries of its last round: deterministic (the same scene gives
/// the same horizons on any machine, unlike the solve's seconds) and, on these problems, what
/// the solve's time grows with. After a solve proven optimal with at most `grow_below`
/// binaries, N grows by one step; after one with more than `shrink_above`, or one that its time
/// limit stopped (or that found nothing), N shrinks by one; always within [floor, ceiling].
struct BudgetRule {
  int floor = 1;
  int ceiling = 1;
  int grow_below = 0;
  int shrink_above = 0;
  int next(int horizon, const SolveRecord& solved) const;
};

/// Binaries CBC proves per second of time limit on the horizon problems, measured on the
/// street tiles (README, "Defaults"): the budget rule shrinks the horizon past
/// kBinariesPerSecond * time_limit_s binaries and grows it below half that.
inline constexpr double kBinariesPerSecond = 250.0;

/// The budget rule of the scene's (resolved) time limit within `clamp`.
BudgetRule budget_rule(const Scene& scene, HorizonClamp clamp);

/// N = clamp(ceil(w_n * w_env * M*), 1, N_0) with w_env = w_dis * rho_dis + w_obs * rho_obs,
/// rho_dis = |p[k|k] - p[k+N|k]|_2 / |p_f - p_0|_2 and rho_obs = On(k) / On, On(k) = boxes
/// meeting the box of half-width N * dt * v_max around p[k|k].
AdaptiveUpdate adaptive_update(const Scene& scene, const ObstacleSet& obstacles,
                               const HorizonPlan& plan, int m_star, int n0);

}  // namespace uavrhc
