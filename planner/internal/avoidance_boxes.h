#pragma once

#include <vector>

#include "planner/planner_types.h"
#include "planner/scene.h"
#include "world/obstacle_boxes.h"
#include "world/turned_box.h"

namespace uavrhc {

/// The boxes P(k, N) avoids: the inflated obstacle boxes, in order. In the optimised
/// formulation with `levers.merge_boxes`, two boxes whose union is a box (one contains the
/// other, or they agree on two axes and meet on the third, like the halves of a wall) are
/// replaced by that union until no such pair is left; the free space is unchanged.
std::vector<TurnedBox> avoidance_boxes(const Scene& scene, const ObstacleSet& obstacles,
                                       const PlannerLevers& levers);

}  // namespace uavrhc
