#include "world/internal/contained_boxes.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "world/xy_grid.h"

namespace uavrhc::internal {
namespace {

// The cells of the lookup, m.
constexpr double kCellM = 16.0;

// Whether box j holds box i.
bool holds(const TurnedBox& bj, const TurnedBox& bi) {
  if (bj.same_frame(bi)) return bj.local().contains(bi.local());
  for (const Eigen::Vector3d& p : bi.corners()) {
    if (!bj.contains(p)) return false;
  }
  return true;
}

bool identical(const TurnedBox& a, const TurnedBox& b) {
  return a.same_frame(b) && a.local().isApprox(b.local(), 0.0);
}

}  // namespace

std::vector<bool> contained_boxes(const std::vector<TurnedBox>& boxes) {
  // World bounds of every box, computed once.
  std::vector<Eigen::AlignedBox3d> bounds_of(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) bounds_of[i] = boxes[i].bounds();
  // Sorting by min x lets the scan stop early; ties keep the earlier box.
  std::vector<std::size_t> order(boxes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return bounds_of[a].min().x() < bounds_of[b].min().x();
  });
  Eigen::AlignedBox3d all;
  for (const Eigen::AlignedBox3d& b : bounds_of) all.extend(b);
  XyGrid grid;
  grid.cell = kCellM;
  if (!all.isEmpty()) {
    grid.x0 = all.min().x();
    grid.y0 = all.min().y();
    grid.nx = std::max(1, static_cast<int>(std::ceil(all.sizes().x() / kCellM)));
    grid.ny = std::max(1, static_cast<int>(std::ceil(all.sizes().y() / kCellM)));
  }
  XyBuckets<std::size_t> listed(grid);  // each cell's boxes in sorted order
  for (const std::size_t i : order) listed.insert(i, grid.cells_over(bounds_of[i]));
  std::vector<bool> removed(boxes.size(), false);
  for (const std::size_t i : order) {
    const Eigen::AlignedBox3d& bi = bounds_of[i];
    const Eigen::Vector3d c = bi.center();
    for (const std::size_t j : listed.at(grid.column(c.x()), grid.row(c.y()))) {
      if (bounds_of[j].min().x() > bi.min().x()) break;  // cannot contain bi
      if (j == i || removed[j] || !holds(boxes[j], boxes[i])) continue;
      if (identical(boxes[j], boxes[i]) && j > i) continue;  // identical: keep the earlier one
      removed[i] = true;
      break;
    }
  }
  return removed;
}

}  // namespace uavrhc::internal
