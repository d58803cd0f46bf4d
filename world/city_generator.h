#pragma once

#include <cstdint>

#include "world/scene.h"

namespace uavrhc {

/// Parameters of a generated city: box buildings on a jittered grid, seeded.
struct CityOptions {
  std::uint32_t seed = 1;
  int buildings = 50;
  double size_x = 400.0;   ///< map East extent, m
  double size_y = 400.0;   ///< map North extent, m
  double ceiling = 60.0;   ///< map height, m
  double min_height = 10.0;
  double max_height = 55.0;
  double street = 12.0;    ///< minimum free gap between neighbouring buildings, m
};

/// A reproducible city scene: `buildings` boxes on a jittered grid (same seed, same city), the
/// start at the south-west corner on the ground, the goal at the north-east corner at 20 m,
/// both at rest, paper defaults for the vehicle and planner. Cells next to start and goal are
/// kept free so both are valid.
Scene generate_city(const CityOptions& options);

}  // namespace uavrhc
