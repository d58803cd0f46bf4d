#include "world/internal/solid_bounds.h"

#include <algorithm>

#include "world/internal/polygon_clip.h"

namespace uavrhc::internal {
namespace {

using Box = Eigen::AlignedBox3d;
using Vec3 = Eigen::Vector3d;
using Polygon = std::vector<Vec3>;

// The triangle clipped to a box's planes; empty when it misses.
bool clip_to(const Vec3& a, const Vec3& b, const Vec3& c, const Box& box, Polygon* poly,
             Polygon* tmp) {
  poly->assign({a, b, c});
  for (int axis = 0; axis < 3; ++axis) {
    clip_axis(*poly, axis, box.min()[axis], false, tmp);
    if (tmp->empty()) return false;
    clip_axis(*tmp, axis, box.max()[axis], true, poly);
    if (poly->empty()) return false;
  }
  return true;
}

// Scratch space of the shrink.
struct Scratch {
  CoverBudget* budget;
  std::vector<std::uint32_t> near;
  std::vector<Crossing> ray;
  std::vector<Interval> ray_solid;
  Polygon poly, tmp;
};

// Calls f(a, b, c, bounds) for every triangle of the solid whose buckets meet the box's
// footprint.
template <typename F>
void for_each_near(const Box& box, const CoverSolid& solid, TriangleBuckets* buckets, Scratch* s,
                   F&& f) {
  const TriangleMesh& mesh = *solid.mesh;
  buckets->near(box.min().x(), box.max().x(), box.min().y(), box.max().y(), &s->near);
  s->budget->spend(static_cast<long long>(s->near.size()));
  for (const std::uint32_t t_index : s->near) {
    const auto& t = mesh.triangles[t_index];
    const Vec3& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Vec3& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Vec3& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    Box tb;
    tb.extend(a).extend(b).extend(c);
    f(a, b, c, tb);
  }
}

// The solid under an open surface inside `box`: triangles above the box's bottom count over its
// footprint, down to the base and up to the box's top. Empty when there is none.
Box open_solid_in(const Box& box, const CoverSolid& solid, TriangleBuckets* buckets, Scratch* s) {
  Box tight;
  for_each_near(box, solid, buckets, s,
                [&](const Vec3& a, const Vec3& b, const Vec3& c, const Box& tb) {
                  Box prism = box;
                  prism.max().z() = std::max(box.max().z(), tb.max().z());
                  if (!prism.intersects(tb) || !clip_to(a, b, c, prism, &s->poly, &s->tmp)) return;
                  for (const Vec3& p : s->poly)
                    tight.extend(Vec3(p.x(), p.y(), std::min(p.z(), box.max().z())));
                });
  if (tight.isEmpty()) return tight;
  tight.min().z() = std::max(box.min().z(), solid.base);
  tight.max().z() = std::min(tight.max().z(), box.max().z());
  if (tight.min().z() > tight.max().z()) return Box();
  return tight;
}

// The solid of a closed surface inside `box`: its triangles clipped to the box, and each face
// of the box that no triangle reaches when its centre is inside. Empty when there is none.
Box closed_solid_in(const Box& box, const CoverSolid& solid, TriangleBuckets* buckets, Scratch* s) {
  const TriangleMesh& mesh = *solid.mesh;
  Box tight;
  for_each_near(box, solid, buckets, s,
                [&](const Vec3& a, const Vec3& b, const Vec3& c, const Box& tb) {
                  if (!box.intersects(tb) || !clip_to(a, b, c, box, &s->poly, &s->tmp)) return;
                  for (const Vec3& p : s->poly) tight.extend(p);
                });
  // A face that no triangle reaches lies wholly inside or wholly outside the solid.
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const double plane = side == 0 ? box.min()[axis] : box.max()[axis];
      if (!tight.isEmpty() &&
          (side == 0 ? tight.min()[axis] <= plane : tight.max()[axis] >= plane)) {
        continue;
      }
      Vec3 centre = box.center();
      centre[axis] = plane;
      // inside_solid() over the triangles whose buckets hold the ray.
      buckets->near(centre.x(), centre.x(), centre.y(), centre.y(), &s->near);
      s->budget->spend(static_cast<long long>(s->near.size()));
      if (inside_along_ray(mesh, solid.rule, solid.base, centre, &s->near, &s->ray,
                           &s->ray_solid)) {
        Box face = box;
        face.min()[axis] = plane;
        face.max()[axis] = plane;
        tight.extend(face);
      }
    }
  }
  return tight;
}

}  // namespace

TriangleBuckets::TriangleBuckets(const TriangleMesh& mesh, const XyGrid& columns)
    : columns_(columns), buckets_(columns.blocks(kColumns)), stamp_of_(mesh.triangles.size(), 0) {
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3& a = mesh.vertices[static_cast<std::size_t>(tri[0])];
    const Vec3& b = mesh.vertices[static_cast<std::size_t>(tri[1])];
    const Vec3& c = mesh.vertices[static_cast<std::size_t>(tri[2])];
    if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;
    buckets_.insert(static_cast<std::uint32_t>(t),
                    blocks_over(std::min({a.x(), b.x(), c.x()}), std::max({a.x(), b.x(), c.x()}),
                                std::min({a.y(), b.y(), c.y()}), std::max({a.y(), b.y(), c.y()})));
  }
}

CellRange TriangleBuckets::blocks_over(double x0, double x1, double y0, double y1) const {
  // By the raster's own columns, so that a block holds exactly the columns it lists.
  return {columns_.column(x0) / kColumns, columns_.column(x1) / kColumns,
          columns_.row(y0) / kColumns, columns_.row(y1) / kColumns};
}

void TriangleBuckets::near(double x0, double x1, double y0, double y1,
                           std::vector<std::uint32_t>* out) {
  out->clear();
  if (++stamp_ == 0) {
    std::fill(stamp_of_.begin(), stamp_of_.end(), 0);
    stamp_ = 1;
  }
  buckets_.visit(blocks_over(x0, x1, y0, y1), [&](const std::vector<std::uint32_t>& list) {
    for (const std::uint32_t t : list) {
      if (stamp_of_[t] == stamp_) continue;
      stamp_of_[t] = stamp_;
      out->push_back(t);
    }
  });
}

std::vector<Eigen::AlignedBox3d> shrink_to_solid(const std::vector<Eigen::AlignedBox3d>& boxes,
                                                 const std::vector<CoverSolid>& solids,
                                                 const XyGrid& columns, CoverBudget* budget) {
  // Triangles are looked up by buckets, so a box or a ray visits only the triangles over it; the
  // bounds come out the same, since a triangle that meets a box, or that a vertical ray hits,
  // meets it in x-y too (and the ray's hits come in the same order). Measured (cover_bench,
  // best of 3, three runs of each build interleaved): Den Haag's whole tile 1.40-1.46 ->
  // 1.24-1.25 s, its street scene 1.46-1.67 -> 1.31-1.32 s; the boxes are byte for byte the same.
  std::vector<TriangleBuckets> buckets;
  buckets.reserve(solids.size());
  for (const CoverSolid& s : solids) buckets.emplace_back(*s.mesh, columns);
  Scratch scratch;
  scratch.budget = budget;
  std::vector<Box> out;
  for (const Box& box : boxes) {
    Box all;  // empty: the union over the solids of the bounds of their solid in the box
    for (std::size_t m = 0; m < solids.size(); ++m) {
      const Box tight = solids[m].rule == SolidRule::kUnderSurface
                            ? open_solid_in(box, solids[m], &buckets[m], &scratch)
                            : closed_solid_in(box, solids[m], &buckets[m], &scratch);
      if (!tight.isEmpty()) all.extend(tight);
    }
    if (!all.isEmpty()) out.push_back(all);
  }
  return out;
}

}  // namespace uavrhc::internal
