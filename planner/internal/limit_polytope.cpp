#include "planner/internal/limit_polytope.h"

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <mutex>
#include <string>

#include "world/error.h"

namespace uavrhc {

namespace {

LimitPolytope make_polytope(int facets) {
  LimitPolytope poly;
  const double step = 2.0 * M_PI / facets;
  poly.normals.emplace_back(0.0, 0.0, 1.0);
  poly.normals.emplace_back(0.0, 0.0, -1.0);
  for (int ring = -facets; ring <= facets; ++ring) {
    const double latitude = ring * step;
    if (std::abs(latitude) >= M_PI / 2 - 1e-9) continue;
    for (int m = 0; m < facets; ++m) {
      const double azimuth = m * step;
      poly.normals.emplace_back(std::cos(latitude) * std::cos(azimuth),
                                std::cos(latitude) * std::sin(azimuth), std::sin(latitude));
    }
  }
  // Largest vertex norm of {n . x <= 1}: every vertex is the solution of three active facets.
  const auto& n = poly.normals;
  const std::size_t count = n.size();
  double largest = 1.0;
  for (std::size_t a = 0; a < count; ++a) {
    for (std::size_t b = a + 1; b < count; ++b) {
      for (std::size_t c = b + 1; c < count; ++c) {
        Eigen::Matrix3d m;
        m.row(0) = n[a];
        m.row(1) = n[b];
        m.row(2) = n[c];
        if (std::abs(m.determinant()) < 1e-9) continue;
        const Eigen::Vector3d x = m.lu().solve(Eigen::Vector3d::Ones());
        bool inside = true;
        for (const auto& normal : n) {
          if (normal.dot(x) > 1.0 + 1e-9) {
            inside = false;
            break;
          }
        }
        if (inside) largest = std::max(largest, x.norm());
      }
    }
  }
  poly.scale = 1.0 / largest;
  return poly;
}

}  // namespace

const LimitPolytope& limit_polytope(int facets) {
  if (facets < 4) {
    throw Error("vehicle.poly_facets: expected an integer >= 4, got " + std::to_string(facets));
  }
  static std::mutex mutex;
  static std::map<int, LimitPolytope> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(facets);
  if (it == cache.end()) it = cache.emplace(facets, make_polytope(facets)).first;
  return it->second;
}

}  // namespace uavrhc
