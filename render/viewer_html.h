#pragma once

#include <cstddef>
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

/// The viewer's size caps (README "Hardening"): the file grows by about 100 bytes a triangle
/// (positions, indices and feature edges, base64) and 107 bytes a path sample (10 float64,
/// base64), so at the caps it stays under about 48 MB, which a browser still opens. A run's
/// and a comparison's paths stay under the sample cap by the scene's own limits (at most
/// 10,001 samples a path, 24 paths).
inline constexpr std::size_t kViewerMaxTriangles = 200000;    ///< buildings and terrain
inline constexpr std::size_t kViewerMaxPathSamples = 250000;  ///< over every path
inline constexpr std::size_t kViewerMaxPaths = 100;

/// What viewer_html() refuses, checked without building the page (so that a program can check
/// before it plans): null world or mission, a bad quantum, an empty map, a path without
/// samples or with a bad dt, and the caps above.
/// @throws Error naming the request's field, the count and the cap.
void check_viewer_request(const ViewerRequest& request);

/// Writes the viewer as one self-contained HTML page: three.js r111 and OrbitControls inlined,
/// the geometry embedded as base64 binary (positions on a `quantum_m` grid, as int32), the
/// trajectories as float64 samples (exact). It requests nothing and runs from disk. The page
/// has orbit/pan/zoom, iso/top/front/side views, a follow-vehicle camera, toggles for
/// buildings' translucency, boxes, terrain and each path (legend), and a time slider with
/// play/pause/speed moving a marker per path along p_k + v_k t + a_k t^2 / 2.
/// Deterministic: the same request gives the same bytes. A layer wider than int32 quanta
/// (2,147 km at 1 mm) is embedded on a coarser grid (the quantum doubled until it fits), so a
/// stray vertex far from the map never stops the page. Every `<`, `>` and `&` of the embedded
/// JSON is written as a \u escape, so no name (a title, a label, a scene's name) can end or
/// comment out its script element.
/// @throws Error as check_viewer_request().
std::string viewer_html(const ViewerRequest& request);

/// viewer_html() written atomically to `file`. @throws Error as viewer_html(), or naming the
/// file when it cannot be written.
void write_viewer_html(const std::filesystem::path& file, const ViewerRequest& request);

}  // namespace uavrhc
