#pragma once

#include <cstdint>

#include "planner/scene.h"

namespace uavrhc {

/// Parameters of a generated city: box buildings on a jittered grid, seeded.
struct CityOptions {
  std::uint32_t seed = 1;
  int buildings = 50;
  double size_x = 400.0;  ///< map East extent, m
  double size_y = 400.0;  ///< map North extent, m
  double ceiling = 60.0;  ///< map height, m
  double min_height = 10.0;
  double max_height = 55.0;
  double street = 12.0;  ///< minimum free gap between neighbouring buildings, m
};

/// A reproducible city scene: `buildings` boxes on a jittered grid (same seed, same city), the
/// start at the south-west corner on the ground, the goal at the north-east corner at 20 m,
/// both at rest, the paper's settings for the vehicle and planner (`preset` "paper"). Cells next to
/// start and goal are kept free so both are valid.
Scene generate_city(const CityOptions& options);

/// Parameters of a generated street-grid city (issue 10): blocks on a regular grid with streets
/// between them, most buildings above the ceiling so that the vehicle flies the streets, some
/// low enough to fly over, and some street segments walled off so that routes are long.
struct StreetCityOptions {
  std::uint32_t seed = 1;
  int blocks_x = 6;
  int blocks_y = 6;
  double block = 36.0;            ///< block side, m
  double street = 10.0;           ///< street width, m (far narrower than a horizon's reach)
  double ceiling = 10.0;          ///< map height, m
  double low_fraction = 0.15;     ///< blocks whose building stays below the ceiling
  double closed_fraction = 0.25;  ///< street segments walled off (the network stays connected)
};

/// A reproducible street-grid city: the start at the south-west intersection, the goal at the
/// north-east one, both at half the ceiling and at rest; every planner setting at its default
/// (the `auto` preset chooses them, as for a scene file that gives only map, buildings, start
/// and goal).
/// Same seed, same city (raw mt19937 draws).
Scene generate_street_city(const StreetCityOptions& options);

}  // namespace uavrhc
