#include "planner/internal/cost_to_go.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include "world/error.h"

namespace uavrhc {

namespace {

constexpr double kTol = 1e-6;           // touching a face is outside (as in the MILP)
constexpr double kCornerOffset = 0.05;  // m: corner waypoints sit this far outside their box
constexpr double kMaxLatticePoints = 4e6;
constexpr double kWaypointSpacing = 5.0;  // m between sub-lattice waypoints
constexpr double kBlendL1 = 0.5;          // e of the inf_l1 metric: |d|_inf + e |d|_1
constexpr float kUnreached = std::numeric_limits<float>::infinity();

// Corner waypoints of a box at altitude z: its vertical edges, kCornerOffset outside both
// faces that meet there, in the world frame.
std::array<Eigen::Vector3d, 4> corners_at(const TurnedBox& box, double z) {
  const Eigen::AlignedBox3d& b = box.local();
  std::array<Eigen::Vector3d, 4> out;
  std::size_t k = 0;
  for (double x : {b.min().x() - kCornerOffset, b.max().x() + kCornerOffset})
    for (double y : {b.min().y() - kCornerOffset, b.max().y() + kCornerOffset})
      out[k++] = box.to_world(Eigen::Vector3d(x, y, z));
  return out;
}

}  // namespace

CostToGo::CostToGo(const Scene& scene, std::vector<TurnedBox> boxes, double cell_m)
    : boxes_(std::move(boxes)), map_(scene.world.map) {
  const auto begin = std::chrono::steady_clock::now();
  const CostToGoSettings& settings = scene.planner.cost_to_go;
  manhattan_ = settings.metric == CostToGoSettings::Metric::kL1;
  blend_ = settings.metric == CostToGoSettings::Metric::kInfL1 ? kBlendL1 : 0.0;
  chebyshev_ = !manhattan_ && blend_ == 0.0 && scene.mission.vehicle.limit_norm == LimitNorm::kInf;
  if (cell_m <= 0.0) cell_m = settings.cell_m;
  if (blend_ > 0.0) {
    // |d|_inf + e |d|_1 = max over axes j and sign vectors s of s_j d_j + e s . d.
    for (int v = 0; v < 8; ++v) {
      const Eigen::Vector3d s(v & 1 ? 1.0 : -1.0, v & 2 ? 1.0 : -1.0, v & 4 ? 1.0 : -1.0);
      for (int j = 0; j < 3; ++j) {
        Eigen::Vector3d n = blend_ * s;
        n[j] += s[j];
        normals_.push_back(n);
      }
    }
  } else if (manhattan_) {
    // |d|_1 = max over the 8 sign vectors s of s . d.
    for (int v = 0; v < 8; ++v) {
      normals_.emplace_back(v & 1 ? 1.0 : -1.0, v & 2 ? 1.0 : -1.0, v & 4 ? 1.0 : -1.0);
    }
  } else if (chebyshev_) {
    for (int j = 0; j < 3; ++j) {
      normals_.push_back(Eigen::Vector3d::Unit(j));
      normals_.push_back(-Eigen::Vector3d::Unit(j));
    }
  } else {
    // 26 directions of the lattice, normalised: max_f n_f . d is within 1 - cos(35 deg) of
    // |d|_2 from below, never above it.
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          if (di == 0 && dj == 0 && dk == 0) continue;
          normals_.push_back(Eigen::Vector3d(di, dj, dk).normalized());
        }
  }
  const Eigen::Vector3d size = map_.sizes();
  h_ = cell_m > 0.0 ? cell_m : 1.0;
  if (cell_m <= 0.0) {
    const double points = (size.x() + 1) * (size.y() + 1) * (size.z() + 1);
    if (points > kMaxLatticePoints) h_ = std::cbrt(points / kMaxLatticePoints);
  }
  origin_ = map_.min();
  nx_ = static_cast<int>(std::floor(size.x() / h_ + 1e-9)) + 1;
  ny_ = static_cast<int>(std::floor(size.y() / h_ + 1e-9)) + 1;
  nz_ = static_cast<int>(std::floor(size.z() / h_ + 1e-9)) + 1;
  if (static_cast<double>(nx_) * ny_ * nz_ > 8 * kMaxLatticePoints) {
    throw Error("cost-to-go: a lattice of " + std::to_string(nx_) + " x " + std::to_string(ny_) +
                " x " + std::to_string(nz_) + " points at a " + std::to_string(h_) +
                " m cell is too large");
  }
  stats_.cell_m = h_;
  stats_.lattice_points = nx_ * ny_ * nz_;
  build_index();
  rasterise();
  search(scene.mission.goal.position);
  add_waypoints(scene);
  stats_.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

double CostToGo::metric(const Eigen::Vector3d& d) const {
  if (blend_ > 0.0) return d.lpNorm<Eigen::Infinity>() + blend_ * d.lpNorm<1>();
  if (manhattan_) return d.lpNorm<1>();
  return chebyshev_ ? d.lpNorm<Eigen::Infinity>() : d.norm();
}

Eigen::Vector3d CostToGo::point(int index) const {
  const int i = index % nx_;
  const int j = (index / nx_) % ny_;
  const int k = index / (nx_ * ny_);
  return origin_ + h_ * Eigen::Vector3d(i, j, k);
}

int CostToGo::cell_x(double x) const {
  return std::clamp(static_cast<int>(std::floor((x - origin_.x()) / index_cell_)), 0, ix_ - 1);
}

int CostToGo::cell_y(double y) const {
  return std::clamp(static_cast<int>(std::floor((y - origin_.y()) / index_cell_)), 0, iy_ - 1);
}

void CostToGo::build_index() {
  const Eigen::Vector3d size = map_.sizes();
  ix_ = std::max(1, static_cast<int>(std::ceil(size.x() / index_cell_)));
  iy_ = std::max(1, static_cast<int>(std::ceil(size.y() / index_cell_)));
  aligned_index_.assign(static_cast<std::size_t>(ix_) * iy_, {});
  turned_index_.assign(aligned_index_.size(), {});
  for (std::size_t b = 0; b < boxes_.size(); ++b) {
    const Eigen::AlignedBox3d box = boxes_[b].bounds();
    const int i0 = cell_x(box.min().x()), i1 = cell_x(box.max().x());
    const int j0 = cell_y(box.min().y()), j1 = cell_y(box.max().y());
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const std::size_t c = static_cast<std::size_t>(j) * ix_ + i;
        (boxes_[b].axis_aligned() ? aligned_index_ : turned_index_)[c].push_back(
            static_cast<int>(b));
      }
  }
}

bool CostToGo::sees(const Eigen::Vector3d& a, const Eigen::Vector3d& b_end) const {
  // Which boxes can fail the face rule: if no face holds both ends, on every local axis the
  // ends' interval meets the box's, so the segment's bounding box in the box's frame meets the
  // box. That box has the segment as its diagonal, so it lies in the ball on that diameter.
  // For an axis-aligned box it is the segment's own bounds; a turned box can fail the rule
  // from beyond them (a segment past a corner, apart from the box's world bounds), and the
  // MILP's rule for such a pair is a face too: turned boxes are looked up over the ball.
  auto blocked = [&](const std::vector<std::vector<int>>& index, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi) {
    const int i0 = cell_x(lo.x()), i1 = cell_x(hi.x());
    const int j0 = cell_y(lo.y()), j1 = cell_y(hi.y());
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        for (int b : index[static_cast<std::size_t>(j) * ix_ + i]) {
          if (!boxes_[static_cast<std::size_t>(b)].clears(a, b_end, kTol)) return true;
        }
      }
    }
    return false;
  };
  if (blocked(aligned_index_, a.cwiseMin(b_end), a.cwiseMax(b_end))) return false;
  const Eigen::Vector3d mid = 0.5 * (a + b_end);
  const double radius = 0.5 * (b_end - a).norm() + kTol;
  return !blocked(turned_index_, mid.array() - radius, mid.array() + radius);
}

void CostToGo::rasterise() {
  blocked_.assign(static_cast<std::size_t>(nx_) * ny_ * nz_, 0);
  const int n[3] = {nx_, ny_, nz_};
  for (const TurnedBox& turned : boxes_) {
    if (!turned.axis_aligned()) {
      rasterise_turned(turned);
      continue;
    }
    const Eigen::AlignedBox3d& box = turned.local();
    const Eigen::Vector3d lo = (box.min().array() + kTol - origin_.array()) / h_;
    const Eigen::Vector3d hi = (box.max().array() - kTol - origin_.array()) / h_;
    for (int type = 0; type < 8; ++type) {
      int first[3], last[3];
      bool empty = false;
      for (int a = 0; a < 3; ++a) {
        const bool interval = (type >> a) & 1;
        // interval [i, i+1] meets (lo, hi): i + 1 > lo and i < hi; point i: lo < i < hi.
        const int from = static_cast<int>(std::floor(interval ? lo[a] - 1.0 : lo[a])) + 1;
        const int to = static_cast<int>(std::ceil(hi[a])) - 1;
        first[a] = std::max(from, 0);
        last[a] = std::min(to, interval ? n[a] - 2 : n[a] - 1);
        if (first[a] > last[a]) empty = true;
      }
      if (empty) continue;
      const unsigned char bit = static_cast<unsigned char>(1u << type);
      for (int k = first[2]; k <= last[2]; ++k)
        for (int j = first[1]; j <= last[1]; ++j)
          for (int i = first[0]; i <= last[0]; ++i) blocked_[point_index(i, j, k)] |= bit;
    }
  }
  int free_points = 0;
  for (unsigned char b : blocked_) free_points += (b & 1) == 0;
  stats_.free_points = free_points;
}

// A turned box: per element type and lattice column (i, j), the element's x-y rectangle is
// projected on the box's two turned axes; where neither separates it, the element is blocked
// at the heights where its z interval meets the box's (the top and bottom faces).
void CostToGo::rasterise_turned(const TurnedBox& box) {
  const int n[3] = {nx_, ny_, nz_};
  const Eigen::AlignedBox3d bounds = box.bounds();
  const Eigen::AlignedBox3d& local = box.local();
  const double zlo = (local.min().z() + kTol - origin_.z()) / h_;
  const double zhi = (local.max().z() - kTol - origin_.z()) / h_;
  for (int type = 0; type < 8; ++type) {
    const bool ix = type & 1, iy = type & 2, iz = type & 4;
    int first[2], last[2];
    for (int a = 0; a < 2; ++a) {
      const bool interval = a == 0 ? ix : iy;
      first[a] = std::max(0, static_cast<int>(std::floor((bounds.min()[a] - origin_[a]) / h_)) - 1);
      last[a] = std::min(interval ? n[a] - 2 : n[a] - 1,
                         static_cast<int>(std::ceil((bounds.max()[a] - origin_[a]) / h_)) + 1);
    }
    const int k_from = std::max(0, static_cast<int>(std::floor(iz ? zlo - 1.0 : zlo)) + 1);
    const int k_to = std::min(iz ? nz_ - 2 : nz_ - 1, static_cast<int>(std::ceil(zhi)) - 1);
    if (k_from > k_to) continue;
    const unsigned char bit = static_cast<unsigned char>(1u << type);
    for (int j = first[1]; j <= last[1]; ++j) {
      for (int i = first[0]; i <= last[0]; ++i) {
        const Eigen::Vector3d lo = origin_ + h_ * Eigen::Vector3d(i, j, 0.0);
        const Eigen::Vector3d hi = lo + h_ * Eigen::Vector3d(ix ? 1.0 : 0.0, iy ? 1.0 : 0.0, 0.0);
        bool separated = false;
        for (int a = 0; a < 2 && !separated; ++a) {
          const auto [p0, p1] = box.range(Eigen::AlignedBox3d(lo, hi), a);
          separated = p1 <= local.min()[a] + kTol || p0 >= local.max()[a] - kTol;
        }
        if (separated) continue;
        for (int k = k_from; k <= k_to; ++k) blocked_[point_index(i, j, k)] |= bit;
      }
    }
  }
}

bool CostToGo::element_blocked(int i, int j, int k, int type) const {
  return (blocked_[point_index(i, j, k)] >> type) & 1;
}

bool CostToGo::edge_free(int i, int j, int k, int di, int dj, int dk) const {
  const int ti = i + di, tj = j + dj, tk = k + dk;
  if (ti < 0 || tj < 0 || tk < 0 || ti >= nx_ || tj >= ny_ || tk >= nz_) return false;
  const int type = (di != 0 ? 1 : 0) | (dj != 0 ? 2 : 0) | (dk != 0 ? 4 : 0);
  return !element_blocked(std::min(i, ti), std::min(j, tj), std::min(k, tk), type);
}

// A move to one of the 26 neighbours as index offsets: to the neighbour, and to the element's
// lowest point (blocked_ holds an element at its lowest corner), with the element's bit.
struct CostToGo::Move {
  std::array<int, 3> d;
  int to;
  int element;
  unsigned char bit;
  float weight;
};

std::vector<std::pair<int, double>> CostToGo::goal_seeds(const Eigen::Vector3d& goal) const {
  // The free lattice points within one cell of the goal (inf-norm) that it sees.
  std::vector<std::pair<int, double>> seeds;
  const Eigen::Vector3d u = (goal - origin_) / h_;
  for (int k = static_cast<int>(std::floor(u.z())) - 1;
       k <= static_cast<int>(std::floor(u.z())) + 2; ++k)
    for (int j = static_cast<int>(std::floor(u.y())) - 1;
         j <= static_cast<int>(std::floor(u.y())) + 2; ++j)
      for (int i = static_cast<int>(std::floor(u.x())) - 1;
           i <= static_cast<int>(std::floor(u.x())) + 2; ++i) {
        if (i < 0 || j < 0 || k < 0 || i >= nx_ || j >= ny_ || k >= nz_) continue;
        const int idx = point_index(i, j, k);
        if (blocked_[idx] & 1) continue;
        const Eigen::Vector3d q = point(idx);
        if ((q - goal).lpNorm<Eigen::Infinity>() > h_ + kTol || !sees(goal, q)) continue;
        seeds.emplace_back(idx, metric(q - goal));
      }
  return seeds;
}

std::vector<CostToGo::Move> CostToGo::lattice_moves() const {
  // The 26 neighbours; for the 1-norm the 6 along the axes suffice (a diagonal element free of
  // every box has free axis edges of the same total length).
  std::vector<Move> moves;
  const int row = nx_, layer = nx_ * ny_;
  for (int dk = -1; dk <= 1; ++dk)
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int axes = std::abs(di) + std::abs(dj) + std::abs(dk);
        if (axes == 0 || (manhattan_ && axes > 1)) continue;
        // A king move's metric: exact on the lattice for the 2-norm's directions and for
        // inf + e l1 (a vector's king path costs |d|_inf + e |d|_1 in whole moves).
        const double w = h_ * (chebyshev_     ? 1.0
                               : blend_ > 0.0 ? 1.0 + blend_ * axes
                               : manhattan_   ? axes
                                              : std::sqrt(static_cast<double>(axes)));
        const int type = (di != 0 ? 1 : 0) | (dj != 0 ? 2 : 0) | (dk != 0 ? 4 : 0);
        moves.push_back({{di, dj, dk},
                         di + dj * row + dk * layer,
                         std::min(di, 0) + std::min(dj, 0) * row + std::min(dk, 0) * layer,
                         static_cast<unsigned char>(1u << type),
                         static_cast<float>(w)});
      }
  return moves;
}

// The free neighbours of point `idx` along free edges, with the move's weight; the map's
// bounds are tested only for points on its boundary.
template <typename Visit>
void CostToGo::visit_neighbours(int idx, const std::vector<Move>& moves, Visit&& visit) const {
  const int layer = nx_ * ny_;
  const int i = idx % nx_, j = (idx / nx_) % ny_, k = idx / layer;
  const bool inner = i > 0 && j > 0 && k > 0 && i < nx_ - 1 && j < ny_ - 1 && k < nz_ - 1;
  for (const Move& m : moves) {
    if (inner ? (blocked_[static_cast<std::size_t>(idx + m.element)] & m.bit) != 0
              : !edge_free(i, j, k, m.d[0], m.d[1], m.d[2]))
      continue;
    const int to = idx + m.to;
    if (blocked_[static_cast<std::size_t>(to)] & 1) continue;
    visit(to, m.weight);
  }
}

long CostToGo::search_unit_moves(std::vector<std::pair<int, double>> seeds,
                                 const std::vector<Move>& moves) {
  // Every move costs one cell, h: Dijkstra with the seeds in order of their offset and a
  // first-in first-out queue, which stays sorted since each entry is its parent + h.
  std::sort(seeds.begin(), seeds.end(),
            [](const auto& x, const auto& y) { return x.second < y.second; });
  const std::size_t total = blocked_.size();
  std::vector<int> fifo;
  fifo.reserve(total / 4);
  std::vector<char> done(total, 0);
  std::size_t head = 0, next_seed = 0;
  for (const auto& [idx, off] : seeds) cost_[idx] = std::min(cost_[idx], static_cast<float>(off));
  const float step = static_cast<float>(h_);
  long edges = 0;
  while (head < fifo.size() || next_seed < seeds.size()) {
    int idx;
    if (next_seed < seeds.size() &&
        (head >= fifo.size() || seeds[next_seed].second <= cost_[fifo[head]])) {
      idx = seeds[next_seed++].first;
    } else {
      idx = fifo[head++];
    }
    if (done[idx]) continue;
    done[idx] = 1;
    const float c = cost_[idx];
    visit_neighbours(idx, moves, [&](int to, float) {
      ++edges;
      if (c + step < cost_[to]) {
        cost_[to] = c + step;
        parent_[to] = idx;
        fifo.push_back(to);
      }
    });
  }
  return edges;
}

long CostToGo::search_buckets(const std::vector<std::pair<int, double>>& seeds,
                              const std::vector<Move>& moves) {
  // Dijkstra with moves of 1-3 axes and seeds off the lattice, by buckets of cost (Dial): a
  // bucket is `width`, half the cheapest move, wide, so a node's relaxations land in later
  // buckets, and each bucket is sorted by (cost, index) when its turn comes. That is the
  // order a binary heap of (cost, index) pops, without its log n per entry. Den Haag's
  // street tile with `footprint` covers (2.6 million points at 1.21 m): 1.02 -> 0.74 s,
  // and 0.50 s with the moves as index offsets.
  float w_min = std::numeric_limits<float>::infinity(), w_max = 0.0f;
  for (const Move& m : moves) {
    w_min = std::min(w_min, m.weight);
    w_max = std::max(w_max, m.weight);
  }
  const double width = 0.5 * w_min;
  double span = w_max;
  for (const auto& seed : seeds) span = std::max(span, seed.second);
  const std::size_t ring = static_cast<std::size_t>(std::ceil(span / width)) + 2;
  using Item = std::pair<float, int>;
  std::vector<std::vector<Item>> buckets(ring);
  std::size_t pending = 0;
  auto push = [&](float c, int idx) {
    buckets[static_cast<std::size_t>(std::floor(c / width)) % ring].emplace_back(c, idx);
    ++pending;
  };
  for (const auto& [idx, off] : seeds) {
    if (off < cost_[idx]) {
      cost_[idx] = static_cast<float>(off);
      push(cost_[idx], idx);
    }
  }
  long edges = 0;
  std::vector<Item> items;
  for (std::size_t current = 0; pending > 0; ++current) {
    items.swap(buckets[current % ring]);
    pending -= items.size();
    std::sort(items.begin(), items.end());
    for (const auto& [c, idx] : items) {
      if (c > cost_[idx]) continue;
      visit_neighbours(idx, moves, [&, c = c, idx = idx](int to, float w) {
        ++edges;
        if (c + w < cost_[to]) {
          cost_[to] = c + w;
          parent_[to] = idx;
          push(cost_[to], to);
        }
      });
    }
    items.clear();
  }
  return edges;
}

void CostToGo::search(const Eigen::Vector3d& goal) {
  goal_ = goal;
  cost_.assign(blocked_.size(), kUnreached);
  parent_.assign(blocked_.size(), -1);
  const std::vector<std::pair<int, double>> seeds = goal_seeds(goal);
  const std::vector<Move> moves = lattice_moves();
  const long edges =
      chebyshev_ || manhattan_ ? search_unit_moves(seeds, moves) : search_buckets(seeds, moves);
  stats_.edges = edges / 2;
  int reached = 0;
  for (float c : cost_) reached += c < kUnreached;
  stats_.reached_points = reached;
}

std::optional<std::pair<int, double>> CostToGo::best_lattice_link(const Eigen::Vector3d& p) const {
  // The reached points of the 4 x 4 x 4 cell block around p, least estimate first (ties in
  // scan order), and the first that p sees: the least estimate among those it sees, with one
  // sight test in the common case. Measured: Den Haag's `footprint` flight (22,035 boxes)
  // spent 18 % of its time in sees(), from here, when every point cheaper than the best so far
  // was tested in scan order.
  struct Candidate {
    double value;
    int idx;
  };
  Candidate candidates[64];
  int count = 0;
  const Eigen::Vector3d u = (p - origin_) / h_;
  const int fi = static_cast<int>(std::floor(u.x())), fj = static_cast<int>(std::floor(u.y())),
            fk = static_cast<int>(std::floor(u.z()));
  for (int k = fk - 1; k <= fk + 2; ++k)
    for (int j = fj - 1; j <= fj + 2; ++j)
      for (int i = fi - 1; i <= fi + 2; ++i) {
        if (i < 0 || j < 0 || k < 0 || i >= nx_ || j >= ny_ || k >= nz_) continue;
        const int idx = point_index(i, j, k);
        if (!(cost_[idx] < kUnreached)) continue;
        candidates[count++] = {metric(p - point(idx)) + cost_[idx], idx};
      }
  std::stable_sort(candidates, candidates + count,
                   [](const Candidate& a, const Candidate& b) { return a.value < b.value; });
  for (int c = 0; c < count; ++c) {
    if (sees(p, point(candidates[c].idx))) {
      return std::make_pair(candidates[c].idx, candidates[c].value);
    }
  }
  return std::nullopt;
}

bool CostToGo::inside_box(const Eigen::Vector3d& p) const {
  // A box that holds p in no face's outside (within kTol) holds its bounds' index cell too.
  const std::size_t c = static_cast<std::size_t>(cell_y(p.y())) * ix_ + cell_x(p.x());
  for (const auto* index : {&aligned_index_, &turned_index_}) {
    for (int b : (*index)[c]) {
      if (!boxes_[static_cast<std::size_t>(b)].clears(p, p, kTol)) return true;
    }
  }
  return false;
}

std::optional<double> CostToGo::cost_from(const Eigen::Vector3d& p) const {
  // Inside a box, p sees nothing: every segment from it fails that box's face rule. Of Den
  // Haag's 319,916 `footprint` corner waypoints, 248,518 have no cost, 247,331 of them inside
  // a neighbouring box (of the same building, mostly); this answers those without the sight
  // tests of up to 64 lattice points.
  if (inside_box(p)) return std::nullopt;
  std::optional<double> best;
  if (sees(p, goal_)) best = metric(p - goal_);
  if (const auto link = best_lattice_link(p)) {
    if (!best || link->second < *best) best = link->second;
  }
  return best;
}

std::vector<Eigen::Vector3d> CostToGo::path_from(const Eigen::Vector3d& p) const {
  std::vector<Eigen::Vector3d> path{p};
  const auto link = best_lattice_link(p);
  const bool direct = sees(p, goal_);
  if (direct && (!link || metric(p - goal_) <= link->second)) {
    path.push_back(goal_);
    return path;
  }
  if (!link) return {};
  for (int idx = link->first; idx >= 0; idx = parent_[idx]) path.push_back(point(idx));
  path.push_back(goal_);
  return path;
}

std::vector<CostToGo::Node> CostToGo::path_nodes_in_sight(const Eigen::Vector3d& p,
                                                          const Eigen::AlignedBox3d& region) const {
  const auto link = best_lattice_link(p);
  if (!link) return {};
  std::vector<int> run;
  for (int idx = link->first; idx >= 0; idx = parent_[idx]) {
    const Eigen::Vector3d q = point(idx);
    if (!region.contains(q) || !sees(p, q)) break;
    run.push_back(idx);
  }
  std::vector<Node> out;
  if (run.empty()) return out;
  const int far = run.back(), half = run[run.size() / 2];
  out.push_back({point(far), cost_[far]});
  if (half != far) out.push_back({point(half), cost_[half]});
  return out;
}

std::vector<Eigen::Vector3d> CostToGo::shortcut(const std::vector<Eigen::Vector3d>& path) const {
  if (path.size() <= 2) return path;
  std::vector<Eigen::Vector3d> out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    // The farthest point in sight, found by doubling then bisection (sight is not monotone
    // along a path, so this is greedy, not optimal; every kept segment is clear).
    std::size_t good = i + 1, step = 1;
    while (good + step < path.size() && sees(path[i], path[good + step])) {
      good += step;
      step *= 2;
    }
    std::size_t lo = good, hi = std::min(good + step, path.size() - 1);
    while (hi > lo + 1) {
      const std::size_t mid = (lo + hi) / 2;
      if (sees(path[i], path[mid])) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    if (hi != lo && sees(path[i], path[hi])) lo = hi;
    out.push_back(path[lo]);
    i = lo;
  }
  return out;
}

void CostToGo::add_waypoints(const Scene& scene) {
  waypoints_.push_back({goal_, 0.0});
  auto add = [&](const Eigen::Vector3d& q) {
    if (!map_.contains(q)) return;
    if (const auto c = cost_from(q)) waypoints_.push_back({q, *c});
  };
  const double z_lo = map_.min().z(), z_hi = map_.max().z();
  for (const TurnedBox& turned : boxes_) {
    const Eigen::AlignedBox3d& box = turned.local();
    std::vector<double> levels{std::clamp(box.min().z() - kCornerOffset, z_lo, z_hi),
                               std::clamp(box.max().z() + kCornerOffset, z_lo, z_hi)};
    for (double z : {scene.mission.start.position.z(), scene.mission.goal.position.z()}) {
      if (z > box.min().z() && z < box.max().z()) levels.push_back(z);
    }
    for (double z : levels) {
      for (const Eigen::Vector3d& q : corners_at(turned, z)) add(q);
    }
  }
  const int stride = std::max(1, static_cast<int>(std::lround(kWaypointSpacing / h_)));
  for (int k = 0; k < nz_; k += stride)
    for (int j = 0; j < ny_; j += stride)
      for (int i = 0; i < nx_; i += stride) {
        const int idx = point_index(i, j, k);
        if (cost_[idx] < kUnreached) waypoints_.push_back({point(idx), cost_[idx]});
      }
  waypoint_index_.assign(static_cast<std::size_t>(ix_) * iy_, {});
  for (std::size_t w = 0; w < waypoints_.size(); ++w) {
    const Eigen::Vector3d& q = waypoints_[w].position;
    const int i = cell_x(q.x()), j = cell_y(q.y());
    waypoint_index_[static_cast<std::size_t>(j) * ix_ + i].push_back(static_cast<int>(w));
  }
  stats_.waypoints = static_cast<int>(waypoints_.size());
}

std::vector<int> CostToGo::boxes_meeting(const Eigen::AlignedBox3d& region) const {
  const int i0 = cell_x(region.min().x());
  const int i1 = cell_x(region.max().x());
  const int j0 = cell_y(region.min().y());
  const int j1 = cell_y(region.max().y());
  std::vector<int> seen;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i)
      for (const auto* index : {&aligned_index_, &turned_index_}) {
        for (int b : (*index)[static_cast<std::size_t>(j) * ix_ + i]) seen.push_back(b);
      }
  std::sort(seen.begin(), seen.end());
  seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
  std::vector<int> out;
  for (int b : seen) {
    if (boxes_[static_cast<std::size_t>(b)].meets(region)) out.push_back(b);
  }
  return out;
}

std::vector<CostToGo::Node> CostToGo::edge_nodes(const Eigen::AlignedBox3d& region,
                                                 double z) const {
  std::vector<Node> out;
  if (z < map_.min().z() || z > map_.max().z()) return out;
  for (int b : boxes_meeting(region)) {
    const TurnedBox& turned = boxes_[static_cast<std::size_t>(b)];
    if (z <= turned.local().min().z() || z >= turned.local().max().z()) continue;
    for (const Eigen::Vector3d& q : corners_at(turned, z)) {
      if (!map_.contains(q)) continue;
      if (const auto c = cost_from(q)) out.push_back({q, *c});
    }
  }
  return out;
}

std::vector<CostToGo::Node> CostToGo::top_edge_nodes(const Eigen::AlignedBox3d& region,
                                                     const Eigen::Vector3d& from) const {
  std::vector<Node> out;
  for (int b : boxes_meeting(region)) {
    const TurnedBox& turned = boxes_[static_cast<std::size_t>(b)];
    const Eigen::AlignedBox3d& box = turned.local();
    const double z = box.max().z() + kCornerOffset;
    if (z > map_.max().z()) continue;
    const Eigen::Vector3d f = turned.to_local(from);
    const double x = std::clamp(f.x(), box.min().x(), box.max().x());
    const double y = std::clamp(f.y(), box.min().y(), box.max().y());
    for (const Eigen::Vector3d& local : {Eigen::Vector3d(x, box.min().y() - kCornerOffset, z),
                                         Eigen::Vector3d(x, box.max().y() + kCornerOffset, z),
                                         Eigen::Vector3d(box.min().x() - kCornerOffset, y, z),
                                         Eigen::Vector3d(box.max().x() + kCornerOffset, y, z)}) {
      const Eigen::Vector3d q = turned.to_world(local);
      if (!map_.contains(q)) continue;
      if (const auto c = cost_from(q)) out.push_back({q, *c});
    }
  }
  return out;
}

std::vector<int> CostToGo::waypoints_in(const Eigen::AlignedBox3d& region) const {
  std::vector<int> out;
  const int i0 = cell_x(region.min().x()), i1 = cell_x(region.max().x());
  const int j0 = cell_y(region.min().y()), j1 = cell_y(region.max().y());
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i)
      for (int w : waypoint_index_[static_cast<std::size_t>(j) * ix_ + i]) {
        if (region.contains(waypoints_[static_cast<std::size_t>(w)].position)) out.push_back(w);
      }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace uavrhc
