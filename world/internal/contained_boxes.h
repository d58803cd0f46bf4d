// The one "drop contained boxes" pass: of the footprint cover's boxes and of the planner's
// obstacle boxes.
#pragma once

#include <vector>

#include "world/turned_box.h"

namespace uavrhc::internal {

/// Which boxes lie inside another box of the list: in one frame as axis-aligned boxes, across
/// frames by the corners (a box is convex). Of identical boxes (one frame, equal bounds) the
/// first is kept. The result does not depend on the order the boxes are tested in: a box is
/// dropped exactly when some box that is not dropped holds it (containment is transitive), so
/// what stays are the maximal boxes, the first of identical ones.
///
/// Near linear with thousands of boxes: a box that contains another contains its centre, so
/// only boxes listed in the 16 m cell of the other's centre are tried (XyGrid), in order of
/// their lowest x until one starts beyond the other's.
std::vector<bool> contained_boxes(const std::vector<TurnedBox>& boxes);

}  // namespace uavrhc::internal
