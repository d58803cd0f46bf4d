#include "world/footprint_cover.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <queue>
#include <unordered_map>
#include <utility>
#include <vector>

#include "world/internal/polygon_clip.h"

namespace uavrhc {
namespace {

using Box = Eigen::AlignedBox3d;
using Vec3 = Eigen::Vector3d;
using Polygon = std::vector<Vec3>;

// Columns per building at most: a building larger than this gets wider columns (and a looser
// error bound) rather than unbounded memory.
constexpr double kMaxColumns = 2.0e6;
// Column width = max_error / this. Measured on the three tiles: 3 gives the same boxes and
// blocked air as 4 or 6 (within 5 %) in a third (a tenth) of the time.
constexpr double kColumnsPerError = 3.0;

// Vertices closer than this are one vertex for the topology (edges matched across cracks).
constexpr double kWeldM = 1e-3;

struct CellHash {
  std::size_t operator()(const std::array<long long, 3>& k) const {
    std::size_t h = 1469598103934665603ull;
    for (long long v : k) h = (h ^ static_cast<std::size_t>(v)) * 1099511628211ull;
    return h;
  }
};

// Signed edge function of p against the line a -> b, computed with the endpoints in a fixed
// order so that the two triangles sharing an edge get exactly opposite values.
double edge_fn(double ax, double ay, double bx, double by, double px, double py) {
  const bool swap = bx < ax || (bx == ax && by < ay);
  if (swap) {
    std::swap(ax, bx);
    std::swap(ay, by);
  }
  const double d = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
  return swap ? -d : d;
}

// One non-vertical triangle as seen from above, counter-clockwise in projection.
struct Projected {
  Vec3 v[3];
  int sign = 0;  // +1 when the original winding faces up (normal z > 0), -1 down
};

bool make_projected(const Vec3& a, const Vec3& b, const Vec3& c, Projected* out) {
  const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  if (area == 0.0) return false;
  out->sign = area > 0 ? 1 : -1;
  out->v[0] = a;
  out->v[1] = area > 0 ? b : c;
  out->v[2] = area > 0 ? c : b;
  return true;
}

// Whether the vertical line through (x, y) passes through the projected triangle; points on
// an edge belong to exactly one of two triangles that share it (a top-left rule), so a ray
// along a shared edge is counted once. Sets *z to the triangle's height there.
bool vertical_hit(const Projected& t, double x, double y, double* z) {
  double w[3];
  for (int k = 0; k < 3; ++k) {
    const Vec3& a = t.v[k];
    const Vec3& b = t.v[(k + 1) % 3];
    const double e = edge_fn(a.x(), a.y(), b.x(), b.y(), x, y);
    if (e < 0) return false;
    if (e == 0) {
      // Counter-clockwise: the interior is on the left. Keep edges that point "down or left".
      const bool top_left = b.y() < a.y() || (b.y() == a.y() && b.x() < a.x());
      if (!top_left) return false;
    }
    w[(k + 2) % 3] = e;
  }
  const double sum = w[0] + w[1] + w[2];
  if (!(sum > 0)) return false;
  *z = (w[0] * t.v[0].z() + w[1] * t.v[1].z() + w[2] * t.v[2].z()) / sum;
  return true;
}

struct Crossing {
  double z;
  int sign;
};

// Solid intervals along a vertical line from its crossings (any order).
void solid_intervals(std::vector<Crossing>* crossings, SolidRule rule, double base,
                     std::vector<std::pair<double, double>>* out) {
  out->clear();
  if (crossings->empty()) return;
  std::sort(crossings->begin(), crossings->end(),
            [](const Crossing& a, const Crossing& b) { return a.z > b.z; });  // top down
  if (rule == SolidRule::kUnderSurface) {
    const double top = crossings->front().z;
    out->emplace_back(std::min(base, top), top);
    return;
  }
  int w = 0;  // winding number (or count) of the space above the current crossing
  for (std::size_t i = 0; i < crossings->size(); ++i) {
    w += rule == SolidRule::kWinding ? (*crossings)[i].sign : 1;
    const bool inside = rule == SolidRule::kWinding ? w != 0 : (w % 2) != 0;
    if (inside && i + 1 < crossings->size()) {
      out->emplace_back((*crossings)[i + 1].z, (*crossings)[i].z);
    }
  }
}

using internal::clip_axis;

// The triangle clipped to a box's planes (only the axes listed); empty when it misses.
bool clip_to(const Vec3& a, const Vec3& b, const Vec3& c, const Box& box, int axes, Polygon* poly,
             Polygon* tmp) {
  poly->assign({a, b, c});
  for (int axis = 0; axis < axes; ++axis) {
    clip_axis(*poly, axis, box.min()[axis], false, tmp);
    if (tmp->empty()) return false;
    clip_axis(*tmp, axis, box.max()[axis], true, poly);
    if (poly->empty()) return false;
  }
  return true;
}

using Interval = std::pair<double, double>;

// Sorts and merges overlapping (or touching) intervals in place.
void merge_intervals(std::vector<Interval>* v) {
  if (v->empty()) return;
  std::sort(v->begin(), v->end());
  std::size_t k = 0;
  for (std::size_t i = 1; i < v->size(); ++i) {
    if ((*v)[i].first <= (*v)[k].second) {
      (*v)[k].second = std::max((*v)[k].second, (*v)[i].second);
    } else {
      (*v)[++k] = (*v)[i];
    }
  }
  v->resize(k + 1);
}

// The lowest and highest point of [a, b] (a <= b) that no interval of `cover` (sorted, disjoint,
// closed) contains; false when they cover it all.
bool uncovered_span(double a, double b, const std::vector<Interval>& cover, double* first,
                    double* last) {
  double cur = a;     // [a, cur] is settled: covered or reported
  bool held = false;  // whether the point cur itself is covered
  bool any = false;
  for (const Interval& v : cover) {
    if (v.second < cur) continue;
    if (v.first > cur) {  // [cur, v.first) is open (cur itself too unless held)
      *first = any ? std::min(*first, cur) : cur;
      *last = std::min(v.first, b);
      any = true;
      if (v.first > b) return true;
    }
    cur = std::max(cur, v.second);
    held = true;
    if (cur >= b) return any;
  }
  if (cur < b || !held) {
    *first = any ? std::min(*first, cur) : cur;
    *last = b;
    return true;
  }
  return any;
}

// Per-column interval lists, stored flat.
struct ColumnLists {
  std::vector<std::size_t> start;  // size columns + 1
  std::vector<Interval> items;
  std::pair<const Interval*, const Interval*> at(std::size_t col) const {
    return {items.data() + start[col], items.data() + start[col + 1]};
  }
};

struct Grid {
  double x0 = 0, y0 = 0, cell = 1;
  int nx = 1, ny = 1;
  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i);
  }
  int cell_x(double x) const {
    return std::clamp(static_cast<int>(std::floor((x - x0) / cell)), 0, nx - 1);
  }
  int cell_y(double y) const {
    return std::clamp(static_cast<int>(std::floor((y - y0) / cell)), 0, ny - 1);
  }
  double xa(int i) const { return x0 + i * cell; }
  double ya(int j) const { return y0 + j * cell; }
};

// A mesh's triangles by buckets of kColumns x kColumns columns of the raster grid, each
// triangle in every bucket its x-y bounds meet (a triangle with a non-finite vertex in none: it
// meets no box and no ray, its comparisons fail).
class TriangleBuckets {
 public:
  TriangleBuckets(const TriangleMesh& mesh, const Grid& g)
      : g_(g),
        nx_((g.nx + kColumns - 1) / kColumns),
        ny_((g.ny + kColumns - 1) / kColumns),
        stamp_of_(mesh.triangles.size(), 0) {
    const std::size_t buckets = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
    std::vector<std::array<int, 4>> span(mesh.triangles.size(), {0, -1, 0, -1});
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      const Vec3& a = mesh.vertices[static_cast<std::size_t>(tri[0])];
      const Vec3& b = mesh.vertices[static_cast<std::size_t>(tri[1])];
      const Vec3& c = mesh.vertices[static_cast<std::size_t>(tri[2])];
      if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;
      span[t] = {
          bucket_x(std::min({a.x(), b.x(), c.x()})), bucket_x(std::max({a.x(), b.x(), c.x()})),
          bucket_y(std::min({a.y(), b.y(), c.y()})), bucket_y(std::max({a.y(), b.y(), c.y()}))};
    }
    // Counted, then filled (flat, as ColumnLists).
    start_.assign(buckets + 1, 0);
    for (const auto& sp : span)
      for (int j = sp[2]; j <= sp[3]; ++j)
        for (int i = sp[0]; i <= sp[1]; ++i) ++start_[index(i, j) + 1];
    for (std::size_t k = 0; k < buckets; ++k) start_[k + 1] += start_[k];
    ids_.resize(start_[buckets]);
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t t = 0; t < span.size(); ++t)
      for (int j = span[t][2]; j <= span[t][3]; ++j)
        for (int i = span[t][0]; i <= span[t][1]; ++i)
          ids_[fill[index(i, j)]++] = static_cast<std::uint32_t>(t);
  }

  // The triangles whose buckets meet [x0, x1] x [y0, y1], each once, in index order within
  // a bucket.
  void near(double x0, double x1, double y0, double y1, std::vector<std::uint32_t>* out) {
    out->clear();
    if (++stamp_ == 0) {
      std::fill(stamp_of_.begin(), stamp_of_.end(), 0);
      stamp_ = 1;
    }
    for (int j = bucket_y(y0); j <= bucket_y(y1); ++j)
      for (int i = bucket_x(x0); i <= bucket_x(x1); ++i)
        for (std::size_t q = start_[index(i, j)]; q < start_[index(i, j) + 1]; ++q) {
          const std::uint32_t t = ids_[q];
          if (stamp_of_[t] == stamp_) continue;
          stamp_of_[t] = stamp_;
          out->push_back(t);
        }
  }

 private:
  static constexpr int kColumns = 16;
  int bucket_x(double x) const { return g_.cell_x(x) / kColumns; }
  int bucket_y(double y) const { return g_.cell_y(y) / kColumns; }
  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(i);
  }
  Grid g_;
  int nx_, ny_;
  std::vector<std::size_t> start_;  // size nx_ * ny_ + 1
  std::vector<std::uint32_t> ids_;
  std::vector<std::uint32_t> stamp_of_;  // per triangle: the query that last took it
  std::uint32_t stamp_ = 0;
};

// Whether p lies in the solid by the vertical ray through it: inside_solid() over the
// triangles `subset` lists (every triangle when null; in index order either way, so a subset
// that holds every triangle the ray hits gives the same answer).
bool inside_along_ray(const TriangleMesh& mesh, SolidRule rule, const Vec3& p,
                      const std::vector<std::uint32_t>* subset, std::vector<Crossing>* crossings,
                      std::vector<Interval>* solid) {
  crossings->clear();
  const std::size_t count = subset != nullptr ? subset->size() : mesh.triangles.size();
  for (std::size_t k = 0; k < count; ++k) {
    const auto& t = mesh.triangles[subset != nullptr ? (*subset)[k] : k];
    Projected pt;
    if (!make_projected(mesh.vertices[static_cast<std::size_t>(t[0])],
                        mesh.vertices[static_cast<std::size_t>(t[1])],
                        mesh.vertices[static_cast<std::size_t>(t[2])], &pt)) {
      continue;
    }
    double z = 0;
    if (vertical_hit(pt, p.x(), p.y(), &z)) crossings->push_back({z, pt.sign});
  }
  const double base = rule == SolidRule::kUnderSurface ? mesh.bounds().min().z() : 0.0;
  solid_intervals(crossings, rule, base, solid);
  for (const auto& [lo, hi] : *solid) {
    if (p.z() >= lo && p.z() <= hi) return true;
  }
  return false;
}

}  // namespace

MeshDefects analyse_mesh(const TriangleMesh& mesh, SolidRule* rule) {
  MeshDefects d;
  std::unordered_map<std::array<long long, 3>, int, CellHash> weld;
  std::vector<int> canon(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& p = mesh.vertices[i];
    const std::array<long long, 3> key = {
        std::llround(p.x() / kWeldM), std::llround(p.y() / kWeldM), std::llround(p.z() / kWeldM)};
    auto [it, fresh] = weld.emplace(key, static_cast<int>(weld.size()));
    if (!fresh) ++d.duplicate_vertices;
    canon[i] = it->second;
  }
  struct EdgeUse {
    int count = 0;
    int net = 0;  // uses low -> high minus uses high -> low
  };
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(mesh.triangles.size() * 2);
  for (const auto& t : mesh.triangles) {
    const int v[3] = {canon[static_cast<std::size_t>(t[0])], canon[static_cast<std::size_t>(t[1])],
                      canon[static_cast<std::size_t>(t[2])]};
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
      ++d.collapsed_triangles;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const int a = v[k];
      const int b = v[(k + 1) % 3];
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) |
                                static_cast<std::uint32_t>(std::max(a, b));
      EdgeUse& e = edges[key];
      ++e.count;
      e.net += a < b ? 1 : -1;
    }
  }
  bool balanced = true;
  bool even = true;
  for (const auto& [key, e] : edges) {
    if (e.count == 1) ++d.boundary_edges;
    if (e.count >= 3) ++d.nonmanifold_edges;
    if (e.count == 2 && e.net != 0) ++d.inconsistent_edges;
    if (e.net != 0) balanced = false;
    if (e.count % 2 != 0) even = false;
  }
  if (rule != nullptr) {
    *rule = balanced ? SolidRule::kWinding : even ? SolidRule::kParity : SolidRule::kUnderSurface;
  }
  return d;
}

bool inside_solid(const TriangleMesh& mesh, SolidRule rule, const Eigen::Vector3d& p) {
  std::vector<Crossing> crossings;
  std::vector<Interval> solid;
  return inside_along_ray(mesh, rule, p, nullptr, &crossings, &solid);
}

FootprintCover footprint_cover(const TriangleMesh& mesh, double max_error_m) {
  return footprint_cover(std::vector<const TriangleMesh*>{&mesh}, max_error_m);
}

FootprintCover footprint_cover(const std::vector<const TriangleMesh*>& meshes, double max_error_m) {
  FootprintCover out;
  std::vector<SolidRule> rules(meshes.size());
  std::vector<double> bases(meshes.size(), 0.0);
  Box bounds;
  bool any_open = false, any_parity = false;
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const MeshDefects d = analyse_mesh(*meshes[m], &rules[m]);
    out.defects.duplicate_vertices += d.duplicate_vertices;
    out.defects.collapsed_triangles += d.collapsed_triangles;
    out.defects.boundary_edges += d.boundary_edges;
    out.defects.nonmanifold_edges += d.nonmanifold_edges;
    out.defects.inconsistent_edges += d.inconsistent_edges;
    any_open = any_open || rules[m] == SolidRule::kUnderSurface;
    any_parity = any_parity || rules[m] == SolidRule::kParity;
    if (meshes[m]->empty()) continue;
    const Box mb = meshes[m]->bounds();
    bases[m] = mb.min().z();
    bounds.extend(mb);
  }
  out.rule = any_open     ? SolidRule::kUnderSurface
             : any_parity ? SolidRule::kParity
                          : SolidRule::kWinding;
  if (bounds.isEmpty()) return out;
  if (!bounds.min().allFinite() || !bounds.max().allFinite()) {
    out.boxes.push_back(bounds);  // nothing to raster: the bounds, as `bbox` would give
    return out;
  }
  const double e = max_error_m;

  Grid g;
  g.x0 = bounds.min().x();
  g.y0 = bounds.min().y();
  const double sx = std::max(bounds.sizes().x(), 1e-9);
  const double sy = std::max(bounds.sizes().y(), 1e-9);
  g.cell = std::max(e / kColumnsPerError, std::sqrt(sx * sy / kMaxColumns));
  g.nx = std::max(1, static_cast<int>(std::ceil(sx / g.cell)));
  g.ny = std::max(1, static_cast<int>(std::ceil(sy / g.cell)));
  out.cell_m = g.cell;
  const std::size_t columns = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);

  // 1. Heights the solid takes in each column: every triangle clipped to the column, and the
  // solid intervals of the vertical ray through the column's centre.
  struct Record {
    std::size_t col;
    double lo, hi;
  };
  std::vector<Record> records;
  struct ColumnCrossing {
    std::size_t col;
    std::size_t mesh;
    Crossing c;
  };
  std::vector<ColumnCrossing> crossings;
  Polygon poly, tmp, band;
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const TriangleMesh& mesh = *meshes[m];
    const SolidRule rule = rules[m];
    const double base = bases[m];
    for (const auto& t : mesh.triangles) {
      const Vec3& a = mesh.vertices[static_cast<std::size_t>(t[0])];
      const Vec3& b = mesh.vertices[static_cast<std::size_t>(t[1])];
      const Vec3& c = mesh.vertices[static_cast<std::size_t>(t[2])];
      if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;  // cannot be rastered
      Projected pt;
      const bool flat = !make_projected(a, b, c, &pt);
      const int i0 = g.cell_x(std::min({a.x(), b.x(), c.x()}));
      const int i1 = g.cell_x(std::max({a.x(), b.x(), c.x()}));
      const int j0 = g.cell_y(std::min({a.y(), b.y(), c.y()}));
      const int j1 = g.cell_y(std::max({a.y(), b.y(), c.y()}));
      for (int j = j0; j <= j1; ++j) {
        // The triangle clipped to the row's band once; then each cell of the band's x-range.
        band.assign({a, b, c});
        clip_axis(band, 1, g.ya(j), false, &tmp);
        if (tmp.empty()) continue;
        clip_axis(tmp, 1, g.ya(j + 1), true, &band);
        if (band.empty()) continue;
        double bx0 = band[0].x();
        double bx1 = bx0;
        for (const Vec3& p : band) {
          bx0 = std::min(bx0, p.x());
          bx1 = std::max(bx1, p.x());
        }
        for (int i = std::max(i0, g.cell_x(bx0)); i <= std::min(i1, g.cell_x(bx1)); ++i) {
          clip_axis(band, 0, g.xa(i), false, &tmp);
          if (tmp.empty()) continue;
          clip_axis(tmp, 0, g.xa(i + 1), true, &poly);
          if (poly.empty()) continue;
          double lo = poly[0].z();
          double hi = lo;
          for (const Vec3& p : poly) {
            lo = std::min(lo, p.z());
            hi = std::max(hi, p.z());
          }
          const std::size_t col = g.index(i, j);
          // Under an open surface everything down to the base is solid, also in the columns its
          // edge only clips (where the ray through the centre misses it).
          records.push_back({col, rule == SolidRule::kUnderSurface ? std::min(base, lo) : lo, hi});
          double z = 0;
          if (!flat && vertical_hit(pt, g.xa(i) + 0.5 * g.cell, g.ya(j) + 0.5 * g.cell, &z)) {
            crossings.push_back({col, m, {z, pt.sign}});
          }
        }
      }
    }
  }
  std::sort(crossings.begin(), crossings.end(),
            [](const ColumnCrossing& x, const ColumnCrossing& y) {
              return x.col != y.col ? x.col < y.col : x.mesh < y.mesh;
            });
  std::vector<Crossing> line;
  std::vector<Interval> solid;
  for (std::size_t k = 0; k < crossings.size();) {
    const std::size_t col = crossings[k].col;
    const std::size_t m = crossings[k].mesh;
    line.clear();
    for (; k < crossings.size() && crossings[k].col == col && crossings[k].mesh == m; ++k) {
      line.push_back(crossings[k].c);
    }
    solid_intervals(&line, rules[m], bases[m], &solid);
    for (const auto& [lo, hi] : solid) records.push_back({col, lo, hi});
  }
  std::sort(records.begin(), records.end(), [](const Record& x, const Record& y) {
    return x.col != y.col ? x.col < y.col : x.lo < y.lo;
  });
  ColumnLists must;
  must.start.assign(columns + 1, 0);
  {
    std::vector<Interval> list;
    std::size_t k = 0;
    for (std::size_t col = 0; col < columns; ++col) {
      must.start[col] = must.items.size();
      list.clear();
      for (; k < records.size() && records[k].col == col; ++k) {
        list.emplace_back(records[k].lo, records[k].hi);
      }
      merge_intervals(&list);
      must.items.insert(must.items.end(), list.begin(), list.end());
    }
    must.start[columns] = must.items.size();
  }

  // 2. Heights each column may carry: within e of a solid height of a nearby column. A point in
  // column (i, j) and one in column (i + di, j + dj) are at most (|di| + 1) cell apart along x
  // (and so for y), so an interval of that column dilated by sqrt(e^2 - dxy^2) is allowed.
  struct Offset {
    int di, dj;
    double r;
  };
  std::vector<Offset> stencil;
  const int reach = static_cast<int>(std::ceil(e / g.cell));
  for (int dj = -reach; dj <= reach; ++dj) {
    for (int di = -reach; di <= reach; ++di) {
      const double dx = (std::abs(di) + 1) * g.cell;
      const double dy = (std::abs(dj) + 1) * g.cell;
      const double r2 = e * e - dx * dx - dy * dy;
      if (r2 > 0) stencil.push_back({di, dj, std::sqrt(r2)});
    }
  }
  // Computed on first use: columns the greedy never reaches (the empty parts of a rotated
  // building's bounds) cost nothing.
  std::vector<std::vector<Interval>> allowed(columns);
  std::vector<bool> allowed_done(columns, false);
  std::vector<Interval> list;
  const auto allowed_at = [&](std::size_t col) -> const std::vector<Interval>& {
    if (allowed_done[col]) return allowed[col];
    allowed_done[col] = true;
    const int i = static_cast<int>(col % static_cast<std::size_t>(g.nx));
    const int j = static_cast<int>(col / static_cast<std::size_t>(g.nx));
    list.clear();
    for (const Offset& o : stencil) {
      const int ii = i + o.di;
      const int jj = j + o.dj;
      if (ii < 0 || jj < 0 || ii >= g.nx || jj >= g.ny) continue;
      auto [p, q] = must.at(g.index(ii, jj));
      for (; p != q; ++p) list.emplace_back(p->first - o.r, p->second + o.r);
    }
    merge_intervals(&list);
    allowed[col] = list;
    return allowed[col];
  };
  const auto carries = [&](std::size_t col, double lo, double hi) {
    for (const Interval& v : allowed_at(col)) {
      if (v.first <= lo && hi <= v.second) return true;
    }
    return false;
  };

  // 3. Greedy cover: the highest uncovered interval seeds a box over its heights, grown into a
  // maximal rectangle of columns that may carry it; the heights are then covered there.
  std::vector<std::vector<Interval>> uncovered(columns);
  std::priority_queue<std::pair<double, std::size_t>> seeds;
  for (std::size_t col = 0; col < columns; ++col) {
    auto [p, q] = must.at(col);
    uncovered[col].assign(p, q);
    if (p != q) seeds.emplace((q - 1)->second, col);
  }
  const auto row_ok_range = [&](int ia, int ib, int ja, int jb, double zlo, double zhi) {
    for (int j = ja; j <= jb; ++j) {
      for (int i = ia; i <= ib; ++i) {
        if (!carries(g.index(i, j), zlo, zhi)) return false;
      }
    }
    return true;
  };
  struct Cand {
    int i0, i1, j0, j1;
    double lo, hi;
  };
  std::vector<Cand> cands;
  while (!seeds.empty()) {
    const auto [top, col] = seeds.top();
    seeds.pop();
    if (uncovered[col].empty()) continue;
    if (uncovered[col].back().second != top) {
      seeds.emplace(uncovered[col].back().second, col);
      continue;
    }
    double lo = uncovered[col].back().first;
    const double hi = top;
    int i0 = static_cast<int>(col % static_cast<std::size_t>(g.nx));
    int j0 = static_cast<int>(col / static_cast<std::size_t>(g.nx));
    int i1 = i0;
    int j1 = j0;
    const auto row_ok = [&](int ia, int ib, int ja, int jb) {
      for (int j = ja; j <= jb; ++j) {
        for (int i = ia; i <= ib; ++i) {
          if (!carries(g.index(i, j), lo, hi)) return false;
        }
      }
      return true;
    };
    // Three growth orders (x first, y first, alternating); the rectangle that covers the most
    // columns with uncovered heights in [lo, hi] wins (ties: the earlier order).
    const int si = i0;
    const int sj = j0;
    int best_gain = -1;
    int bi0 = si, bi1 = si, bj0 = sj, bj1 = sj;
    for (int order = 0; order < 3; ++order) {
      int a0 = si, a1 = si, c0 = sj, c1 = sj;
      const auto grow_x = [&]() {
        bool any = false;
        if (a1 + 1 < g.nx && row_ok(a1 + 1, a1 + 1, c0, c1)) ++a1, any = true;
        if (a0 > 0 && row_ok(a0 - 1, a0 - 1, c0, c1)) --a0, any = true;
        return any;
      };
      const auto grow_y = [&]() {
        bool any = false;
        if (c1 + 1 < g.ny && row_ok(a0, a1, c1 + 1, c1 + 1)) ++c1, any = true;
        if (c0 > 0 && row_ok(a0, a1, c0 - 1, c0 - 1)) --c0, any = true;
        return any;
      };
      if (order == 0) {
        while (grow_x()) {
        }
        while (grow_y()) {
        }
      } else if (order == 1) {
        while (grow_y()) {
        }
        while (grow_x()) {
        }
      } else {
        for (bool any = true; any;) {
          const bool gx = grow_x();
          const bool gy = grow_y();
          any = gx || gy;
        }
      }
      int gain = 0;
      for (int j = c0; j <= c1; ++j) {
        for (int i = a0; i <= a1; ++i) {
          for (const Interval& v : uncovered[g.index(i, j)]) {
            if (v.second >= lo && v.first <= hi) {
              ++gain;
              break;
            }
          }
        }
      }
      if (gain > best_gain) {
        best_gain = gain;
        bi0 = a0, bi1 = a1, bj0 = c0, bj1 = c1;
      }
    }
    i0 = bi0, i1 = bi1, j0 = bj0, j1 = bj1;
    // Reach down to the lowest uncovered height that joins the box's, where every column may
    // carry it (floors of grouped parts differ by centimetres: no slivers left below).
    double low = lo;
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        for (const Interval& v : uncovered[g.index(i, j)]) {
          if (v.second >= lo && v.first <= hi) low = std::min(low, v.first);
        }
      }
    }
    if (low < lo && row_ok_range(i0, i1, j0, j1, low, hi)) lo = low;
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        std::vector<Interval>& u = uncovered[g.index(i, j)];
        std::vector<Interval> rest;
        for (const Interval& v : u) {
          if (v.second < lo || v.first > hi) {
            rest.push_back(v);
            continue;
          }
          if (v.first < lo) rest.emplace_back(v.first, lo);
          if (v.second > hi) rest.emplace_back(hi, v.second);
        }
        u = std::move(rest);
      }
    }
    cands.push_back({i0, i1, j0, j1, lo, hi});
    if (!uncovered[col].empty()) seeds.emplace(uncovered[col].back().second, col);
  }
  // Greedy merging, first fit: a box absorbs a neighbour when their common bounding box may be
  // carried by every column of it (a few passes; skipped for very fragmented buildings).
  constexpr std::size_t kMaxMerge = 400;
  for (int pass = 0; pass < 3 && cands.size() > 1 && cands.size() <= kMaxMerge; ++pass) {
    bool changed = false;
    for (std::size_t a = 0; a < cands.size(); ++a) {
      for (std::size_t b = a + 1; b < cands.size();) {
        const Cand& x = cands[a];
        const Cand& y = cands[b];
        const bool near =
            !(x.i0 > y.i1 + 1 || y.i0 > x.i1 + 1 || x.j0 > y.j1 + 1 || y.j0 > x.j1 + 1) &&
            std::abs(x.hi - y.hi) <= 2 * e && std::abs(x.lo - y.lo) <= 2 * e;
        const Cand u{std::min(x.i0, y.i0), std::max(x.i1, y.i1), std::min(x.j0, y.j0),
                     std::max(x.j1, y.j1), std::min(x.lo, y.lo), std::max(x.hi, y.hi)};
        if (near && row_ok_range(u.i0, u.i1, u.j0, u.j1, u.lo, u.hi)) {
          cands[a] = u;
          cands.erase(cands.begin() + static_cast<std::ptrdiff_t>(b));
          changed = true;
          b = a + 1;
        } else {
          ++b;
        }
      }
    }
    if (!changed) break;
  }
  // Each box keeps only what it alone covers: shrunk in x and y to the columns where it holds a
  // required height (`must`) that no other box covers, and dropped when there are none. Smallest
  // first, each against the others as they are at that moment, so the union keeps covering every
  // required height; a shrunk box lies inside the one it was, so it stays within the error.
  // Bounded memory: the lists of boxes over each column hold at most this many entries
  // (pathological overlaps skip the step; the cover stays valid, only less tight).
  constexpr std::size_t kMaxOverlap = 50'000'000;
  std::size_t overlap = 0;
  for (const Cand& c : cands) {
    overlap +=
        static_cast<std::size_t>(c.i1 - c.i0 + 1) * static_cast<std::size_t>(c.j1 - c.j0 + 1);
  }
  if (cands.size() > 1 && overlap <= kMaxOverlap) {
    // The boxes over each column, flat (column `col` lists over_ids[over_start[col] ..
    // over_start[col + 1]]).
    std::vector<std::size_t> over_start(columns + 1, 0);
    for (const Cand& c : cands) {
      for (int j = c.j0; j <= c.j1; ++j) {
        for (int i = c.i0; i <= c.i1; ++i) ++over_start[g.index(i, j) + 1];
      }
    }
    for (std::size_t col = 0; col < columns; ++col) over_start[col + 1] += over_start[col];
    std::vector<std::uint32_t> over_ids(over_start[columns]);
    {
      std::vector<std::size_t> fill(over_start.begin(), over_start.end() - 1);
      for (std::size_t k = 0; k < cands.size(); ++k) {
        const Cand& c = cands[k];
        for (int j = c.j0; j <= c.j1; ++j) {
          for (int i = c.i0; i <= c.i1; ++i) {
            over_ids[fill[g.index(i, j)]++] = static_cast<std::uint32_t>(k);
          }
        }
      }
    }
    const auto over = [&](std::size_t col) {
      return std::make_pair(over_ids.data() + over_start[col],
                            over_ids.data() + over_start[col + 1]);
    };
    std::vector<std::size_t> order(cands.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    const auto area = [&](const Cand& c) {
      return static_cast<long long>(c.i1 - c.i0 + 1) * static_cast<long long>(c.j1 - c.j0 + 1);
    };
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return area(cands[x]) < area(cands[y]); });
    std::vector<bool> alive(cands.size(), true);
    std::vector<Interval> others;
    for (const std::size_t k : order) {
      const Cand c = cands[k];
      // Whether column (i, j) holds a required height of [c.lo, c.hi] that no other box covers.
      const auto residual = [&](int i, int j) {
        const std::size_t col = g.index(i, j);
        auto [p, q] = must.at(col);
        bool gathered = false;
        for (; p != q; ++p) {
          const double a = std::max(p->first, c.lo);
          const double b = std::min(p->second, c.hi);
          if (a > b) continue;
          bool held = false;  // one other box holds all of [a, b] here (the common case)
          const auto [o0, o1] = over(col);
          for (const std::uint32_t* op = o0; op != o1; ++op) {
            const std::uint32_t o = *op;
            const Cand& oc = cands[o];
            if (o != k && alive[o] && oc.lo <= a && b <= oc.hi && i >= oc.i0 && i <= oc.i1 &&
                j >= oc.j0 && j <= oc.j1) {
              held = true;
              break;
            }
          }
          if (held) continue;
          if (!gathered) {
            gathered = true;
            others.clear();
            for (const std::uint32_t* op = o0; op != o1; ++op) {
              const std::uint32_t o = *op;
              if (o == k || !alive[o]) continue;
              const Cand& oc = cands[o];
              if (i < oc.i0 || i > oc.i1 || j < oc.j0 || j > oc.j1) continue;  // shrunk since
              others.emplace_back(oc.lo, oc.hi);
            }
            merge_intervals(&others);
          }
          double first = 0, last = 0;
          if (uncovered_span(a, b, others, &first, &last)) return true;
        }
        return false;
      };
      // The residual's bounds in x, then in y, scanned inwards from each side.
      const auto line_x = [&](int i) {
        for (int j = c.j0; j <= c.j1; ++j) {
          if (residual(i, j)) return true;
        }
        return false;
      };
      int ri0 = c.i0;
      while (ri0 <= c.i1 && !line_x(ri0)) ++ri0;
      if (ri0 > c.i1) {
        alive[k] = false;
        continue;
      }
      int ri1 = c.i1;
      while (ri1 > ri0 && !line_x(ri1)) --ri1;
      const auto line_y = [&](int j) {
        for (int i = ri0; i <= ri1; ++i) {
          if (residual(i, j)) return true;
        }
        return false;
      };
      int rj0 = c.j0;
      while (rj0 < c.j1 && !line_y(rj0)) ++rj0;
      int rj1 = c.j1;
      while (rj1 > rj0 && !line_y(rj1)) --rj1;
      cands[k] = {ri0, ri1, rj0, rj1, c.lo, c.hi};
    }
    std::vector<Cand> kept_cands;
    for (std::size_t k = 0; k < cands.size(); ++k) {
      if (alive[k]) kept_cands.push_back(cands[k]);
    }
    cands = std::move(kept_cands);
  }
  std::vector<Box> boxes;
  for (const Cand& c : cands) {
    boxes.emplace_back(Vec3(g.xa(c.i0), g.ya(c.j0), c.lo),
                       Vec3(g.xa(c.i1 + 1), g.ya(c.j1 + 1), c.hi));
  }

  // 4. Shrink every box to the bounds of the solid inside it (the union still contains the
  // solid: each box keeps all of its own part of it). Triangles are looked up by buckets
  // (TriangleBuckets), so a box or a ray visits only the triangles over it; the bounds come out
  // the same, since a triangle that meets a box, or that a vertical ray hits, meets it in x-y
  // too (and the ray's hits come in the same order). Measured (cover_bench, best of 3, three runs
  // of each build interleaved): Den Haag's whole tile 1.40-1.46 -> 1.24-1.25 s, its street scene
  // 1.46-1.67 -> 1.31-1.32 s; the boxes are byte for byte the same.
  std::vector<TriangleBuckets> buckets;
  for (const TriangleMesh* mesh : meshes) buckets.emplace_back(*mesh, g);
  std::vector<std::uint32_t> near;
  std::vector<Crossing> ray;
  std::vector<Interval> ray_solid;
  for (const Box& box : boxes) {
    Box all;  // empty: the union over the meshes of the bounds of their solid in the box
    for (std::size_t m = 0; m < meshes.size(); ++m) {
      const TriangleMesh& mesh = *meshes[m];
      const bool open = rules[m] == SolidRule::kUnderSurface;
      Box tight;
      buckets[m].near(box.min().x(), box.max().x(), box.min().y(), box.max().y(), &near);
      for (const std::uint32_t t_index : near) {
        const auto& t = mesh.triangles[t_index];
        const Vec3& a = mesh.vertices[static_cast<std::size_t>(t[0])];
        const Vec3& b = mesh.vertices[static_cast<std::size_t>(t[1])];
        const Vec3& c = mesh.vertices[static_cast<std::size_t>(t[2])];
        Box tb;
        tb.extend(a).extend(b).extend(c);
        if (open) {
          // The solid under the surface: triangles above the box's bottom count over its
          // footprint, up to the box's top.
          Box prism = box;
          prism.max().z() = std::max(box.max().z(), tb.max().z());
          if (!prism.intersects(tb)) continue;
          if (!clip_to(a, b, c, prism, 3, &poly, &tmp)) continue;
          for (const Vec3& p : poly) {
            tight.extend(Vec3(p.x(), p.y(), std::min(p.z(), box.max().z())));
          }
          continue;
        }
        if (!box.intersects(tb)) continue;
        if (!clip_to(a, b, c, box, 3, &poly, &tmp)) continue;
        for (const Vec3& p : poly) tight.extend(p);
      }
      if (open) {
        if (tight.isEmpty()) continue;
        tight.min().z() = std::max(box.min().z(), bases[m]);
        tight.max().z() = std::min(tight.max().z(), box.max().z());
        if (tight.min().z() > tight.max().z()) continue;
      } else {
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
            buckets[m].near(centre.x(), centre.x(), centre.y(), centre.y(), &near);
            const bool inside = inside_along_ray(mesh, rules[m], centre, &near, &ray, &ray_solid);
            if (inside) {
              Box face = box;
              face.min()[axis] = plane;
              face.max()[axis] = plane;
              tight.extend(face);
            }
          }
        }
        if (tight.isEmpty()) continue;
      }
      all.extend(tight);
    }
    if (!all.isEmpty()) out.boxes.push_back(all);
  }
  // Drop boxes inside another (keep the first of identical ones).
  std::vector<bool> drop(out.boxes.size(), false);
  for (std::size_t i = 0; i < out.boxes.size(); ++i) {
    for (std::size_t j = 0; j < out.boxes.size() && !drop[i]; ++j) {
      if (i == j || drop[j] || !out.boxes[j].contains(out.boxes[i])) continue;
      if (out.boxes[i].isApprox(out.boxes[j], 0.0) && j > i) continue;
      drop[i] = true;
    }
  }
  std::vector<Box> kept;
  for (std::size_t i = 0; i < out.boxes.size(); ++i) {
    if (!drop[i]) kept.push_back(out.boxes[i]);
  }
  out.boxes = std::move(kept);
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
