#pragma once

#include <Eigen/Core>

#include "world/mesh.h"

namespace uavrhc {

/// How a building's solid is read from its triangles (chosen by analyse_mesh()). The footprint
/// cover, the covers' lower bound and collision verification all read a solid by this rule.
enum class SolidRule {
  /// Every edge is used as often in one direction as in the other (a closed, consistently
  /// wound surface, non-manifold edges allowed): inside where the winding number is not 0, so
  /// overlapping closed parts form their union.
  kWinding,
  /// Every edge has an even number of triangles but some are wound inconsistently: inside where
  /// a vertical ray crosses the surface an odd number of times.
  kParity,
  /// An open surface (some edge with an odd number of triangles): the volume under its
  /// triangles down to the building's lowest point (its base).
  kUnderSurface,
};

/// The least strict of two rules (open, then parity, then winding): the rule of a group.
SolidRule least_strict(SolidRule a, SolidRule b);

/// Defects of a building's surface as it came. The import already welds vertices at exactly
/// the same position; for the topology, vertices that round to the same point of a millimetre
/// lattice are one vertex too (kTopologyWeldM, world/vertex_weld.h). None stops the cover:
/// together they select a SolidRule (see there).
struct MeshDefects {
  int duplicate_vertices = 0;   ///< vertices on the millimetre of an earlier one (welded here)
  int collapsed_triangles = 0;  ///< triangles with two corners welded together (skipped)
  int boundary_edges = 0;       ///< edges of exactly one triangle: an open surface
  int nonmanifold_edges = 0;    ///< edges of three or more triangles
  int inconsistent_edges = 0;   ///< edges whose two triangles traverse them the same way
  /// Adds another building's counts.
  MeshDefects& operator+=(const MeshDefects& other);
};

/// Welds the mesh's vertices to the millimetre, counts its defects and picks the solid rule.
MeshDefects analyse_mesh(const TriangleMesh& mesh, SolidRule* rule);

/// Whether point `p` lies in the solid of `mesh` under `rule`, by the vertical ray through p
/// (the solid's intervals along the ray are closed); the kUnderSurface base is the mesh's
/// lowest point. Costs one look at every triangle.
bool inside_solid(const TriangleMesh& mesh, SolidRule rule, const Eigen::Vector3d& p);

/// The surface that bounds the solid of `mesh` under `rule`: the mesh itself for kWinding
/// and kParity; for kUnderSurface, every triangle with the walls under its edges down to the
/// base and its shadow on the base (zero-area walls and shadows left out). The solid under an
/// open surface is the union of these prisms (a vertical ray meets it from its highest
/// crossing down to the base), so a sphere meets the solid exactly when it touches one of
/// these triangles or its centre lies inside (inside_solid()). The triangles of adjacent
/// prisms' shared walls lie inside the solid, where touching them is a contact anyway.
TriangleMesh solid_boundary(const TriangleMesh& mesh, SolidRule rule);

}  // namespace uavrhc
