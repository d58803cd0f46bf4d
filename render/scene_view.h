#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "render/image.h"
#include "world/enum_names.h"
#include "world/mission.h"
#include "world/obstacle_boxes.h"
#include "world/trajectory.h"
#include "world/world.h"

namespace uavrhc {

class OffscreenContext;

/// Camera views of a scene figure.
enum class View {
  kIso,    ///< perspective 3-D, from the south-west and above
  kTop,    ///< orthographic, East (right) - North (up)
  kFront,  ///< orthographic, East (right) - Altitude (up), looking north
  kSide,   ///< orthographic, North (right) - Altitude (up), looking west
};
inline constexpr EnumName<View> kViewNames[] = {
    {View::kIso, "iso"}, {View::kTop, "top"}, {View::kFront, "front"}, {View::kSide, "side"}};

inline std::string to_string(View view) { return name_of(kViewNames, view); }
/// Parses "iso", "top", "front" or "side". @throws Error naming the value and the choices.
View parse_view(const std::string& name);

using Rgb = std::array<float, 3>;

/// One path of a figure: the trajectory, its legend label and, optionally, its colour (the
/// default is the i-th colour of path_palette()).
struct PathInput {
  Trajectory trajectory;
  std::string label;
  std::optional<Rgb> color;
};

/// What a scene figure shows.
struct RenderRequest {
  const World* world = nullptr;      ///< required: map, buildings
  const Mission* mission = nullptr;  ///< required: start, goal (and the radius)
  std::vector<PathInput> paths;
  View view = View::kIso;
  int width = 1600;
  int height = 1200;
  bool translucent_buildings = false;  ///< paths behind buildings show through
  const ObstacleSet* boxes = nullptr;  ///< when set, the inflated boxes as wireframes
  std::string title;                   ///< empty: no title
  int samples = 4;                     ///< multisampling
};

/// World-to-clip transform of a figure, as the renderer uses it.
struct Camera {
  View view = View::kIso;
  int width = 0;
  int height = 0;
  Eigen::Matrix4d world_to_clip = Eigen::Matrix4d::Identity();
  /// The plot area in pixels (top-left origin): x0, y0, x1, y1. The scene is framed inside it;
  /// title and legend sit above it, axis labels around it.
  std::array<double, 4> plot_rect{};
};

/// The camera that render_scene() uses for this request (framing the map box, the buildings
/// that touch it and the paths). @throws Error as render_scene().
Camera camera_for(const RenderRequest& request);

/// Where a world point lands in the image: pixel coordinates, top-left origin (x to the right,
/// y down); pixel (i, j) covers [i, i+1) x [j, j+1).
Eigen::Vector2d project(const Camera& camera, const Eigen::Vector3d& world);

/// The colours given to paths without their own (a qualitative, colour-blind-safe palette;
/// cycles after its end).
Rgb path_palette(int index);
/// Base colour of buildings (lit: multiplied by a per-face intensity in (0, 1]).
Rgb building_color();
/// Colours of the start disc and goal star.
Rgb start_color();
Rgb goal_color();

/// Positions along a trajectory for drawing: each step's parabola p + v t + a t^2 / 2 sampled
/// at `subdivisions` points, so the drawn path is the flown one.
std::vector<Eigen::Vector3d> path_points(const Trajectory& trajectory, int subdivisions = 8);

/// Renders a scene figure: white background, ground grid, labelled axes in metres, buildings
/// from their meshes (flat-lit), optional box wireframes, paths as thick polylines with start
/// and goal markers, a legend and a title. Text is DejaVu Sans (stb_truetype) when Debian's
/// fonts-dejavu-core is installed, else stb_easy_font. Deterministic: the same request gives
/// the same pixels on a machine (checked across llvmpipe thread counts). @throws Error when `world`
/// or `mission` is null, the size is not positive, or a path is empty.
Image render_scene(const RenderRequest& request);
/// As above, drawing into an existing context of the request's size (reuse saves the context
/// set-up). @throws Error also when the context's size differs from the request's.
Image render_scene(OffscreenContext& context, const RenderRequest& request);

}  // namespace uavrhc
