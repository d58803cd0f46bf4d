#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace uavrhc {

/// The weld of the import and the component split: only vertices at exactly the same position
/// are one vertex (-0 and +0 are one). A mesh keeps every coordinate as the file gave it, so the
/// boxes of a building never move by a weld.
inline constexpr double kExactWeld = 0.0;
/// The weld of the topology (solidity.h: the solid rule, and the defects counted): positions
/// that round to the same point of a 1 mm lattice are one vertex, so edges match across the
/// sub-millimetre cracks of grouped parts (Den Haag: 545 such vertices). Two positions a
/// micrometre apart on either side of a lattice midpoint stay two: the weld is a rounding, not
/// a distance test (what makes it transitive and one pass).
inline constexpr double kTopologyWeldM = 1e-3;

/// Vertices welded by position, one at a time: add() gives each vertex the id of the first one
/// added at its position, ids counting from 0 in order of first appearance.
///
/// One weld with two documented lattices (kExactWeld, kTopologyWeldM): the topology needs the
/// millimetre, and welding the import's vertices to it would move boxes and verdicts.
class VertexWeld {
 public:
  /// `lattice_m` 0: exact positions; > 0: positions that round to the same multiple of it.
  explicit VertexWeld(double lattice_m = kExactWeld) : lattice_m_(lattice_m) {}

  /// The id of p's position, and whether it is new (the first vertex there).
  int add(const Eigen::Vector3d& p, bool* fresh = nullptr);
  /// Positions seen so far.
  std::size_t size() const { return ids_.size(); }
  void reserve(std::size_t n) { ids_.reserve(n); }

 private:
  using Key = std::array<std::int64_t, 3>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };
  Key key_of(const Eigen::Vector3d& p) const;

  double lattice_m_;
  std::unordered_map<Key, int, KeyHash> ids_;
};

/// The weld's id of every vertex of the list (VertexWeld over them in order); `duplicates`, when
/// given, is set to the number of vertices that are not the first at their position.
std::vector<int> weld_vertices(const std::vector<Eigen::Vector3d>& vertices, double lattice_m,
                               int* duplicates = nullptr);

}  // namespace uavrhc
