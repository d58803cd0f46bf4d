#include "planner/internal/avoidance_boxes.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "world/xy_grid.h"

namespace uavrhc {

namespace {

// The union of a and b when it is a box (of one frame).
std::optional<TurnedBox> box_union(const TurnedBox& ta, const TurnedBox& tb) {
  if (!ta.same_frame(tb)) return std::nullopt;
  const Eigen::AlignedBox3d& a = ta.local();
  const Eigen::AlignedBox3d& b = tb.local();
  constexpr double kTol = 1e-9;
  if (a.contains(b)) return ta;
  if (b.contains(a)) return tb;
  int differ = -1;
  for (int j = 0; j < 3; ++j) {
    const bool same =
        std::abs(a.min()[j] - b.min()[j]) <= kTol && std::abs(a.max()[j] - b.max()[j]) <= kTol;
    if (same) continue;
    if (differ >= 0) return std::nullopt;
    differ = j;
  }
  if (differ < 0) return ta;
  const int j = differ;
  if (a.max()[j] < b.min()[j] - kTol || b.max()[j] < a.min()[j] - kTol) return std::nullopt;
  return TurnedBox(a.merged(b), ta.yaw());
}

}  // namespace

namespace {

// The boxes whose closed bounds meet a query box, over the world's x-y grid (boxes grow when
// merged: they are re-inserted, and stale entries are filtered by the caller's own test); cells
// twice the boxes' mean spacing, at most 4096 a side.
// Boxes must not be empty.
XyBuckets<int> box_grid(const std::vector<TurnedBox>& boxes) {
  Eigen::AlignedBox3d bounds;
  for (const auto& b : boxes) bounds.extend(b.bounds());
  XyGrid g;
  g.x0 = bounds.min().x();
  g.y0 = bounds.min().y();
  const double area = std::max(1.0, bounds.sizes().head<2>().prod());
  g.cell = std::max(1.0, std::sqrt(area / std::max<std::size_t>(1, boxes.size())) * 2.0);
  g.nx = std::max(1, std::min(4096, static_cast<int>(bounds.sizes().x() / g.cell) + 1));
  g.ny = std::max(1, std::min(4096, static_cast<int>(bounds.sizes().y() / g.cell) + 1));
  XyBuckets<int> grid(g);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    grid.insert(static_cast<int>(i), g.cells_over(boxes[i].bounds()));
  }
  return grid;
}

// Boxes of one frame that touch (only those can merge).
bool touch(const TurnedBox& ta, const TurnedBox& tb) {
  if (!ta.same_frame(tb)) return false;
  const Eigen::AlignedBox3d& a = ta.local();
  const Eigen::AlignedBox3d& b = tb.local();
  constexpr double kTol = 1e-9;
  for (int j = 0; j < 3; ++j) {
    if (a.max()[j] < b.min()[j] - kTol || b.max()[j] < a.min()[j] - kTol) return false;
  }
  return true;
}

}  // namespace

std::vector<TurnedBox> avoidance_boxes(const Scene& scene, const ObstacleSet& obstacles,
                                       const PlannerLevers& levers) {
  std::vector<TurnedBox> boxes;
  for (const ObstacleBox& b : obstacles.boxes) boxes.push_back(b.inflated);
  if (scene.planner.formulation != Formulation::kOptimised || !levers.merge_boxes) return boxes;
  // Repeatedly merge the first pair (i, j), i < j in list order, whose union is a box, into i.
  // Only boxes that touch can merge, so candidates come from a grid; after a merge into i the
  // only pairs that can have become mergeable involve i, so the scan resumes with the rows
  // before i that touch it, then row i, and goes on: the same merges in the same order as a
  // scan that restarts from the first pair after each merge, in O(n k) instead of O(n^3).
  const int n = static_cast<int>(boxes.size());
  if (n < 2) return boxes;  // nothing to merge (and no bounds to grid)
  std::vector<char> alive(static_cast<std::size_t>(n), 1);
  XyBuckets<int> grid = box_grid(boxes);
  // Ids (ascending, unique) of the boxes inserted over cells that box i meets.
  auto near = [&](int i) {
    return grid.ids_over(grid.grid().cells_over(boxes[static_cast<std::size_t>(i)].bounds()));
  };
  // The first j > i (alive) whose union with i is a box, or -1.
  auto partner_after = [&](int i) {
    for (int j : near(i)) {
      if (j <= i || !alive[static_cast<std::size_t>(j)]) continue;
      if (!touch(boxes[static_cast<std::size_t>(i)], boxes[static_cast<std::size_t>(j)])) continue;
      if (box_union(boxes[static_cast<std::size_t>(i)], boxes[static_cast<std::size_t>(j)])) {
        return j;
      }
    }
    return -1;
  };
  auto merge = [&](int i, int j) {
    boxes[static_cast<std::size_t>(i)] =
        *box_union(boxes[static_cast<std::size_t>(i)], boxes[static_cast<std::size_t>(j)]);
    alive[static_cast<std::size_t>(j)] = 0;
    grid.insert(i, grid.grid().cells_over(boxes[static_cast<std::size_t>(i)].bounds()));
  };
  for (int i = 0; i < n; ++i) {
    if (!alive[static_cast<std::size_t>(i)]) continue;
    int row = i;
    for (int j = partner_after(row); j >= 0; j = partner_after(row)) {
      merge(row, j);
      // A row before `row` that now merges with it comes first.
      for (bool earlier = true; earlier;) {
        earlier = false;
        for (int r : near(row)) {
          if (r >= row || !alive[static_cast<std::size_t>(r)]) continue;
          if (!touch(boxes[static_cast<std::size_t>(r)], boxes[static_cast<std::size_t>(row)])) {
            continue;
          }
          if (box_union(boxes[static_cast<std::size_t>(r)], boxes[static_cast<std::size_t>(row)])) {
            merge(r, row);
            row = r;
            earlier = true;
            break;
          }
        }
      }
    }
    // Rows between `row` and i are unchanged: their pairs were already found non-mergeable.
  }
  std::vector<TurnedBox> out;
  for (int i = 0; i < n; ++i) {
    if (alive[static_cast<std::size_t>(i)]) out.push_back(boxes[static_cast<std::size_t>(i)]);
  }
  return out;
}

}  // namespace uavrhc
