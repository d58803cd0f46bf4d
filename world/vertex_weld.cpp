#include "world/vertex_weld.h"

#include <cmath>
#include <cstring>

namespace uavrhc {

std::size_t VertexWeld::KeyHash::operator()(const Key& k) const {
  std::size_t h = 1469598103934665603ull;  // FNV-1a over the three words
  for (const std::int64_t v : k) h = (h ^ static_cast<std::size_t>(v)) * 1099511628211ull;
  return h;
}

VertexWeld::Key VertexWeld::key_of(const Eigen::Vector3d& p) const {
  Key key{};
  for (int i = 0; i < 3; ++i) {
    if (lattice_m_ > 0.0) {
      key[static_cast<std::size_t>(i)] = std::llround(p[i] / lattice_m_);
    } else {
      const double v = p[i] == 0.0 ? 0.0 : p[i];  // -0 == +0
      std::memcpy(&key[static_cast<std::size_t>(i)], &v, sizeof v);
    }
  }
  return key;
}

int VertexWeld::add(const Eigen::Vector3d& p, bool* fresh) {
  const auto [it, inserted] = ids_.emplace(key_of(p), static_cast<int>(ids_.size()));
  if (fresh != nullptr) *fresh = inserted;
  return it->second;
}

std::vector<int> weld_vertices(const std::vector<Eigen::Vector3d>& vertices, double lattice_m,
                               int* duplicates) {
  VertexWeld weld(lattice_m);
  weld.reserve(vertices.size());
  std::vector<int> ids(vertices.size());
  int repeated = 0;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    bool fresh = false;
    ids[i] = weld.add(vertices[i], &fresh);
    if (!fresh) ++repeated;
  }
  if (duplicates != nullptr) *duplicates = repeated;
  return ids;
}

}  // namespace uavrhc
