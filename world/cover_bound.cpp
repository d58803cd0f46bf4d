#include "world/cover_bound.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "world/footprint_cover.h"
#include "world/xy_grid.h"

namespace uavrhc {
namespace {

using Box = Eigen::AlignedBox3d;
using Vec3 = Eigen::Vector3d;

constexpr std::size_t kNone = static_cast<std::size_t>(-1);

struct Tri {
  Vec3 a, b, c;
  Box bounds;
};

double segment_dist2(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).squaredNorm();
}

// Squared distance from p to the closed triangle abc: the nearest point lies in one of the
// triangle's Voronoi regions (a vertex, an edge or the face), told apart by the signs of the
// projections of p onto the edges. A degenerate triangle is its three segments.
double triangle_dist2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a;
  const Vec3 n = ab.cross(ac);
  const double n2 = n.squaredNorm();
  if (!(n2 > 1e-18 * ab.squaredNorm() * ac.squaredNorm())) {
    return std::min({segment_dist2(p, a, b), segment_dist2(p, b, c), segment_dist2(p, c, a)});
  }
  // Inside the prism over the face: the distance to the plane.
  const Vec3 ap = p - a;
  const double s = n.dot(ab.cross(ap)) / n2;  // barycentric of c
  const double t = n.dot(ap.cross(ac)) / n2;  // barycentric of b
  if (s >= 0 && t >= 0 && s + t <= 1) {
    const double h = n.dot(ap);
    return h * h / n2;
  }
  return std::min({segment_dist2(p, a, b), segment_dist2(p, b, c), segment_dist2(p, c, a)});
}

double box_dist2(const Vec3& p, const Box& b) {
  return (p - p.cwiseMax(b.min()).cwiseMin(b.max())).squaredNorm();
}

// The union of the meshes' solids, for "is this point farther than e from it?".
class FarTest {
 public:
  FarTest(const std::vector<const TriangleMesh*>& meshes, double e) : meshes_(meshes), e_(e) {
    for (const TriangleMesh* m : meshes) {
      SolidRule rule = SolidRule::kWinding;
      analyse_mesh(*m, &rule);
      rules_.push_back(rule);
      bounds_.push_back(m->bounds());
      const double base = m->bounds().min().z();
      for (const auto& t : m->triangles) {
        const Vec3& a = m->vertices[static_cast<std::size_t>(t[0])];
        const Vec3& b = m->vertices[static_cast<std::size_t>(t[1])];
        const Vec3& c = m->vertices[static_cast<std::size_t>(t[2])];
        if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;
        add(a, b, c);
        if (rule != SolidRule::kUnderSurface) continue;
        // Under an open surface the solid reaches down to the base: the walls under its edges
        // and the triangle's shadow on the base bound it too.
        const auto low = [&](const Vec3& v) { return Vec3(v.x(), v.y(), base); };
        const Vec3* v[3] = {&a, &b, &c};
        for (int k = 0; k < 3; ++k) {
          const Vec3& p = *v[k];
          const Vec3& q = *v[(k + 1) % 3];
          add(p, q, low(q));
          add(p, low(q), low(p));
        }
        add(low(a), low(b), low(c));
      }
    }
    Box all;
    for (const Tri& t : tris_) all.extend(t.bounds);
    if (all.isEmpty()) return;
    // Pieces by the cells their bounds grown by e meet: a point's cell lists every piece
    // within e of it. Cells of 2 e, fewer for large meshes (at most about 4 * 10^5).
    XyGrid g;
    g.cell = std::max(2.0 * e_, std::sqrt(all.sizes().x() * all.sizes().y() / 4.0e5));
    g.x0 = all.min().x() - e_;
    g.y0 = all.min().y() - e_;
    g.nx = static_cast<int>(std::ceil((all.sizes().x() + 2 * e_) / g.cell)) + 1;
    g.ny = static_cast<int>(std::ceil((all.sizes().y() + 2 * e_) / g.cell)) + 1;
    cells_.emplace(g);
    for (std::size_t k = 0; k < tris_.size(); ++k) {
      const Box& b = tris_[k].bounds;
      cells_->insert(
          static_cast<std::uint32_t>(k),
          g.cells_over(b.min().x() - e_, b.max().x() + e_, b.min().y() - e_, b.max().y() + e_));
    }
  }

  // Certified: p is outside every solid and farther than e from every piece of their bounds.
  // Adds the primitives it looked at (pieces and triangles) to *work.
  bool far(const Vec3& p, long long* work) const {
    const double limit = e_ * e_ * (1.0 + 1e-9) + 1e-12;
    int i = 0, j = 0;
    if (cells_ && cells_->grid().find(p.x(), p.y(), &i, &j)) {
      const auto& cell = cells_->at(i, j);
      *work += static_cast<long long>(cell.size());
      for (const std::uint32_t k : cell) {
        const Tri& t = tris_[k];
        if (box_dist2(p, t.bounds) > limit) continue;
        if (triangle_dist2(p, t.a, t.b, t.c) <= limit) return false;
      }
    }
    for (std::size_t m = 0; m < meshes_.size(); ++m) {
      if (!bounds_[m].contains(p)) continue;
      *work += static_cast<long long>(meshes_[m]->triangles.size());
      if (inside_solid(*meshes_[m], rules_[m], p)) return false;
    }
    return true;
  }

 private:
  void add(const Vec3& a, const Vec3& b, const Vec3& c) {
    Tri t{a, b, c, Box()};
    t.bounds.extend(a).extend(b).extend(c);
    tris_.push_back(t);
  }

  const std::vector<const TriangleMesh*>& meshes_;
  double e_;
  std::vector<SolidRule> rules_;
  std::vector<Box> bounds_;
  std::vector<Tri> tris_;
  std::optional<XyBuckets<std::uint32_t>> cells_;  // none without pieces
};

struct KeyHash {
  template <std::size_t N>
  std::size_t operator()(const std::array<long long, N>& k) const {
    std::size_t h = 1469598103934665603ull;
    for (long long v : k) h = (h ^ static_cast<std::size_t>(v)) * 1099511628211ull;
    return h;
  }
};

using Key = std::array<long long, 3>;

// A point's key: its position to the millimetre.
Key key_of(const Vec3& p) {
  return {std::llround(p.x() * 1e3), std::llround(p.y() * 1e3), std::llround(p.z() * 1e3)};
}

bool valid(const Vec3& a, const Vec3& b, const Vec3& c) {
  return a.allFinite() && b.allFinite() && c.allFinite();
}

// Points each kept once (to the millimetre), at most `max_points` of them: huge meshes get a
// weaker bound, never unbounded memory.
class PointSet {
 public:
  explicit PointSet(std::size_t max_points) : max_points_(max_points) {}
  // The point's index (an earlier one's at its millimetre), kNone past the limit.
  std::size_t add(const Vec3& p) {
    const Key key = key_of(p);
    const auto it = seen_.find(key);
    if (it != seen_.end()) return it->second;
    if (points.size() >= max_points_) return kNone;
    seen_.emplace(key, points.size());
    points.push_back(p);
    return points.size() - 1;
  }
  std::vector<Vec3> points;

 private:
  std::size_t max_points_;
  std::unordered_map<Key, std::size_t, KeyHash> seen_;
};

struct Edge {
  Vec3 a, b;
};

// Every edge of the meshes once (its ends to the millimetre), as the meshes list them.
std::vector<Edge> distinct_edges(const std::vector<const TriangleMesh*>& meshes) {
  std::vector<Edge> edges;
  std::unordered_set<std::array<long long, 6>, KeyHash> edge_seen;
  for (const TriangleMesh* m : meshes) {
    for (const auto& t : m->triangles) {
      const Vec3* v[3] = {&m->vertices[static_cast<std::size_t>(t[0])],
                          &m->vertices[static_cast<std::size_t>(t[1])],
                          &m->vertices[static_cast<std::size_t>(t[2])]};
      if (!valid(*v[0], *v[1], *v[2])) continue;
      for (int k = 0; k < 3; ++k) {
        auto ka = key_of(*v[k]);
        auto kb = key_of(*v[(k + 1) % 3]);
        if (kb < ka) std::swap(ka, kb);
        if (edge_seen.insert({ka[0], ka[1], ka[2], kb[0], kb[1], kb[2]}).second) {
          edges.push_back({*v[k], *v[(k + 1) % 3]});
        }
      }
    }
  }
  return edges;
}

// The edges highest first by their lower end (eaves and ridges before the walls' diagonals),
// longer first among equals.
std::vector<std::size_t> by_height(const std::vector<Edge>& edges) {
  std::vector<std::size_t> order(edges.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    const double zx = std::min(edges[x].a.z(), edges[x].b.z());
    const double zy = std::min(edges[y].a.z(), edges[y].b.z());
    if (zx != zy) return zx > zy;
    return (edges[x].b - edges[x].a).squaredNorm() > (edges[y].b - edges[y].a).squaredNorm();
  });
  return order;
}

// Points along the edges in `order`, `step` apart, appended to `walk`.
void walk_edges(const std::vector<Edge>& edges, const std::vector<std::size_t>* order, double step,
                PointSet* points, std::vector<std::size_t>* walk) {
  for (std::size_t q = 0; q < edges.size(); ++q) {
    const Edge& edge = edges[order == nullptr ? q : (*order)[q]];
    const int n = std::clamp(static_cast<int>(std::ceil((edge.b - edge.a).norm() / step)), 1, 1600);
    for (int i = 0; i <= n; ++i) {
      const std::size_t k = points->add(edge.a + (static_cast<double>(i) / n) * (edge.b - edge.a));
      if (k != kNone) walk->push_back(k);
    }
  }
}

// A barycentric lattice on every triangle, `step` apart, appended to every walk.
void add_lattices(const std::vector<const TriangleMesh*>& meshes, double step, PointSet* points,
                  std::vector<std::vector<std::size_t>>* walks) {
  for (const TriangleMesh* m : meshes) {
    for (const auto& t : m->triangles) {
      const Vec3& a = m->vertices[static_cast<std::size_t>(t[0])];
      const Vec3& b = m->vertices[static_cast<std::size_t>(t[1])];
      const Vec3& c = m->vertices[static_cast<std::size_t>(t[2])];
      if (!valid(a, b, c)) continue;
      const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
      const int n = std::clamp(static_cast<int>(std::ceil(longest / step)), 1, 400);
      for (int i = 1; i < n; ++i) {
        for (int j = 1; i + j < n; ++j) {
          const std::size_t k = points->add(a + (static_cast<double>(i) / n) * (b - a) +
                                            (static_cast<double>(j) / n) * (c - a));
          if (k == kNone) continue;
          for (auto& walk : *walks) walk.push_back(k);
        }
      }
    }
  }
}

// Each walk lists a point once, at its first visit.
void list_once(std::size_t points, std::vector<std::vector<std::size_t>>* walks) {
  for (auto& walk : *walks) {
    std::vector<char> listed(points, 0);
    std::vector<std::size_t> once;
    for (const std::size_t k : walk) {
      if (!listed[k]) once.push_back(k), listed[k] = 1;
    }
    walk = std::move(once);
  }
}

// Evenly thinned to `max_points`, the triangles' lattice first (the walks keep their steps
// while they fit; the walks' points are the first `on_edges`); every walk keeps the points
// that are kept, in its order.
void thin(std::size_t points, std::size_t on_edges, std::size_t max_points,
          std::vector<std::vector<std::size_t>>* walks) {
  std::vector<char> keep(points, 0);
  const auto keep_evenly = [&](std::size_t first, std::size_t last, std::size_t budget) {
    const double stride = static_cast<double>(last - first) / static_cast<double>(budget);
    for (std::size_t k = 0; k < budget; ++k) {
      keep[first + static_cast<std::size_t>(static_cast<double>(k) * stride)] = 1;
    }
  };
  if (on_edges >= max_points) {
    keep_evenly(0, on_edges, max_points);
  } else {
    std::fill(keep.begin(), keep.begin() + static_cast<std::ptrdiff_t>(on_edges), 1);
    keep_evenly(on_edges, points, max_points - on_edges);
  }
  for (auto& walk : *walks) {
    walk.erase(std::remove_if(walk.begin(), walk.end(), [&](std::size_t k) { return !keep[k]; }),
               walk.end());
  }
}

// Surface points, in walking order: along every edge from one end to the other, e / 8 apart
// (edges as the meshes list them, then again from the highest lower end down), then a barycentric
// lattice on every triangle; each point once (to the millimetre). `walks` gets the two walks'
// orders; the triangles' lattice is e / 2 apart. The greedy keeps points that conflict with all
// before them, so a walk along a rotated eave takes every point a little over 2 e on from the last.
std::vector<Vec3> surface_points(const std::vector<const TriangleMesh*>& meshes, double e,
                                 std::size_t max_points,
                                 std::vector<std::vector<std::size_t>>* walks) {
  // Generated at most (then thinned to max_points).
  PointSet points(4 * max_points);
  const double edge_step = e / 8.0;  // a walk's points land within e / 8 beyond 2 e
  const std::vector<Edge> edges = distinct_edges(meshes);
  const std::vector<std::size_t> highest_first = by_height(edges);
  walks->assign(2, {});
  walk_edges(edges, nullptr, edge_step, &points, &(*walks)[0]);
  walk_edges(edges, &highest_first, edge_step, &points, &(*walks)[1]);
  const std::size_t edge_points = points.points.size();  // the walks' points come first
  add_lattices(meshes, 0.5 * e, &points, walks);
  list_once(points.points.size(), walks);
  if (points.points.size() > max_points) {
    thin(points.points.size(), edge_points, max_points, walks);
  }
  return std::move(points.points);
}

// Whether two surface points conflict: some point of their bounding box is certified far.
// Counts the work of the far tests.
class Conflicts {
 public:
  Conflicts(const FarTest& test, double e) : test_(test), e_(e) {}
  bool operator()(const Vec3& p, const Vec3& q) {
    if ((p - q).squaredNorm() <= e_ * e_) return false;
    const Vec3 lo = p.cwiseMin(q);
    const Vec3 hi = p.cwiseMax(q);
    const Vec3 mid = 0.5 * (lo + hi);
    // Corners first (where a bounding box is usually farthest), then the midpoints.
    for (int pass = 0; pass < 2; ++pass) {
      for (int k = 0; k < 27; ++k) {
        const int c[3] = {k % 3, (k / 3) % 3, k / 9};
        const bool corner = c[0] != 1 && c[1] != 1 && c[2] != 1;
        if (corner != (pass == 0)) continue;
        Vec3 x;
        for (int a = 0; a < 3; ++a) x[a] = c[a] == 0 ? lo[a] : c[a] == 1 ? mid[a] : hi[a];
        if (test_.far(x, &work)) return true;
      }
    }
    return false;
  }
  long long work = 0;

 private:
  const FarTest& test_;
  double e_;
};

// Six orders of the points: the two walks, from the top down, along both diagonals, and a
// fixed shuffle.
std::vector<std::vector<std::size_t>> point_orders(
    const std::vector<std::vector<std::size_t>>& walks, const std::vector<Vec3>& points) {
  std::vector<std::vector<std::size_t>> orders = walks;
  const auto sorted = [&](auto less) {
    std::vector<std::size_t> o = walks[0];
    std::stable_sort(o.begin(), o.end(), [&](std::size_t a, std::size_t b) {
      return less(points[a]) < less(points[b]);
    });
    orders.push_back(std::move(o));
  };
  sorted([](const Vec3& p) { return -p.z(); });
  sorted([](const Vec3& p) { return p.x() + p.y(); });
  sorted([](const Vec3& p) { return p.x() - p.y(); });
  orders.push_back(walks[0]);
  std::mt19937 rng(20170528u);
  for (std::size_t k = orders.back().size(); k > 1; --k) {
    std::swap(orders.back()[k - 1], orders.back()[rng() % k]);
  }
  return orders;
}

// The greedy in one order: a point joins the set when it conflicts with every point already
// in it (members nearby first: a point that does not conflict is nearly always close). Stops
// when the work passes `max_work` (the set so far conflicts pairwise: still a bound).
std::vector<Vec3> conflicting_set(const std::vector<std::size_t>& order,
                                  const std::vector<Vec3>& points, double e, long long max_work,
                                  Conflicts* conflict) {
  const double hash_cell = 2.0 * e;
  const auto cell_of = [&](const Vec3& p) {
    return Key{static_cast<long long>(std::floor(p.x() / hash_cell)),
               static_cast<long long>(std::floor(p.y() / hash_cell)),
               static_cast<long long>(std::floor(p.z() / hash_cell))};
  };
  std::vector<Vec3> set;
  std::unordered_map<Key, std::vector<std::size_t>, KeyHash> near;
  std::vector<char> tested;
  for (const std::size_t k : order) {
    if (conflict->work > max_work) break;
    const Vec3& p = points[k];
    const Key key = cell_of(p);
    tested.assign(set.size(), 0);
    bool joins = true;
    for (int d = 0; d < 27 && joins; ++d) {
      const Key cell = {key[0] + d % 3 - 1, key[1] + (d / 3) % 3 - 1, key[2] + d / 9 - 1};
      const auto it = near.find(cell);
      if (it == near.end()) continue;
      for (const std::size_t s : it->second) {
        tested[s] = 1;
        if (!(*conflict)(p, set[s])) {
          joins = false;
          break;
        }
      }
    }
    for (std::size_t s = 0; s < set.size() && joins; ++s) {
      if (!tested[s] && !(*conflict)(p, set[s])) joins = false;
    }
    if (!joins) continue;
    near[key].push_back(set.size());
    set.push_back(p);
  }
  return set;
}

}  // namespace

CoverBound cover_lower_bound(const std::vector<const TriangleMesh*>& meshes, double max_error_m,
                             const CoverBoundLimits& limits) {
  CoverBound best;
  const double e = max_error_m;
  std::vector<std::vector<std::size_t>> walks;
  const std::vector<Vec3> points =
      surface_points(meshes, e, std::max<std::size_t>(1, limits.points), &walks);
  best.candidates = static_cast<int>(walks[0].size());
  if (points.empty()) return best;
  const FarTest test(meshes, e);
  Conflicts conflict(test, e);
  for (const auto& order : point_orders(walks, points)) {
    std::vector<Vec3> set = conflicting_set(order, points, e, limits.work, &conflict);
    if (static_cast<int>(set.size()) > best.boxes) {
      best.boxes = static_cast<int>(set.size());
      best.witnesses = std::move(set);
    }
  }
  return best;
}

}  // namespace uavrhc
