#include "bench/street_pairs.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "bench/kino_reference.h"

namespace uavrhc::bench {

ReferenceGrid::ReferenceGrid(const Scene& scene, const ObstacleSet& obstacles, double cell)
    : h_(cell), origin_(scene.world.map.min()) {
  const Eigen::Vector3d size = scene.world.map.sizes();
  n_[0] = std::max(1, static_cast<int>(size.x() / h_));
  n_[1] = std::max(1, static_cast<int>(size.y() / h_));
  n_[2] = std::max(1, static_cast<int>(size.z() / h_));
  free_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2], 1);
  for (const ObstacleBox& b : obstacles.boxes) {
    // A turned box: the cells of its world bounds whose centres lie more than h inside it, in
    // its own frame.
    const bool turned = !b.inflated.axis_aligned();
    const Eigen::AlignedBox3d bounds = turned ? b.inflated.grown(-h_).bounds() : b.inflated.local();
    if (bounds.isEmpty()) continue;
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      // centres c = origin + (i + 0.5) h strictly inside (min + h, max - h)
      const double from = bounds.min()[a] + (turned ? 0.0 : h_);
      const double to = bounds.max()[a] - (turned ? 0.0 : h_);
      lo[a] = std::max(0, static_cast<int>(std::floor((from - origin_[a]) / h_ - 0.5)) + 1);
      hi[a] = std::min(n_[a] - 1, static_cast<int>(std::ceil((to - origin_[a]) / h_ - 0.5)) - 1);
    }
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) {
          if (turned && !b.inflated.interior_contains(
                            origin_ + h_ * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5), h_)) {
            continue;
          }
          free_[index(i, j, k)] = 0;
        }
  }
}

bool ReferenceGrid::cell_of(const Eigen::Vector3d& p, int* c) const {
  for (int a = 0; a < 3; ++a) {
    c[a] = static_cast<int>(std::floor((p[a] - origin_[a]) / h_));
    c[a] = std::clamp(c[a], 0, n_[a] - 1);
  }
  return free_[index(c[0], c[1], c[2])] != 0;
}

Eigen::Vector3d ReferenceGrid::centre(const int* c) const {
  return origin_ + h_ * Eigen::Vector3d(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5);
}

std::vector<int> ReferenceGrid::hops_from(const Eigen::Vector3d& goal) const {
  std::vector<int> hops(free_.size(), -1);
  int g[3];
  if (!cell_of(goal, g)) return hops;
  std::vector<int> frontier{index(g[0], g[1], g[2])}, next;
  hops[frontier[0]] = 0;
  for (int level = 0; !frontier.empty(); ++level) {
    next.clear();
    for (int idx : frontier) {
      const int i = idx % n_[0], j = (idx / n_[0]) % n_[1], k = idx / (n_[0] * n_[1]);
      for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            if (!di && !dj && !dk) continue;
            const int t[3] = {i + di, j + dj, k + dk};
            if (t[0] < 0 || t[1] < 0 || t[2] < 0 || t[0] >= n_[0] || t[1] >= n_[1] || t[2] >= n_[2])
              continue;
            const int to = index(t[0], t[1], t[2]);
            if (hops[to] >= 0 || !block_free(i, j, k, di, dj, dk)) continue;
            hops[to] = level + 1;
            next.push_back(to);
          }
    }
    std::swap(frontier, next);
  }
  return hops;
}

std::optional<double> ReferenceGrid::length(const std::vector<int>& hops, const Eigen::Vector3d& p,
                                            const Eigen::Vector3d& goal) const {
  int c[3], g[3];
  if (!cell_of(p, c) || !cell_of(goal, g)) return std::nullopt;
  const int h = hops[index(c[0], c[1], c[2])];
  if (h < 0) return std::nullopt;
  return (p - centre(c)).lpNorm<Eigen::Infinity>() + h * h_ +
         (goal - centre(g)).lpNorm<Eigen::Infinity>();
}

bool ReferenceGrid::block_free(int i, int j, int k, int di, int dj, int dk) const {
  for (int a = std::min(0, dk); a <= std::max(0, dk); ++a)
    for (int b = std::min(0, dj); b <= std::max(0, dj); ++b)
      for (int c = std::min(0, di); c <= std::max(0, di); ++c) {
        if (!free_[index(i + c, j + b, k + a)]) return false;
      }
  return true;
}

double reference_cell(const Scene& scene) {
  return std::clamp(std::cbrt(scene.world.map.sizes().prod() / 3e6), 0.5, 2.0);
}

double reference_steps(double length, const Vehicle& v, double dt) {
  const double t = length >= v.v_max * v.v_max / v.a_max ? length / v.v_max + v.v_max / v.a_max
                                                         : 2.0 * std::sqrt(length / v.a_max);
  return t / dt;
}

nlohmann::json pair_json(const StreetPair& p) {
  return {{"start", {p.start.x(), p.start.y(), p.start.z()}},
          {"goal", {p.goal.x(), p.goal.y(), p.goal.z()}},
          {"m_ref", p.m_ref},
          {"m_kin", p.m_kin ? nlohmann::json(*p.m_kin) : nlohmann::json()}};
}

StreetPair with_references(StreetPair pair, const Scene& scene, const ObstacleSet& obstacles) {
  const ReferenceGrid grid(scene, obstacles, reference_cell(scene));
  const Vehicle& vehicle = scene.mission.vehicle;
  const auto length = grid.length(grid.hops_from(pair.goal), pair.start, pair.goal);
  pair.m_ref = length ? reference_steps(*length, vehicle, scene.planner.dt) : 0.0;
  const KinoReference kino(obstacles, scene.world.map, vehicle.v_max, vehicle.a_max,
                           scene.planner.dt);
  pair.m_kin = kino.steps(pair.start, pair.goal);
  return pair;
}

std::vector<StreetPair> draw_street_pairs(const Scene& scene,
                                          const std::vector<const ObstacleSet*>& sets, int count,
                                          std::string* note) {
  const ReferenceGrid grid(scene, *sets.front(), reference_cell(scene));
  const Vehicle& vehicle = scene.mission.vehicle;
  const KinoReference kino(*sets.front(), scene.world.map, vehicle.v_max, vehicle.a_max,
                           scene.planner.dt);
  std::mt19937 rng(7);
  auto u01 = [&rng] { return static_cast<double>(rng()) / 4294967296.0; };
  const double z = scene.mission.start.position.z();
  const Eigen::Vector3d lo = scene.world.map.min(), size = scene.world.map.sizes();
  const double diagonal = std::hypot(size.x(), size.y());
  auto free_point = [&](Eigen::Vector3d* p) {
    for (int tries = 0; tries < 5000; ++tries) {
      *p = Eigen::Vector3d(lo.x() + 2 + (size.x() - 4) * u01(), lo.y() + 2 + (size.y() - 4) * u01(),
                           z);
      int cell_index[3];
      if (!grid.cell_of(*p, cell_index)) continue;
      bool clear = true;
      for (const ObstacleSet* set : sets) {
        for (const ObstacleBox& b : set->boxes) {
          if (b.inflated.exterior_distance(*p) < 0.5) clear = false;
        }
      }
      if (clear) return true;
    }
    return false;
  };
  std::vector<StreetPair> chosen;
  int far_enough = 0, unconnected = 0;
  for (int tries = 0; tries < 400 && static_cast<int>(chosen.size()) < count; ++tries) {
    StreetPair p;
    if (!free_point(&p.start) || !free_point(&p.goal)) break;
    if ((p.start - p.goal).head<2>().norm() < 0.6 * diagonal) continue;
    ++far_enough;
    const auto length = grid.length(grid.hops_from(p.goal), p.start, p.goal);
    if (!length) {
      ++unconnected;  // not connected at this altitude
      continue;
    }
    p.m_ref = reference_steps(*length, vehicle, scene.planner.dt);
    p.m_kin = kino.steps(p.start, p.goal);
    chosen.push_back(p);
  }
  if (static_cast<int>(chosen.size()) < count && note != nullptr) {
    *note = std::to_string(chosen.size()) + " of " + std::to_string(count) + " pairs found (" +
            std::to_string(far_enough) + " far enough apart, " + std::to_string(unconnected) +
            " of them unconnected)";
  }
  return chosen;
}

}  // namespace uavrhc::bench
