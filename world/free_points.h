#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "world/turned_box.h"

namespace uavrhc {

/// How free_pairs() draws start/goal pairs (a sweep spec's `pairs` object).
struct FreePairOptions {
  int count = 1;                    ///< pairs to draw
  std::uint64_t seed = 1;           ///< the generator's seed: same seed, same pairs
  double altitude = 0.0;            ///< z of every point, m (inside the map's z range)
  double min_distance = 0.5;        ///< fraction of the map's horizontal (x-y) diagonal, in [0, 1)
  int max_draws_per_pair = 100000;  ///< draws before giving up on one pair
};

/// A start and a goal position.
struct PointPair {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
};

/// Draws `count` start/goal pairs at `altitude`, each point inside `map` and strictly outside
/// every box of `obstacles` (pass the planner's inflated boxes), the two at least
/// `min_distance` times the map's x-y diagonal apart (both points share one altitude, so the
/// horizontal diagonal is the largest distance a pair can have). Deterministic on every
/// platform: a SplitMix64 stream seeded with `seed`, mapped to coordinates with exact integer
/// arithmetic; pairs are drawn in sequence, so the first k pairs do not depend on `count`.
/// @throws Error when an option is out of range, the altitude is outside the map, or a pair
///         cannot be drawn within `max_draws_per_pair` draws (too little free space).
std::vector<PointPair> free_pairs(const Eigen::AlignedBox3d& map,
                                  const std::vector<Eigen::AlignedBox3d>& obstacles,
                                  const FreePairOptions& options);
/// The same for turned boxes.
std::vector<PointPair> free_pairs(const Eigen::AlignedBox3d& map,
                                  const std::vector<TurnedBox>& obstacles,
                                  const FreePairOptions& options);

}  // namespace uavrhc
