#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "world/mesh.h"

namespace uavrhc {

/// The work cover_lower_bound() may do (defaults: a few seconds on any mesh).
struct CoverBoundLimits {
  std::size_t points = 20000;      ///< surface points tried (4 times as many generated)
  long long work = 2'000'000'000;  ///< triangle looks (distances and inside tests)
};

/// The result of cover_lower_bound().
struct CoverBound {
  /// No set of axis-aligned boxes whose union contains the solid (with its surface) and whose
  /// every point lies within max_error_m of it has fewer boxes than this.
  int boxes = 0;
  /// The proof: surface points no two of which one such box can hold (size `boxes`).
  std::vector<Eigen::Vector3d> witnesses;
  int candidates = 0;  ///< surface points tried
};

/// A lower bound on the boxes of any cover with the footprint cover's guarantee, for the union
/// of the meshes' solids (each read by the rule analyse_mesh() picks), independent of
/// footprint_cover()'s raster and greedy.
///
/// Method: a box that holds two points p and q holds their bounding box. If some point of that
/// bounding box is farther than max_error_m from the solid, no admissible box holds both: p and
/// q conflict. Surface points that conflict pairwise each need a box of their own, so their
/// number bounds every cover from below. The points are tried from the surface (vertices,
/// points along the edges and on the triangles, max_error_m / 2 apart), in four orders; a point
/// joins the set when it conflicts with every point already in it; the largest set is kept.
///
/// Bounds: p and q at most max_error_m apart never conflict (every point of their bounding box
/// is within |p - q| of p), so only farther pairs are tested. A pair conflicts when one of 27
/// points of its bounding box (corners, edge and face midpoints, centre) is certified farther:
/// outside the solid (inside_solid()) and farther than max_error_m from every triangle (and,
/// under an open surface, from the vertical walls under its edges and the base beneath it),
/// by the exact point-triangle distance. Missing a conflict only lowers the bound, so the
/// result is a bound whatever the sampling misses. Work is bounded (`limits`): at most 4
/// `points` surface points are generated (the first edges and triangles) and `points` tried
/// per call (evenly thinned, the edges' walks kept first), and the search looks at most `work`
/// times at a triangle; a search cut short keeps the points found so far, a weaker bound.
/// @pre max_error_m > 0.
CoverBound cover_lower_bound(const std::vector<const TriangleMesh*>& meshes, double max_error_m,
                             const CoverBoundLimits& limits = {});

}  // namespace uavrhc
