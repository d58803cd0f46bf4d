#pragma once

#include <vector>

#include "world/mesh.h"
#include "world/world.h"

namespace uavrhc {

/// Reads one mesh entry with assimp into buildings (ENU metres), applying node transforms,
/// units, up axis, origin, placement, filters and the split mode. Point and line primitives
/// and zero-area triangles are skipped and counted in `stats`.
/// @throws Error naming the path when the file is missing or assimp cannot read it, or when a
///         regex is malformed.
std::vector<Building> import_mesh(const MeshSource& source, ImportStats* stats);

}  // namespace uavrhc
