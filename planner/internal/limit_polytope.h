#pragma once

#include <Eigen/Core>
#include <vector>

namespace uavrhc {

/// The `poly` limit: {x : n_j . x <= scale * r for all j}, inscribed in the 2-norm ball of
/// radius r. The unit normals lie on a latitude/longitude grid with angular spacing
/// 2*pi/facets: `facets` azimuths on every latitude that is a multiple of the spacing strictly
/// between the poles, plus both poles (facets = 8: 3 rings of 8 and 2 poles, 26 normals).
/// A grid cell's corner is farther from its normals than half the spacing, so cos(pi/facets)
/// would not make it inscribed: `scale` is 1 / (the largest vertex norm of {n_j . x <= 1}),
/// computed by enumerating the vertices, so every vertex lies on the ball.
struct LimitPolytope {
  std::vector<Eigen::Vector3d> normals;
  double scale = 1.0;
};

/// @pre facets >= 4. Cached per facet count (thread-safe). @throws Error when facets < 4.
const LimitPolytope& limit_polytope(int facets);

}  // namespace uavrhc
