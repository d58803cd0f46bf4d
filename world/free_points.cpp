#include "world/free_points.h"

#include <fmt/format.h>

#include <cmath>
#include <optional>

#include "world/error.h"

namespace uavrhc {
namespace {

// SplitMix64 (Steele, Lea, Flood 2014): fully specified, so the pairs are the same with every
// standard library (std::uniform_real_distribution is not).
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1): the top 53 bits.
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

bool free_at(const Eigen::Vector3d& p, const std::vector<TurnedBox>& obstacles) {
  for (const TurnedBox& b : obstacles) {
    // Strictly outside: a point on a face is inside the closed box.
    if (b.contains(p)) return false;
  }
  return true;
}

}  // namespace

std::vector<PointPair> free_pairs(const Eigen::AlignedBox3d& map,
                                  const std::vector<Eigen::AlignedBox3d>& obstacles,
                                  const FreePairOptions& options) {
  return free_pairs(map, std::vector<TurnedBox>(obstacles.begin(), obstacles.end()), options);
}

std::vector<PointPair> free_pairs(const Eigen::AlignedBox3d& map,
                                  const std::vector<TurnedBox>& obstacles,
                                  const FreePairOptions& options) {
  if (options.count < 0) throw Error("free_pairs: count must be >= 0");
  if (!(options.min_distance >= 0 && options.min_distance < 1)) {
    throw Error(
        fmt::format("free_pairs: min_distance must be in [0, 1), got {}", options.min_distance));
  }
  if (map.isEmpty()) throw Error("free_pairs: the map is empty");
  if (!(options.altitude >= map.min().z() && options.altitude <= map.max().z())) {
    throw Error(fmt::format("free_pairs: altitude {} m is outside the map's z range [{}, {}]",
                            options.altitude, map.min().z(), map.max().z()));
  }
  const Eigen::Vector2d extent = map.sizes().head<2>();
  const double min_gap = options.min_distance * extent.norm();
  SplitMix64 rng(options.seed);
  const auto draw = [&]() {
    Eigen::Vector3d p;
    p.x() = map.min().x() + rng.unit() * extent.x();
    p.y() = map.min().y() + rng.unit() * extent.y();
    p.z() = options.altitude;
    return p;
  };
  const auto draw_free = [&](int* budget) -> std::optional<Eigen::Vector3d> {
    while (*budget > 0) {
      --*budget;
      const Eigen::Vector3d p = draw();
      if (free_at(p, obstacles)) return p;
    }
    return std::nullopt;
  };
  std::vector<PointPair> pairs;
  for (int i = 0; i < options.count; ++i) {
    int budget = options.max_draws_per_pair;
    bool found = false;
    while (budget > 0 && !found) {
      const auto a = draw_free(&budget);
      const auto b = a ? draw_free(&budget) : std::nullopt;
      if (a && b && (*a - *b).norm() >= min_gap) {
        pairs.push_back({*a, *b});
        found = true;
      }
    }
    if (!found) {
      throw Error(fmt::format(
          "could not draw start/goal pair {} at z = {} m within {} draws: the free space at that "
          "altitude is too small, or min_distance {} (x {:.1f} m) too large",
          i, options.altitude, options.max_draws_per_pair, options.min_distance, extent.norm()));
    }
  }
  return pairs;
}

}  // namespace uavrhc
