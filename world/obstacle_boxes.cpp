#include "world/obstacle_boxes.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "world/error.h"
#include "world/footprint_cover.h"
#include "world/internal/contained_boxes.h"
#include "world/internal/polygon_clip.h"
#include "world/kinematics.h"
#include "world/terrain.h"

namespace uavrhc {
namespace {

using Box = Eigen::AlignedBox3d;
using Polygon = std::vector<Eigen::Vector3d>;

// At most this many split planes are tried per axis and cell (evenly spaced over the distinct
// vertex coordinates): enough for building footprints, bounded for artist meshes.
constexpr std::size_t kMaxCandidates = 48;
// Fewer for the look-ahead, whose cost grows with their number to the power of its depth.
constexpr std::size_t kLookaheadCandidates = 8;

double volume(const Box& b) { return b.isEmpty() ? 0.0 : b.volume(); }

Box bounds(const std::vector<Polygon>& pieces) {
  Box b;
  for (const Polygon& p : pieces) {
    for (const auto& v : p) b.extend(v);
  }
  return b;
}

// A cell of the decomposition: the building's surface pieces that its box must cover.
struct Cell {
  std::vector<Polygon> pieces;
  Box box;
  bool evaluated = false;
  double gain = 0.0;  // volume removed by the best split
  int axis = 0;
  double plane = 0.0;
};

enum class Side { kLow, kHigh, kBoth, kOn };

Side classify(const Polygon& poly, int axis, double plane) {
  double lo = poly[0][axis];
  double hi = lo;
  for (const auto& v : poly) {
    lo = std::min(lo, v[axis]);
    hi = std::max(hi, v[axis]);
  }
  if (lo == plane && hi == plane) return Side::kOn;
  if (hi <= plane) return Side::kLow;
  if (lo >= plane) return Side::kHigh;
  return Side::kBoth;
}

// Pieces lying in the split plane can go to either side; put each where it grows the boxes
// least (a wall on an L's inner corner must not stretch the other arm's box).
bool on_plane_goes_low(const Box& piece, const Box& low, const Box& high) {
  if (!low.isEmpty() && low.contains(piece)) return true;
  if (!high.isEmpty() && high.contains(piece)) return false;
  const double grow_low = volume(Box(low).extend(piece)) - volume(low);
  const double grow_high = volume(Box(high).extend(piece)) - volume(high);
  return grow_low <= grow_high;
}

std::pair<std::vector<Polygon>, std::vector<Polygon>> split_pieces(
    const std::vector<Polygon>& pieces, int axis, double plane) {
  std::vector<Polygon> low;
  std::vector<Polygon> high;
  std::vector<const Polygon*> on;
  for (const Polygon& p : pieces) {
    switch (classify(p, axis, plane)) {
      case Side::kLow:
        low.push_back(p);
        break;
      case Side::kHigh:
        high.push_back(p);
        break;
      case Side::kOn:
        on.push_back(&p);
        break;
      case Side::kBoth: {
        Polygon a, b;
        internal::clip_axis(p, axis, plane, true, &a);
        internal::clip_axis(p, axis, plane, false, &b);
        if (a.size() >= 3) low.push_back(std::move(a));
        if (b.size() >= 3) high.push_back(std::move(b));
        break;
      }
    }
  }
  Box low_box = bounds(low);
  Box high_box = bounds(high);
  for (const Polygon* p : on) {
    const Box pb = bounds({*p});
    if (on_plane_goes_low(pb, low_box, high_box)) {
      low.push_back(*p);
      low_box.extend(pb);
    } else {
      high.push_back(*p);
      high_box.extend(pb);
    }
  }
  return {std::move(low), std::move(high)};
}

// Volume of the two boxes a split would give, without building the clipped polygons.
double split_volume(const std::vector<Polygon>& pieces, int axis, double plane) {
  Box low;
  Box high;
  std::vector<Box> on;
  for (const Polygon& p : pieces) {
    switch (classify(p, axis, plane)) {
      case Side::kLow:
        for (const auto& v : p) low.extend(v);
        break;
      case Side::kHigh:
        for (const auto& v : p) high.extend(v);
        break;
      case Side::kOn:
        on.push_back(bounds({p}));
        break;
      case Side::kBoth:
        for (std::size_t i = 0; i < p.size(); ++i) {
          const Eigen::Vector3d& a = p[i];
          const Eigen::Vector3d& b = p[(i + 1) % p.size()];
          if (a[axis] <= plane) low.extend(a);
          if (a[axis] >= plane) high.extend(a);
          if ((a[axis] < plane) != (b[axis] < plane) && a[axis] != b[axis]) {
            Eigen::Vector3d x = a + (plane - a[axis]) / (b[axis] - a[axis]) * (b - a);
            x[axis] = plane;
            low.extend(x);
            high.extend(x);
          }
        }
        break;
    }
  }
  for (const Box& pb : on) {
    if (on_plane_goes_low(pb, low, high)) {
      low.extend(pb);
    } else {
      high.extend(pb);
    }
  }
  return volume(low) + volume(high);
}

// Distinct vertex coordinates strictly inside the box along `axis`, at most `limit` of them
// (evenly spaced).
std::vector<double> candidates(const std::vector<Polygon>& pieces, const Box& box, int axis,
                               std::size_t limit) {
  std::vector<double> coords;
  for (const Polygon& p : pieces) {
    for (const auto& v : p) {
      if (v[axis] > box.min()[axis] && v[axis] < box.max()[axis]) coords.push_back(v[axis]);
    }
  }
  std::sort(coords.begin(), coords.end());
  coords.erase(std::unique(coords.begin(), coords.end()), coords.end());
  const std::size_t n = coords.size();
  if (n <= limit) return coords;
  std::vector<double> picked;
  for (std::size_t k = 0; k < limit; ++k) picked.push_back(coords[(k * (n - 1)) / (limit - 1)]);
  return picked;
}

void evaluate(Cell* cell) {
  cell->evaluated = true;
  cell->gain = 0.0;
  const double whole = volume(cell->box);
  if (whole <= 0.0) return;
  for (int axis = 0; axis < 3; ++axis) {
    for (double plane : candidates(cell->pieces, cell->box, axis, kMaxCandidates)) {
      const double gain = whole - split_volume(cell->pieces, axis, plane);
      if (gain > cell->gain) {
        cell->gain = gain;
        cell->axis = axis;
        cell->plane = plane;
      }
    }
  }
}

// U shapes and courtyards gain nothing from any single split: the first cut only pays off
// after one or two more. Looks `depth` splits ahead (a chain: the split, then the best split of
// one child, ...) and returns the chain's total gain and its first split.
double lookahead(const std::vector<Polygon>& pieces, const Box& box, int depth, int* axis,
                 double* plane) {
  double best = 0.0;
  const double whole = volume(box);
  if (whole <= 0.0 || depth <= 0) return 0.0;
  for (int a = 0; a < 3; ++a) {
    for (double c : candidates(pieces, box, a, kLookaheadCandidates)) {
      double gain = 0.0;
      if (depth == 1) {
        gain = whole - split_volume(pieces, a, c);
      } else {
        auto [low, high] = split_pieces(pieces, a, c);
        const Box lb = bounds(low);
        const Box hb = bounds(high);
        int unused_axis = 0;
        double unused_plane = 0.0;
        gain = whole - volume(lb) - volume(hb) +
               std::max(lookahead(low, lb, depth - 1, &unused_axis, &unused_plane),
                        lookahead(high, hb, depth - 1, &unused_axis, &unused_plane));
      }
      if (gain > best) {
        best = gain;
        *axis = a;
        *plane = c;
      }
    }
  }
  return best;
}

// Volume enclosed by the surface (divergence theorem); exact for closed, consistently oriented
// meshes, an estimate otherwise, so it is clamped to the bounding box.
double enclosed_volume(const TriangleMesh& mesh) {
  double six_v = 0.0;
  const Eigen::Vector3d c = mesh.bounds().center();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<std::size_t>(t[0])] - c;
    const Eigen::Vector3d b = mesh.vertices[static_cast<std::size_t>(t[1])] - c;
    const Eigen::Vector3d d = mesh.vertices[static_cast<std::size_t>(t[2])] - c;
    six_v += a.dot(b.cross(d));
  }
  return std::clamp(std::abs(six_v) / 6.0, 0.0, volume(mesh.bounds()));
}

}  // namespace

std::vector<Eigen::AlignedBox3d> decompose_building(const TriangleMesh& mesh,
                                                    const ObstacleSettings& settings) {
  if (mesh.empty()) return {};
  const Box whole = mesh.bounds();
  const int k_max = std::max(1, settings.boxes_per_building);
  if (k_max == 1) return {whole};

  std::vector<Cell> cells(1);
  cells[0].box = whole;
  cells[0].pieces.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    cells[0].pieces.push_back({mesh.vertices[static_cast<std::size_t>(t[0])],
                               mesh.vertices[static_cast<std::size_t>(t[1])],
                               mesh.vertices[static_cast<std::size_t>(t[2])]});
  }
  const double enclosed = enclosed_volume(mesh);
  while (static_cast<int>(cells.size()) < k_max) {
    double total = 0.0;
    for (const Cell& c : cells) total += volume(c.box);
    if (total - enclosed <= settings.excess_tolerance * total) break;
    std::size_t best = 0;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (!cells[i].evaluated) evaluate(&cells[i]);
      if (cells[i].gain > cells[best].gain) best = i;
    }
    int axis = cells[best].axis;
    double plane = cells[best].plane;
    if (cells[best].gain <= 1e-9 * total) {
      const int budget = k_max - static_cast<int>(cells.size());
      if (budget < 2) break;
      double chain_gain = 0.0;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        int a = 0;
        double c = 0.0;
        const int depth = cells[i].pieces.size() <= 500 ? std::min(budget, 3) : 2;
        const double g = lookahead(cells[i].pieces, cells[i].box, depth, &a, &c);
        if (g > chain_gain) {
          chain_gain = g;
          best = i;
          axis = a;
          plane = c;
        }
      }
      if (chain_gain <= 1e-9 * total) break;
    }
    auto [low, high] = split_pieces(cells[best].pieces, axis, plane);
    Cell low_cell;
    low_cell.box = bounds(low);
    low_cell.pieces = std::move(low);
    Cell high_cell;
    high_cell.box = bounds(high);
    high_cell.pieces = std::move(high);
    cells[best] = std::move(low_cell);
    if (!high_cell.pieces.empty())
      cells.insert(cells.begin() + static_cast<std::ptrdiff_t>(best) + 1, std::move(high_cell));
  }
  std::vector<Box> boxes;
  for (const Cell& c : cells) {
    if (!c.pieces.empty()) boxes.push_back(c.box);
  }
  return boxes;
}

double wall_yaw(const std::vector<const TriangleMesh*>& meshes) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  constexpr int kBins = 360;  // 0.25 degree over [0, 90)
  constexpr double kSnapDeg = 0.5;
  struct Edge {
    double angle;  // degrees in [0, 90)
    double weight;
  };
  std::vector<Edge> edges;
  for (bool walls_only : {true, false}) {
    for (const TriangleMesh* m : meshes) {
      for (const auto& t : m->triangles) {
        const Eigen::Vector3d& a = m->vertices[static_cast<std::size_t>(t[0])];
        const Eigen::Vector3d& b = m->vertices[static_cast<std::size_t>(t[1])];
        const Eigen::Vector3d& c = m->vertices[static_cast<std::size_t>(t[2])];
        const Eigen::Vector3d n = (b - a).cross(c - a);
        const double area2 = n.norm();
        if (!(area2 > 0.0)) continue;
        if (walls_only && std::abs(n.z()) >= 0.5 * area2) continue;
        const Eigen::Vector3d* v[3] = {&a, &b, &c};
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2d d = (*v[(k + 1) % 3] - *v[k]).head<2>();
          const double len = d.norm();
          if (!(len > 1e-6)) continue;
          double ang = std::atan2(d.y(), d.x()) / kDeg;
          ang = std::fmod(ang, 90.0);
          if (ang < 0.0) ang += 90.0;
          if (ang >= 90.0) ang = 0.0;
          edges.push_back({ang, len});
        }
      }
    }
    if (!edges.empty()) break;
  }
  if (edges.empty()) return 0.0;
  std::vector<double> hist(kBins, 0.0);
  for (const Edge& e : edges) {
    hist[static_cast<std::size_t>(std::min(kBins - 1, static_cast<int>(e.angle * 4.0)))] +=
        e.weight;
  }
  int peak = 0;
  double peak_value = -1.0;
  for (int i = 0; i < kBins; ++i) {
    double v = 0.0;
    for (int d = -4; d <= 4; ++d) v += hist[static_cast<std::size_t>((i + d + kBins) % kBins)];
    if (v > peak_value) {
      peak_value = v;
      peak = i;
    }
  }
  const double centre = (peak + 0.5) / 4.0;
  // Weighted mean of the offsets from the peak (modulo 90, within 1.5 degrees).
  double sum = 0.0, weight = 0.0;
  for (const Edge& e : edges) {
    double off = e.angle - centre;
    if (off > 45.0) off -= 90.0;
    if (off < -45.0) off += 90.0;
    if (std::abs(off) > 1.5) continue;
    sum += e.weight * off;
    weight += e.weight;
  }
  double yaw = centre + (weight > 0.0 ? sum / weight : 0.0);
  if (yaw > 45.0) yaw -= 90.0;
  if (yaw <= -45.0) yaw += 90.0;
  if (std::abs(yaw) < kSnapDeg || std::abs(std::abs(yaw) - 90.0) < kSnapDeg) return 0.0;
  return yaw * kDeg;
}

TriangleMesh to_frame(const TriangleMesh& mesh, const TurnedBox& frame) {
  TriangleMesh out = mesh;
  if (frame.axis_aligned()) return out;
  for (Eigen::Vector3d& v : out.vertices) v = frame.to_local(v);
  return out;
}

namespace {

// The boxes before containment, each with the index into ObstacleSet::buildings of the stats
// it counts for.
struct Candidates {
  std::vector<ObstacleBox> boxes;
  std::vector<std::size_t> owner_stats;
};

// Adds the building's box clipped to the map's bounds in the box's frame (still a box, and it
// still holds the part of the building inside the map), extended below the floor when it
// stands on it; a box wholly outside the map is counted as dropped.
void add_candidate(const TurnedBox& turned, const Building& b, std::size_t index,
                   std::size_t stats_index, const World& world, Candidates* out, ObstacleSet* set) {
  const Box& map = world.map;
  const Box world_bounds = turned.bounds();
  for (int a = 0; a < 3; ++a) {
    if (world_bounds.min()[a] > map.max()[a] || world_bounds.max()[a] < map.min()[a]) {
      ++set->dropped_outside_map;
      return;
    }
  }
  Box box = turned.local().intersection(turned.local_bounds(map));
  if (box.isEmpty()) {
    ++set->dropped_outside_map;
    return;
  }
  // A bottom at the floor would let the planner slip under the building at z = floor.
  if (box.min().z() - map.min().z() <= world.obstacles.ground_tolerance) {
    box.min().z() = map.min().z() - world.obstacles.ground_extension;
  }
  ObstacleBox ob;
  ob.building = b.name;
  ob.building_index = static_cast<int>(index);
  ob.raw = TurnedBox(box, turned.yaw());
  out->boxes.push_back(ob);
  out->owner_stats.push_back(stats_index);
}

// Errors of the scene's world name its file first.
std::string file_prefix(const World& world) {
  return world.file.empty() ? std::string() : world.file.string() + ": ";
}

// The footprint cover of a cluster; past a cap, an Error naming the scene, the field and the
// buildings.
FootprintCover cluster_cover(const World& world, const std::vector<std::size_t>& cluster,
                             const std::vector<const TriangleMesh*>& meshes) {
  try {
    return footprint_cover(meshes, world.obstacles.max_error_m);
  } catch (const Error& e) {
    const std::string more =
        cluster.size() > 1 ? fmt::format(" and {} touching it", cluster.size() - 1) : "";
    throw Error(fmt::format("{}/obstacles/max_error_m: building '{}'{}: {}", file_prefix(world),
                            world.buildings[cluster.front()].name, more, e.what()));
  }
}

// Footprint covers per cluster of touching buildings (cover_clusters()), in the frame of the
// cluster's walls with "walls"; each box goes to the member whose bounds (in that frame) hold
// most of it. Per building, its boxes.
std::vector<std::vector<TurnedBox>> footprint_boxes(const World& world, bool walls) {
  std::vector<std::vector<TurnedBox>> assigned(world.buildings.size());
  for (const auto& c : cover_clusters(world.buildings, world.map)) {
    if (c.empty()) continue;
    std::vector<const TriangleMesh*> meshes;
    for (std::size_t i : c) meshes.push_back(&world.buildings[i].mesh);
    const TurnedBox frame(Box(), walls ? wall_yaw(meshes) : 0.0);
    std::vector<TriangleMesh> local;
    if (!frame.axis_aligned()) {
      local.reserve(meshes.size());
      for (const TriangleMesh* m : meshes) local.push_back(to_frame(*m, frame));
      for (std::size_t k = 0; k < meshes.size(); ++k) meshes[k] = &local[k];
    }
    std::vector<Box> own;  // each member's bounds in the frame
    for (const TriangleMesh* m : meshes) own.push_back(m->bounds());
    for (const Box& box : cluster_cover(world, c, meshes).boxes) {
      std::size_t owner = 0;
      double best = -1.0;
      for (std::size_t k = 0; k < c.size(); ++k) {
        const double v = volume(box.intersection(own[k]));
        if (v > best) {
          best = v;
          owner = k;
        }
      }
      assigned[c[owner]].emplace_back(box, frame.yaw());
    }
  }
  return assigned;
}

// A building's boxes (not terrain): its share of the footprint covers, or its bounding box or
// decomposition (`bbox`), in its walls' frame with "walls". Sets its defects and rule.
std::vector<TurnedBox> building_boxes(const Building& b, const World& world, bool walls,
                                      std::vector<TurnedBox>* footprint, BuildingBoxStats* stats,
                                      ObstacleSet* set) {
  std::vector<TurnedBox> boxes;
  stats->defects = analyse_mesh(b.mesh, &stats->rule);
  if (world.obstacles.cover == CoverMode::kFootprint) {
    if (!b.mesh.empty() && !b.mesh.bounds().intersects(world.map)) {
      // Wholly outside the map: counted as one dropped box, without computing its cover.
      ++set->dropped_outside_map;
    } else {
      boxes = std::move(*footprint);
    }
    return boxes;
  }
  const TurnedBox frame(Box(), walls && !b.mesh.empty() ? wall_yaw({&b.mesh}) : 0.0);
  const std::vector<Box> local = frame.axis_aligned()
                                     ? decompose_building(b.mesh, world.obstacles)
                                     : decompose_building(to_frame(b.mesh, frame), world.obstacles);
  for (const Box& box : local) boxes.emplace_back(box, frame.yaw());
  return boxes;
}

// Adds a building's figures to the set's: defects, solids by rule, volumes.
void count_building(const Building& b, const std::vector<TurnedBox>& boxes, BuildingBoxStats* stats,
                    ObstacleSet* set) {
  set->defects += stats->defects;
  if (!b.mesh.empty()) {
    ++(stats->rule == SolidRule::kWinding  ? set->solids_winding
       : stats->rule == SolidRule::kParity ? set->solids_parity
                                           : set->solids_open);
  }
  stats->mesh_box_volume = volume(b.mesh.bounds());
  for (const TurnedBox& box : boxes) stats->boxes_volume += volume(box.local());
  stats->excess_volume = std::max(0.0, stats->boxes_volume - enclosed_volume(b.mesh));
}

// One height field over the map for all terrain entries (`terrain`, their stats at
// `stats_index`); its columns are named after the first terrain building.
void add_terrain_columns(const World& world, const std::vector<const TriangleMesh*>& terrain,
                         std::size_t stats_index, Candidates* out) {
  const Box& map = world.map;
  TerrainColumnSettings ts;
  ts.cell_m = world.obstacles.terrain_cell_m;
  ts.bottom_z = map.min().z() - world.obstacles.ground_extension;
  ts.min_top_z = map.min().z();
  ts.merge_tolerance_m = world.obstacles.max_error_m;
  std::size_t first = 0;
  while (!world.buildings[first].terrain) ++first;
  std::vector<Box> columns;
  try {
    columns = terrain_columns(terrain, map, ts);
  } catch (const Error& e) {
    throw Error(file_prefix(world) + e.what());
  }
  for (const Box& box : columns) {
    ObstacleBox ob;
    ob.building = world.buildings[first].name;
    ob.building_index = static_cast<int>(first);
    Box raw = box.intersection(map);
    raw.min().z() = ts.bottom_z;
    if (raw.isEmpty()) continue;
    ob.raw = TurnedBox(raw);
    out->boxes.push_back(ob);
    out->owner_stats.push_back(stats_index);
  }
}

// The candidates not contained in another, inflated, into the set.
void keep_uncontained(Candidates* candidates, ObstacleSet* set) {
  std::vector<TurnedBox> raw;
  raw.reserve(candidates->boxes.size());
  for (const ObstacleBox& ob : candidates->boxes) raw.push_back(ob.raw);
  const std::vector<bool> removed = internal::contained_boxes(raw);
  for (std::size_t i = 0; i < candidates->boxes.size(); ++i) {
    if (removed[i]) {
      ++set->removed_contained;
      continue;
    }
    ObstacleBox& ob = candidates->boxes[i];
    ob.inflated = ob.raw.grown(set->inflation);
    BuildingBoxStats& owner = set->buildings[candidates->owner_stats[i]];
    ++owner.boxes;
    if (owner.terrain) ++set->terrain_boxes;
    set->boxes.push_back(std::move(ob));
  }
}

}  // namespace

ObstacleSet extract_obstacles(const World& world, double inflation) {
  ObstacleSet set;
  set.inflation = inflation;
  const bool walls = world.obstacles.orientation == BoxOrientation::kWalls;
  std::vector<std::vector<TurnedBox>> footprint;
  if (world.obstacles.cover == CoverMode::kFootprint) footprint = footprint_boxes(world, walls);
  Candidates candidates;
  std::vector<const TriangleMesh*> terrain;
  std::size_t terrain_stats = 0;
  for (std::size_t i = 0; i < world.buildings.size(); ++i) {
    const Building& b = world.buildings[i];
    BuildingBoxStats stats;
    stats.name = b.name;
    stats.triangles = static_cast<int>(b.mesh.triangles.size());
    stats.terrain = b.terrain;
    if (b.terrain) {
      set.terrain_bounds.extend(b.mesh.bounds());
      if (terrain.empty()) terrain_stats = set.buildings.size();
      terrain.push_back(&b.mesh);
      set.buildings.push_back(stats);
      continue;
    }
    set.building_bounds.extend(b.mesh.bounds());
    std::vector<TurnedBox> none;
    const std::vector<TurnedBox> boxes =
        building_boxes(b, world, walls, footprint.empty() ? &none : &footprint[i], &stats, &set);
    count_building(b, boxes, &stats, &set);
    for (const TurnedBox& box : boxes) {
      add_candidate(box, b, i, set.buildings.size(), world, &candidates, &set);
    }
    set.buildings.push_back(stats);
  }
  if (!terrain.empty()) add_terrain_columns(world, terrain, terrain_stats, &candidates);
  keep_uncontained(&candidates, &set);
  return set;
}

}  // namespace uavrhc
