#include "world/solidity.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "world/internal/vertical_ray.h"
#include "world/vertex_weld.h"

namespace uavrhc {

SolidRule least_strict(SolidRule a, SolidRule b) {
  if (a == SolidRule::kUnderSurface || b == SolidRule::kUnderSurface) {
    return SolidRule::kUnderSurface;
  }
  if (a == SolidRule::kParity || b == SolidRule::kParity) return SolidRule::kParity;
  return SolidRule::kWinding;
}

MeshDefects& MeshDefects::operator+=(const MeshDefects& other) {
  duplicate_vertices += other.duplicate_vertices;
  collapsed_triangles += other.collapsed_triangles;
  boundary_edges += other.boundary_edges;
  nonmanifold_edges += other.nonmanifold_edges;
  inconsistent_edges += other.inconsistent_edges;
  return *this;
}

MeshDefects analyse_mesh(const TriangleMesh& mesh, SolidRule* rule) {
  MeshDefects d;
  const std::vector<int> canon =
      weld_vertices(mesh.vertices, kTopologyWeldM, &d.duplicate_vertices);
  struct EdgeUse {
    int count = 0;
    int net = 0;  // uses low -> high minus uses high -> low
  };
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(mesh.triangles.size() * 2);
  for (const auto& t : mesh.triangles) {
    const int v[3] = {canon[static_cast<std::size_t>(t[0])], canon[static_cast<std::size_t>(t[1])],
                      canon[static_cast<std::size_t>(t[2])]};
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
      ++d.collapsed_triangles;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const int a = v[k];
      const int b = v[(k + 1) % 3];
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) |
                                static_cast<std::uint32_t>(std::max(a, b));
      EdgeUse& e = edges[key];
      ++e.count;
      e.net += a < b ? 1 : -1;
    }
  }
  bool balanced = true;
  bool even = true;
  for (const auto& [key, e] : edges) {
    if (e.count == 1) ++d.boundary_edges;
    if (e.count >= 3) ++d.nonmanifold_edges;
    if (e.count == 2 && e.net != 0) ++d.inconsistent_edges;
    if (e.net != 0) balanced = false;
    if (e.count % 2 != 0) even = false;
  }
  if (rule != nullptr) {
    *rule = balanced ? SolidRule::kWinding : even ? SolidRule::kParity : SolidRule::kUnderSurface;
  }
  return d;
}

bool inside_solid(const TriangleMesh& mesh, SolidRule rule, const Eigen::Vector3d& p) {
  std::vector<internal::Crossing> crossings;
  std::vector<internal::Interval> solid;
  const double base = rule == SolidRule::kUnderSurface ? mesh.bounds().min().z() : 0.0;
  return internal::inside_along_ray(mesh, rule, base, p, nullptr, &crossings, &solid);
}

TriangleMesh solid_boundary(const TriangleMesh& mesh, SolidRule rule) {
  if (rule != SolidRule::kUnderSurface || mesh.empty()) return mesh;
  const double base = mesh.bounds().min().z();
  TriangleMesh out;
  out.vertices = mesh.vertices;
  out.triangles.reserve(mesh.triangles.size() * 8);
  // Each vertex's shadow on the base, after the vertices.
  const int n = static_cast<int>(mesh.vertices.size());
  out.vertices.reserve(2 * mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) out.vertices.emplace_back(v.x(), v.y(), base);
  const auto add = [&](int a, int b, int c) {
    const Eigen::Vector3d& pa = out.vertices[static_cast<std::size_t>(a)];
    const Eigen::Vector3d& pb = out.vertices[static_cast<std::size_t>(b)];
    const Eigen::Vector3d& pc = out.vertices[static_cast<std::size_t>(c)];
    if ((pb - pa).cross(pc - pa).squaredNorm() > 0.0) out.triangles.push_back({a, b, c});
  };
  for (const auto& t : mesh.triangles) {
    out.triangles.push_back(t);
    for (int k = 0; k < 3; ++k) {  // the wall under each edge
      const int p = t[static_cast<std::size_t>(k)];
      const int q = t[static_cast<std::size_t>((k + 1) % 3)];
      add(p, q, n + q);
      add(p, n + q, n + p);
    }
    add(n + t[0], n + t[1], n + t[2]);  // the shadow on the base
  }
  return out;
}

namespace internal {

void solid_intervals(std::vector<Crossing>* crossings, SolidRule rule, double base,
                     std::vector<Interval>* out) {
  out->clear();
  if (crossings->empty()) return;
  std::sort(crossings->begin(), crossings->end(),
            [](const Crossing& a, const Crossing& b) { return a.z > b.z; });  // top down
  if (rule == SolidRule::kUnderSurface) {
    const double top = crossings->front().z;
    out->emplace_back(std::min(base, top), top);
    return;
  }
  int w = 0;  // winding number (or count) of the space above the current crossing
  for (std::size_t i = 0; i < crossings->size(); ++i) {
    w += rule == SolidRule::kWinding ? (*crossings)[i].sign : 1;
    const bool inside = rule == SolidRule::kWinding ? w != 0 : (w % 2) != 0;
    if (inside && i + 1 < crossings->size()) {
      out->emplace_back((*crossings)[i + 1].z, (*crossings)[i].z);
    }
  }
}

bool inside_along_ray(const TriangleMesh& mesh, SolidRule rule, double base,
                      const Eigen::Vector3d& p, const std::vector<std::uint32_t>* subset,
                      std::vector<Crossing>* crossings, std::vector<Interval>* solid) {
  crossings->clear();
  const std::size_t count = subset != nullptr ? subset->size() : mesh.triangles.size();
  for (std::size_t k = 0; k < count; ++k) {
    const auto& t = mesh.triangles[subset != nullptr ? (*subset)[k] : k];
    Projected pt;
    if (!make_projected(mesh.vertices[static_cast<std::size_t>(t[0])],
                        mesh.vertices[static_cast<std::size_t>(t[1])],
                        mesh.vertices[static_cast<std::size_t>(t[2])], &pt)) {
      continue;
    }
    double z = 0;
    if (vertical_hit(pt, p.x(), p.y(), &z)) crossings->push_back({z, pt.sign});
  }
  solid_intervals(crossings, rule, base, solid);
  for (const auto& [lo, hi] : *solid) {
    if (p.z() >= lo && p.z() <= hi) return true;
  }
  return false;
}

}  // namespace internal
}  // namespace uavrhc
