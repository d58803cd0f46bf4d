#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "render/scene_view.h"
#include "world/mesh.h"
#include "world/mission.h"
#include "world/obstacle_boxes.h"
#include "world/world.h"

namespace uavrhc {

/// What an interactive viewer file shows.
struct ViewerRequest {
  const World* world = nullptr;      ///< required: map, buildings
  const Mission* mission = nullptr;  ///< required: start, goal (and the radius)
  /// The paths (colours default to path_palette(i), as in the PNG figures); each gets a marker
  /// that the time slider moves along its flown parabola.
  std::vector<PathInput> paths;
  const ObstacleSet* boxes = nullptr;  ///< when set, the inflated boxes (a toggle, off at start)
  /// A terrain layer drawn apart from the buildings (a toggle, on at start when not empty).
  std::vector<TriangleMesh> terrain;
  std::string title;                  ///< empty: the scene name
  bool translucent_buildings = true;  ///< initial state of the "translucent" toggle
  /// Grid step of the embedded vertex positions, m (1 mm: Den Haag's millimetre data is exact).
  double quantum_m = 0.001;
};

/// Writes the viewer as one self-contained HTML page: three.js r111 and OrbitControls inlined,
/// the geometry embedded as base64 binary (positions on a `quantum_m` grid, as int32), the
/// trajectories as float64 samples (exact). It requests nothing and runs from disk. The page
/// has orbit/pan/zoom, iso/top/front/side views, a follow-vehicle camera, toggles for
/// buildings' translucency, boxes, terrain and each path (legend), and a time slider with
/// play/pause/speed moving a marker per path along p_k + v_k t + a_k t^2 / 2.
/// Deterministic: the same request gives the same bytes.
/// @throws Error when `world` or `mission` is null, a path has no samples or its dt is not
/// positive, or
///         `quantum_m` is not positive and finite.
std::string viewer_html(const ViewerRequest& request);

/// viewer_html() written atomically to `file`. @throws Error as viewer_html(), or naming the
/// file when it cannot be written.
void write_viewer_html(const std::filesystem::path& file, const ViewerRequest& request);

}  // namespace uavrhc
