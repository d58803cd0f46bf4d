#pragma once

#include "world/mission.h"

namespace uavrhc {

/// A cheap lower bound on the steps of any trajectory of the double integrator (sample time
/// dt, per-axis limits |v| <= v_max, |a| <= a_max; the `poly` limits are tighter, so it bounds
/// them too) from `from` to `to`: per axis, the steps the velocity change needs and the steps
/// the distance needs when the speed grows by at most a_max dt per step up to v_max. No
/// solver; O(result) time. Returns `limit + 1` as soon as the bound exceeds `limit`.
int steps_lower_bound(const State& from, const State& to, const Vehicle& vehicle, double dt,
                      int limit);

}  // namespace uavrhc
