#include "world/footprint_cover.h"

#include <fmt/format.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "world/internal/contained_boxes.h"
#include "world/internal/cover_columns.h"
#include "world/internal/cover_greedy.h"
#include "world/internal/solid_bounds.h"
#include "world/turned_box.h"
#include "world/xy_grid.h"

namespace uavrhc {
namespace {

using Box = Eigen::AlignedBox3d;
using Vec3 = Eigen::Vector3d;
using internal::ColumnBox;
using internal::CoverSolid;

// Each mesh with its rule and base; the group's defects (summed), rule (least strict) and bounds.
std::vector<CoverSolid> read_solids(const std::vector<const TriangleMesh*>& meshes,
                                    FootprintCover* out, Box* bounds) {
  std::vector<CoverSolid> solids(meshes.size());
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    CoverSolid& s = solids[m];
    s.mesh = meshes[m];
    out->defects += analyse_mesh(*meshes[m], &s.rule);
    out->rule = least_strict(out->rule, s.rule);
    if (meshes[m]->empty()) continue;
    const Box mb = meshes[m]->bounds();
    s.base = mb.min().z();
    bounds->extend(mb);
  }
  return solids;
}

// The raster boxes in metres.
std::vector<Box> in_metres(const std::vector<ColumnBox>& boxes, const XyGrid& g) {
  std::vector<Box> out;
  out.reserve(boxes.size());
  for (const ColumnBox& c : boxes) {
    out.emplace_back(Vec3(g.x_at(c.i0), g.y_at(c.j0), c.lo),
                     Vec3(g.x_at(c.i1 + 1), g.y_at(c.j1 + 1), c.hi));
  }
  return out;
}

// Drops boxes inside another (keeps the first of identical ones).
std::vector<Box> without_contained(std::vector<Box> boxes) {
  const std::vector<bool> drop =
      internal::contained_boxes(std::vector<TurnedBox>(boxes.begin(), boxes.end()));
  std::vector<Box> kept;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!drop[i]) kept.push_back(boxes[i]);
  }
  return kept;
}

}  // namespace

FootprintCover footprint_cover(const TriangleMesh& mesh, double max_error_m) {
  return footprint_cover(std::vector<const TriangleMesh*>{&mesh}, max_error_m);
}

FootprintCover footprint_cover(const std::vector<const TriangleMesh*>& meshes, double max_error_m) {
  FootprintCover out;
  Box bounds;
  const std::vector<CoverSolid> solids = read_solids(meshes, &out, &bounds);
  if (bounds.isEmpty()) return out;
  if (!bounds.min().allFinite() || !bounds.max().allFinite()) {
    out.boxes.push_back(bounds);  // nothing to raster: the bounds, as `bbox` would give
    return out;
  }
  internal::CoverBudget budget(
      kMaxCoverWork, fmt::format("a footprint cover of {:.1f} x {:.1f} m at max_error_m {:g} m",
                                 bounds.sizes().x(), bounds.sizes().y(), max_error_m));
  const XyGrid grid = internal::column_grid(bounds, max_error_m, budget.context());
  out.cell_m = grid.cell;
  const internal::ColumnLists must = internal::required_heights(solids, grid, &budget);
  internal::AllowedHeights allowed(must, grid, max_error_m, &budget);
  std::vector<ColumnBox> boxes = internal::grow_boxes(must, grid, &allowed, &budget);
  internal::merge_neighbours(&boxes, &allowed, max_error_m);
  internal::trim_to_residual(&boxes, must, grid, &budget);
  out.boxes =
      without_contained(internal::shrink_to_solid(in_metres(boxes, grid), solids, grid, &budget));
  return out;
}

std::vector<std::vector<std::size_t>> cover_clusters(const std::vector<Building>& buildings,
                                                     const Box& map) {
  constexpr int kClusterMembers = 16;
  constexpr double kClusterArea = 80.0 * 80.0;
  const std::size_t n = buildings.size();
  std::vector<std::size_t> parent(n);
  std::vector<Box> own(n);
  std::vector<Box> cluster_bounds(n);
  std::vector<int> members(n, 1);
  std::vector<bool> active(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    parent[i] = i;
    const Building& b = buildings[i];
    own[i] = b.mesh.bounds();
    active[i] = !b.terrain && !b.mesh.empty() && own[i].intersects(map);
    if (active[i]) cluster_bounds[i] = own[i];
  }
  const auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  const Vec3 touch = Vec3::Constant(0.05);
  for (std::size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    const Box grown(own[i].min() - touch, own[i].max() + touch);
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!active[j] || !grown.intersects(own[j])) continue;
      const std::size_t ri = root(i);
      const std::size_t rj = root(j);
      if (ri == rj) continue;
      const Box merged = Box(cluster_bounds[ri]).extend(cluster_bounds[rj]);
      if (members[ri] + members[rj] > kClusterMembers ||
          merged.sizes().x() * merged.sizes().y() > kClusterArea) {
        continue;
      }
      const std::size_t lo = std::min(ri, rj);
      const std::size_t hi = std::max(ri, rj);
      parent[hi] = lo;
      cluster_bounds[lo] = merged;
      members[lo] += members[hi];
    }
  }
  std::vector<std::vector<std::size_t>> by_root(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (active[i]) by_root[root(i)].push_back(i);
  }
  std::vector<std::vector<std::size_t>> out;
  for (auto& c : by_root) {
    if (!c.empty()) out.push_back(std::move(c));
  }
  return out;
}

}  // namespace uavrhc
