#include "render/scene_view.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "render/internal/axes.h"
#include "render/internal/canvas.h"
#include "render/offscreen_context.h"
#include "world/error.h"
#include "world/parabola.h"

namespace uavrhc {

using render_detail::Canvas;
using render_detail::DrawState;
using render_detail::grey;
using render_detail::HAlign;
using render_detail::rgba;
using render_detail::Rgba;
using render_detail::VAlign;

View parse_view(const std::string& name) {
  if (const auto view = value_named(kViewNames, name)) return *view;
  std::string names;
  for (const auto& [v, n] : kViewNames) names += (names.empty() ? "" : ", ") + std::string(n);
  throw Error(fmt::format("view \"{}\": expected one of {}", name, names));
}

Rgb path_palette(int index) {
  // Okabe & Ito's colour-blind-safe set (without its yellow, weak on white), then dark
  // extras, so that a full `compare` (up to 12 strategies) never repeats a colour.
  static constexpr Rgb kColors[] = {
      {0.000f, 0.447f, 0.698f},  // blue
      {0.835f, 0.369f, 0.000f},  // vermillion
      {0.000f, 0.620f, 0.451f},  // bluish green
      {0.800f, 0.475f, 0.655f},  // reddish purple
      {0.902f, 0.624f, 0.000f},  // orange
      {0.337f, 0.706f, 0.914f},  // sky blue
      {0.150f, 0.150f, 0.150f},  // near black
      {0.550f, 0.340f, 0.160f},  // brown
      {0.580f, 0.404f, 0.741f},  // purple
      {0.090f, 0.500f, 0.560f},  // teal
      {0.560f, 0.560f, 0.100f},  // olive
      {0.500f, 0.500f, 0.500f},  // grey
  };
  constexpr int n = static_cast<int>(sizeof(kColors) / sizeof(kColors[0]));
  return kColors[((index % n) + n) % n];
}

Rgb building_color() { return {0.74f, 0.78f, 0.85f}; }
Rgb start_color() { return {0.10f, 0.70f, 0.20f}; }
Rgb goal_color() { return {0.86f, 0.10f, 0.12f}; }

std::vector<Eigen::Vector3d> path_points(const Trajectory& trajectory, int subdivisions) {
  std::vector<Eigen::Vector3d> points;
  const auto& s = trajectory.samples;
  if (s.empty()) return points;
  subdivisions = std::max(1, subdivisions);
  points.reserve((s.size() - 1) * subdivisions + 1);
  for (std::size_t k = 0; k + 1 < s.size(); ++k) {
    for (int j = 0; j < subdivisions; ++j) {
      const double tau = trajectory.dt * j / subdivisions;
      points.push_back(parabola_position(s[k].position, s[k].velocity, s[k].acceleration, tau));
    }
  }
  points.push_back(s.back().position);
  return points;
}

namespace {

constexpr double kPi = 3.14159265358979323846;

// Text and line sizes scale with the image so that figures read alike at any size.
double unit_scale(int width, int height) {
  return std::max(1.0, std::min(width * 0.75, static_cast<double>(height)) / 400.0);
}

void check_request(const RenderRequest& request) {
  if (request.world == nullptr || request.mission == nullptr) {
    throw Error("render request: world or mission is null: expected both");
  };
  if (request.width <= 0 || request.height <= 0) {
    throw Error(fmt::format("render request: size {}x{}: expected positive width and height",
                            request.width, request.height));
  }
  for (std::size_t i = 0; i < request.paths.size(); ++i) {
    if (request.paths[i].trajectory.empty()) {
      throw Error(fmt::format("render request: path {} (\"{}\") has no samples", i,
                              request.paths[i].label));
    }
  }
  if (request.world->map.isEmpty()) {
    throw Error(
        fmt::format("render request: scene \"{}\" has an empty map box", request.world->name));
  }
}

bool touches_map_xy(const Eigen::AlignedBox3d& b, const Eigen::AlignedBox3d& map) {
  return !b.isEmpty() && b.min().x() <= map.max().x() && b.max().x() >= map.min().x() &&
         b.min().y() <= map.max().y() && b.max().y() >= map.min().y();
}

// Buildings drawn: those that touch the map's ground rectangle (a scene over part of a city
// tile shows its own part).
std::vector<int> drawn_buildings(const World& world) {
  std::vector<int> kept;
  for (std::size_t i = 0; i < world.buildings.size(); ++i) {
    if (touches_map_xy(world.buildings[i].mesh.bounds(), world.map)) {
      kept.push_back(static_cast<int>(i));
    }
  }
  return kept;
}

Eigen::AlignedBox3d framed_box(const RenderRequest& request, const std::vector<int>& kept) {
  const World& world = *request.world;
  const Mission& mission = *request.mission;
  Eigen::AlignedBox3d box = world.map;
  for (int i : kept) box.extend(world.buildings[i].mesh.bounds());
  for (const auto& path : request.paths) {
    for (const auto& p : path_points(path.trajectory, 4)) box.extend(p);
  }
  box.extend(mission.start.position);
  box.extend(mission.goal.position);
  return box;
}

struct LegendItem {
  enum Kind { kLine, kStart, kGoal } kind;
  std::string label;
  Rgb color;
};

std::vector<LegendItem> legend_items(const RenderRequest& request) {
  std::vector<LegendItem> items;
  for (std::size_t i = 0; i < request.paths.size(); ++i) {
    const auto& p = request.paths[i];
    items.push_back({LegendItem::kLine, p.label.empty() ? fmt::format("Path {}", i + 1) : p.label,
                     p.color.value_or(path_palette(static_cast<int>(i)))});
  }
  items.push_back({LegendItem::kStart, "Start", start_color()});
  items.push_back({LegendItem::kGoal, "Goal", goal_color()});
  return items;
}

// Rows of legend items that fit in `max_width` pixels; returns item index ranges.
struct LegendLayout {
  std::vector<std::pair<int, int>> rows;
  std::vector<double> row_widths;
  double swatch = 0.0, gap = 0.0, item_gap = 0.0, text_scale = 0.0, row_height = 0.0;
};

LegendLayout layout_legend(const std::vector<LegendItem>& items, double u, double max_width) {
  LegendLayout l;
  l.text_scale = 0.9 * u;
  l.swatch = 9.0 * u;
  l.gap = 2.5 * u;
  l.item_gap = 8.0 * u;
  l.row_height = 12.0 * u;
  int begin = 0;
  double width = 0.0;
  for (int i = 0; i < static_cast<int>(items.size()); ++i) {
    const double w = l.swatch + l.gap + render_detail::text_width(items[i].label, l.text_scale);
    const double added = (i == begin ? 0.0 : l.item_gap) + w;
    if (i > begin && width + added > max_width) {
      l.rows.push_back({begin, i});
      l.row_widths.push_back(width);
      begin = i;
      width = w;
    } else {
      width += added;
    }
  }
  l.rows.push_back({begin, static_cast<int>(items.size())});
  l.row_widths.push_back(width);
  return l;
}

struct Layout {
  double u = 1.0;
  double title_scale = 0.0;
  double title_y = 0.0;
  double legend_y = 0.0;
  LegendLayout legend;
  std::array<double, 4> plot{};  // x0, y0, x1, y1
};

Layout layout_figure(const RenderRequest& request) {
  Layout l;
  const double w = request.width, h = request.height;
  l.u = unit_scale(request.width, request.height);
  const double u = l.u;
  l.title_scale = 1.25 * u;
  double y = 5.0 * u;
  if (!request.title.empty()) {
    l.title_y = y;
    y += render_detail::text_height(l.title_scale) + 6.0 * u;
  }
  l.legend = layout_legend(legend_items(request), u, w - 20.0 * u);
  l.legend_y = y;
  y += l.legend.row_height * l.legend.rows.size() + 2.0 * u;
  if (request.view == View::kIso) {
    l.plot = {4.0 * u, y, w - 4.0 * u, h - 4.0 * u};
  } else {
    // Room for tick labels and the axis label on the left and below.
    const double tick = render_detail::text_width("-0000", 0.85 * u);
    l.plot = {tick + 20.0 * u, y + 2.0 * u, w - 8.0 * u, h - 26.0 * u};
  }
  return l;
}

void check_room(const RenderRequest& request, const Layout& l) {
  if (l.plot[2] - l.plot[0] < 32.0 || l.plot[3] - l.plot[1] < 32.0) {
    throw Error(fmt::format(
        "render request: size {}x{} leaves no room for the plot under the title and legend: "
        "expected a larger image (e.g. 400x300 or more)",
        request.width, request.height));
  }
}

Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& forward,
                        const Eigen::Vector3d& up) {
  const Eigen::Vector3d f = forward.normalized();
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d t = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = t.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -t.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

// Direction the iso camera looks along: from the south-south-west and above.
Eigen::Vector3d iso_forward() { return Eigen::Vector3d(0.55, 1.0, -0.78).normalized(); }

Eigen::Vector3d view_forward(View view) {
  switch (view) {
    case View::kIso:
      return iso_forward();
    case View::kTop:
      return {0, 0, -1};
    case View::kFront:
      return {0, 1, 0};
    case View::kSide:
      return {-1, 0, 0};
  }
  return {0, 0, -1};
}

Camera make_camera(const RenderRequest& request, const Eigen::AlignedBox3d& box,
                   const Layout& layout) {
  Camera cam;
  cam.view = request.view;
  cam.width = request.width;
  cam.height = request.height;
  cam.plot_rect = layout.plot;
  const Eigen::Vector3d center = box.center();
  const double radius = std::max(0.5 * box.diagonal().norm(), 1e-3);
  const Eigen::Vector3d forward = view_forward(request.view);
  const Eigen::Vector3d up =
      request.view == View::kTop ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(0, 0, 1);
  const double aspect = static_cast<double>(request.width) / request.height;
  const double distance = request.view == View::kIso ? 3.6 * radius : 2.0 * radius;
  const Eigen::Vector3d eye = center - forward * distance;
  const double n = distance - 1.05 * radius, f = distance + 1.05 * radius;
  Eigen::Matrix4d proj = Eigen::Matrix4d::Zero();
  if (request.view == View::kIso) {
    const double t = std::tan(0.5 * 40.0 * kPi / 180.0);
    proj(0, 0) = 1.0 / (aspect * t);
    proj(1, 1) = 1.0 / t;
    proj(2, 2) = -(f + n) / (f - n);
    proj(2, 3) = -2.0 * f * n / (f - n);
    proj(3, 2) = -1.0;
  } else {
    proj(0, 0) = 1.0 / (aspect * radius);
    proj(1, 1) = 1.0 / radius;
    proj(2, 2) = -2.0 / (f - n);
    proj(2, 3) = -(f + n) / (f - n);
    proj(3, 3) = 1.0;
  }
  const Eigen::Matrix4d pv = proj * look_at(eye, forward, up);
  // Fit the projected box into the plot area (uniform scale: equal metres per pixel on both
  // screen axes), leaving room for the 3-D axis labels in iso.
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d c = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i));
    const Eigen::Vector4d q = pv * c.homogeneous();
    const double px = (q.x() / q.w() + 1.0) * 0.5 * cam.width;
    const double py = (1.0 - q.y() / q.w()) * 0.5 * cam.height;
    x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
  }
  const double u = layout.u;
  const double inset_x = request.view == View::kIso ? 34.0 * u : 6.0 * u;
  const double inset_top = request.view == View::kIso ? 12.0 * u : 6.0 * u;
  const double inset_bottom = request.view == View::kIso ? 30.0 * u : 6.0 * u;
  double tx0 = layout.plot[0] + inset_x, tx1 = layout.plot[2] - inset_x;
  double ty0 = layout.plot[1] + inset_top, ty1 = layout.plot[3] - inset_bottom;
  // Small images: no room for the label insets, use the whole plot area.
  if (tx1 - tx0 < 16.0) tx0 = layout.plot[0], tx1 = layout.plot[2];
  if (ty1 - ty0 < 16.0) ty0 = layout.plot[1], ty1 = layout.plot[3];
  // Top and iso keep equal metres per pixel on both screen axes; front and side fill the plot
  // (altitude exaggerated), as city scenes are far wider than tall.
  double kx = (tx1 - tx0) / std::max(x1 - x0, 1e-9), ky = (ty1 - ty0) / std::max(y1 - y0, 1e-9);
  if (request.view == View::kIso || request.view == View::kTop) kx = ky = std::min(kx, ky);
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  const double tcx = 0.5 * (tx0 + tx1), tcy = 0.5 * (ty0 + ty1);
  Eigen::Matrix4d fit = Eigen::Matrix4d::Identity();
  fit(0, 0) = kx;
  fit(0, 3) = kx - 2.0 * kx * cx / cam.width + 2.0 * tcx / cam.width - 1.0;
  fit(1, 1) = ky;
  fit(1, 3) = 1.0 - ky + 2.0 * ky * cy / cam.height - 2.0 * tcy / cam.height;
  // Acting on clip coordinates, the fit is x' = k x + t_x w: a post-projective affine map.
  cam.world_to_clip = fit * pv;
  return cam;
}

Eigen::Vector4d clip(const Camera& cam, const Eigen::Vector3d& p) {
  return cam.world_to_clip * p.homogeneous();
}

// ---- Buildings ---------------------------------------------------------------------------

struct Face {
  Eigen::Vector3d a, b, c;
  float intensity;
  double depth;  // for back-to-front sorting
};

struct EdgeKey {
  std::int64_t v[6];
  bool operator==(const EdgeKey& o) const { return std::equal(v, v + 6, o.v); }
};
struct EdgeKeyHash {
  std::size_t operator()(const EdgeKey& k) const {
    std::size_t h = 1469598103934665603ull;
    for (std::int64_t x : k.v) h = (h ^ static_cast<std::size_t>(x)) * 1099511628211ull;
    return h;
  }
};

struct BuildingGeometry {
  std::vector<Face> faces;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> edges;  // feature edges
};

BuildingGeometry building_geometry(const World& world, const std::vector<int>& kept,
                                   const Camera& cam, const Eigen::Vector3d& forward) {
  BuildingGeometry g;
  // Light from above, a little from the south-east: roofs brightest, south walls medium,
  // west walls in shade.
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, -0.6, 1.0).normalized();
  struct EdgeInfo {
    Eigen::Vector3d a, b;
    Eigen::Vector3d normal;
    int count = 0;
    bool feature = false;
  };
  std::unordered_map<EdgeKey, EdgeInfo, EdgeKeyHash> edges;
  auto quantise = [](const Eigen::Vector3d& p, std::int64_t* out) {
    for (int i = 0; i < 3; ++i) out[i] = static_cast<std::int64_t>(std::llround(p[i] * 1e4));
  };
  const double cos_feature = std::cos(25.0 * kPi / 180.0);
  for (int index : kept) {
    const TriangleMesh& mesh = world.buildings[index].mesh;
    for (const auto& tri : mesh.triangles) {
      const Eigen::Vector3d& a = mesh.vertices[tri[0]];
      const Eigen::Vector3d& b = mesh.vertices[tri[1]];
      const Eigen::Vector3d& c = mesh.vertices[tri[2]];
      Eigen::Vector3d n = (b - a).cross(c - a);
      const double area2 = n.norm();
      if (area2 < 1e-12) continue;
      n /= area2;
      // Meshes from the field are not consistently wound: light the side the camera sees.
      if (n.dot(forward) > 0.0) n = -n;
      const float intensity = static_cast<float>(0.47 + 0.53 * std::max(0.0, n.dot(light)));
      const Eigen::Vector4d q = clip(cam, (a + b + c) / 3.0);
      g.faces.push_back({a, b, c, intensity, q.z() / q.w()});
      const Eigen::Vector3d* v[3] = {&a, &b, &c};
      for (int e = 0; e < 3; ++e) {
        const Eigen::Vector3d& p = *v[e];
        const Eigen::Vector3d& r = *v[(e + 1) % 3];
        EdgeKey key;
        std::int64_t kp[3], kr[3];
        quantise(p, kp);
        quantise(r, kr);
        const bool swap = std::lexicographical_compare(kr, kr + 3, kp, kp + 3);
        std::copy(swap ? kr : kp, (swap ? kr : kp) + 3, key.v);
        std::copy(swap ? kp : kr, (swap ? kp : kr) + 3, key.v + 3);
        auto& info = edges[key];
        if (info.count == 0) {
          info.a = p;
          info.b = r;
          info.normal = n;
        } else if (std::abs(info.normal.dot(n)) < cos_feature) {
          info.feature = true;
        }
        ++info.count;
      }
    }
  }
  for (const auto& [key, info] : edges) {
    (void)key;
    if (info.count == 1 || info.count > 2 || info.feature) g.edges.push_back({info.a, info.b});
  }
  // The hash map's order depends on nothing but the inputs, but sort anyway so the draw order
  // is plainly a function of the geometry.
  std::sort(g.edges.begin(), g.edges.end(), [](const auto& x, const auto& y) {
    for (int i = 0; i < 3; ++i) {
      if (x.first[i] != y.first[i]) return x.first[i] < y.first[i];
    }
    for (int i = 0; i < 3; ++i) {
      if (x.second[i] != y.second[i]) return x.second[i] < y.second[i];
    }
    return false;
  });
  return g;
}

// ---- Axes --------------------------------------------------------------------------------

const char* axis_name(int axis) {
  return axis == 0 ? "East [m]" : (axis == 1 ? "North [m]" : "Altitude [m]");
}

// The affine pixel mapping of an orthographic view's two screen axes and their ticks.
struct OrthoAxes {
  int ax = 0, ay = 1;      // world axes to the right and up
  Eigen::Vector3d origin;  // a world point and where it lands
  Eigen::Vector2d o;
  double kx = 1.0, ky = -1.0;  // pixels per metre (ky < 0: up is up)
  render_detail::Ticks xt, yt;

  OrthoAxes(const Camera& cam, const Layout& l, int axis_x, int axis_y,
            const Eigen::AlignedBox3d& map)
      : ax(axis_x), ay(axis_y), origin(map.center()), o(project(cam, origin)) {
    Eigen::Vector3d ex = origin, ey = origin;
    ex[ax] += 1.0;
    ey[ay] += 1.0;
    kx = project(cam, ex).x() - o.x();
    ky = project(cam, ey).y() - o.y();
    const auto& r = l.plot;
    xt = render_detail::nice_ticks(world_x(r[0]), world_x(r[2]), 8);
    yt = render_detail::nice_ticks(world_y(r[3]), world_y(r[1]), 7);
  }
  double world_x(double px) const { return origin[ax] + (px - o.x()) / kx; }
  double world_y(double py) const { return origin[ay] + (py - o.y()) / ky; }
  double pix_x(double wx) const { return o.x() + (wx - origin[ax]) * kx; }
  double pix_y(double wy) const { return o.y() + (wy - origin[ay]) * ky; }
};

void draw_ortho_grid(Canvas& canvas, const Layout& l, const OrthoAxes& a,
                     const Eigen::AlignedBox3d& map) {
  const auto& r = l.plot;
  const double u = l.u;
  const Rgba grid = grey(0.88f);
  for (double v : a.xt.values) canvas.line(a.pix_x(v), r[1], a.pix_x(v), r[3], u / 1.5, grid);
  for (double v : a.yt.values) canvas.line(r[0], a.pix_y(v), r[2], a.pix_y(v), u / 1.5, grid);
  // The map's bounds, dashed grey.
  const double mx0 = a.pix_x(map.min()[a.ax]), mx1 = a.pix_x(map.max()[a.ax]);
  const double my0 = a.pix_y(map.min()[a.ay]), my1 = a.pix_y(map.max()[a.ay]);
  const Rgba map_color = grey(0.55f);
  auto dashed = [&](double x0, double y0, double x1, double y1) {
    const double length = std::hypot(x1 - x0, y1 - y0);
    const double dash = 6.0 * u;
    for (double s = 0.0; s < length; s += 2.0 * dash) {
      const double e = std::min(length, s + dash);
      canvas.line(x0 + (x1 - x0) * s / length, y0 + (y1 - y0) * s / length,
                  x0 + (x1 - x0) * e / length, y0 + (y1 - y0) * e / length, 0.8 * u, map_color);
    }
  };
  dashed(mx0, my0, mx1, my0);
  dashed(mx1, my0, mx1, my1);
  dashed(mx1, my1, mx0, my1);
  dashed(mx0, my1, mx0, my0);
}

void draw_ortho_axes(Canvas& canvas, const Layout& l, const OrthoAxes& a) {
  const auto& r = l.plot;
  const double u = l.u;
  const Rgba ink = grey(0.15f);
  const double lw = 0.7 * u, tick = 3.0 * u, ts = 0.85 * u;
  canvas.line(r[0], r[1], r[2], r[1], lw, ink);
  canvas.line(r[2], r[1], r[2], r[3], lw, ink);
  canvas.line(r[2], r[3], r[0], r[3], lw, ink);
  canvas.line(r[0], r[3], r[0], r[1], lw, ink);
  for (double v : a.xt.values) {
    canvas.line(a.pix_x(v), r[3], a.pix_x(v), r[3] + tick, lw, ink);
    canvas.text(a.xt.label(v), a.pix_x(v), r[3] + tick + 2.0 * u, ts, ink, HAlign::kCenter);
  }
  double widest = 0.0;
  for (double v : a.yt.values) {
    canvas.line(r[0] - tick, a.pix_y(v), r[0], a.pix_y(v), lw, ink);
    canvas.text(a.yt.label(v), r[0] - tick - 2.0 * u, a.pix_y(v), ts, ink, HAlign::kRight,
                VAlign::kMiddle);
    widest = std::max(widest, render_detail::text_width(a.yt.label(v), ts));
  }
  canvas.text(axis_name(a.ax), 0.5 * (r[0] + r[2]),
              r[3] + tick + 6.0 * u + render_detail::text_height(ts), 0.95 * u, ink,
              HAlign::kCenter);
  canvas.text(axis_name(a.ay), r[0] - tick - 5.0 * u - widest, 0.5 * (r[1] + r[3]), 0.95 * u, ink,
              HAlign::kCenter, VAlign::kBottom, true);
}

// Iso: a floor grid, two back walls with grid lines, and tick labels along three box edges
// (East along the front edge, North along the right edge, Altitude up the back-left edge).
void draw_iso_background(Canvas& canvas, const Camera& cam, const Layout& l,
                         const Eigen::AlignedBox3d& box) {
  const double u = l.u;
  const Eigen::Vector3d lo = box.min(), hi = box.max();
  const auto xt = render_detail::nice_ticks(lo.x(), hi.x(), 7);
  const auto yt = render_detail::nice_ticks(lo.y(), hi.y(), 7);
  const auto zt = render_detail::nice_ticks(lo.z(), hi.z(), 5);
  auto seg = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double w, const Rgba& c) {
    canvas.segment(clip(cam, a), clip(cam, b), w, c);
  };
  // Floor and walls: light fills.
  auto quad = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  const Eigen::Vector3d& d, const Rgba& col) {
    canvas.triangle(clip(cam, a), clip(cam, b), clip(cam, c), col);
    canvas.triangle(clip(cam, a), clip(cam, c), clip(cam, d), col);
  };
  quad({lo.x(), lo.y(), lo.z()}, {hi.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), lo.z()},
       {lo.x(), hi.y(), lo.z()}, grey(0.955f));
  quad({lo.x(), hi.y(), lo.z()}, {hi.x(), hi.y(), lo.z()}, {hi.x(), hi.y(), hi.z()},
       {lo.x(), hi.y(), hi.z()}, grey(0.975f));
  quad({hi.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), lo.z()}, {hi.x(), hi.y(), hi.z()},
       {hi.x(), lo.y(), hi.z()}, grey(0.968f));
  const Rgba grid = grey(0.84f);
  const double gw = 0.6 * u;
  for (double x : xt.values) {
    seg({x, lo.y(), lo.z()}, {x, hi.y(), lo.z()}, gw, grid);
    seg({x, hi.y(), lo.z()}, {x, hi.y(), hi.z()}, gw, grid);
  }
  for (double y : yt.values) {
    seg({lo.x(), y, lo.z()}, {hi.x(), y, lo.z()}, gw, grid);
    seg({hi.x(), y, lo.z()}, {hi.x(), y, hi.z()}, gw, grid);
  }
  for (double z : zt.values) {
    seg({lo.x(), hi.y(), z}, {hi.x(), hi.y(), z}, gw, grid);
    seg({hi.x(), lo.y(), z}, {hi.x(), hi.y(), z}, gw, grid);
  }
  const Rgba edge = grey(0.45f);
  const double ew = 0.7 * u;
  seg({lo.x(), lo.y(), lo.z()}, {hi.x(), lo.y(), lo.z()}, ew, edge);
  seg({hi.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), lo.z()}, ew, edge);
  seg({lo.x(), hi.y(), lo.z()}, {lo.x(), hi.y(), hi.z()}, ew, edge);
  seg({lo.x(), lo.y(), lo.z()}, {lo.x(), hi.y(), lo.z()}, ew, edge);
  seg({hi.x(), hi.y(), lo.z()}, {hi.x(), hi.y(), hi.z()}, ew, edge);
  seg({hi.x(), lo.y(), lo.z()}, {hi.x(), lo.y(), hi.z()}, ew, edge);
  seg({lo.x(), hi.y(), hi.z()}, {hi.x(), hi.y(), hi.z()}, ew, edge);
  seg({hi.x(), lo.y(), hi.z()}, {hi.x(), hi.y(), hi.z()}, ew, edge);
}

void draw_iso_labels(Canvas& canvas, const Camera& cam, const Layout& l,
                     const Eigen::AlignedBox3d& box) {
  const double u = l.u, ts = 0.85 * u;
  const Rgba ink = grey(0.15f);
  const Eigen::Vector3d lo = box.min(), hi = box.max();
  // Labels sit beyond the edge, along the screen direction of `outward` (a world direction);
  // ticks are thinned until their labels do not touch.
  auto label_along = [&](int axis, const Eigen::Vector3d& base, const Eigen::Vector3d& outward,
                         const char* name, bool title_at_end) {
    const Eigen::Vector2d p0 = project(cam, base);
    Eigen::Vector2d dir = project(cam, base + outward) - p0;
    dir = dir.norm() > 1e-9 ? dir.normalized() : Eigen::Vector2d(0, 1);
    Eigen::Vector3d end = base;
    end[axis] = hi[axis];
    Eigen::Vector2d along = project(cam, end) - p0;
    const double edge_px = along.norm();
    along = edge_px > 1e-9 ? along / edge_px : Eigen::Vector2d(1, 0);
    const double th = render_detail::text_height(ts);
    render_detail::Ticks ticks;
    for (int target = axis == 2 ? 5 : 7; target >= 1; --target) {
      ticks = render_detail::nice_ticks(lo[axis], hi[axis], target);
      double extent = 0.0;
      for (double v : ticks.values) {
        extent =
            std::max(extent, std::abs(along.x()) * render_detail::text_width(ticks.label(v), ts) +
                                 std::abs(along.y()) * th);
      }
      const double spacing = edge_px * ticks.step / std::max(hi[axis] - lo[axis], 1e-12);
      if (spacing > extent + 4.0 * u) break;
    }
    double reach = 0.0;
    for (double v : ticks.values) {
      Eigen::Vector3d p = base;
      p[axis] = v;
      const Eigen::Vector2d s = project(cam, p);
      canvas.line(s.x(), s.y(), s.x() + dir.x() * 3.0 * u, s.y() + dir.y() * 3.0 * u, 0.7 * u, ink);
      const std::string text = ticks.label(v);
      const double tw = render_detail::text_width(text, ts);
      // Distance from the anchor to the label box's edge along dir, so the box clears the
      // tick whatever the direction.
      const double half = 0.5 * std::abs(dir.x()) * tw + 0.5 * std::abs(dir.y()) * th;
      const double d = 5.0 * u + half;
      canvas.text(text, s.x() + dir.x() * d, s.y() + dir.y() * d, ts, ink, HAlign::kCenter,
                  VAlign::kMiddle);
      reach = std::max(reach, d + half);
    }
    const double ns = 0.95 * u;
    if (title_at_end) {
      const Eigen::Vector2d e = project(cam, end);
      canvas.text(name, e.x(), e.y() - 6.0 * u, ns, ink, HAlign::kCenter, VAlign::kBottom);
      return;
    }
    Eigen::Vector3d mid = base;
    mid[axis] = 0.5 * (lo[axis] + hi[axis]);
    const Eigen::Vector2d m = project(cam, mid);
    const double half = 0.5 * std::abs(dir.x()) * render_detail::text_width(name, ns) +
                        0.5 * std::abs(dir.y()) * render_detail::text_height(ns);
    const double d = reach + 4.0 * u + half;
    canvas.text(name, m.x() + dir.x() * d, m.y() + dir.y() * d, ns, ink, HAlign::kCenter,
                VAlign::kMiddle);
  };
  label_along(0, {lo.x(), lo.y(), lo.z()}, {0, -1, 0}, axis_name(0), false);
  label_along(1, {hi.x(), lo.y(), lo.z()}, {1, 0, 0}, axis_name(1), false);
  label_along(2, {lo.x(), hi.y(), lo.z()}, {-1, 0, 0}, axis_name(2), true);
}

void draw_legend(Canvas& canvas, const RenderRequest& request, const Layout& l) {
  const auto items = legend_items(request);
  const auto& lg = l.legend;
  const Rgba ink = grey(0.15f);
  const double u = l.u;
  for (std::size_t row = 0; row < lg.rows.size(); ++row) {
    double x = 0.5 * (request.width - lg.row_widths[row]);
    const double cy = l.legend_y + row * lg.row_height + 0.5 * lg.row_height;
    for (int i = lg.rows[row].first; i < lg.rows[row].second; ++i) {
      const auto& item = items[i];
      const double sx = x + 0.5 * lg.swatch;
      switch (item.kind) {
        case LegendItem::kLine:
          canvas.line(x, cy, x + lg.swatch, cy, 1.8 * u, rgba(item.color));
          break;
        case LegendItem::kStart:
          canvas.circle(sx, cy, 3.6 * u, ink);
          canvas.circle(sx, cy, 2.9 * u, rgba(item.color));
          break;
        case LegendItem::kGoal:
          canvas.star(sx, cy, 5.4 * u, 2.5 * u, ink);
          canvas.star(sx, cy, 4.4 * u, 1.95 * u, rgba(item.color));
          break;
      }
      x += lg.swatch + lg.gap;
      canvas.text(item.label, x, cy, lg.text_scale, ink, HAlign::kLeft, VAlign::kMiddle);
      x += render_detail::text_width(item.label, lg.text_scale) + lg.item_gap;
    }
  }
}

// ---- render_scene's stages ---------------------------------------------------------------

// What every drawing stage needs: the framing, the layout and the camera.
struct Frame {
  const RenderRequest& request;
  const World& world;
  const Mission& mission;
  std::vector<int> kept;  // buildings drawn
  Eigen::AlignedBox3d box;
  Layout layout;
  Camera cam;
  bool iso = false;
  int ax = 0, ay = 1;  // the screen axes of an orthographic view
  std::optional<std::array<double, 4>> scissor;
};

Frame frame_for(const RenderRequest& request) {
  std::vector<int> kept = drawn_buildings(*request.world);
  const Eigen::AlignedBox3d box = framed_box(request, kept);
  const Layout layout = layout_figure(request);
  check_room(request, layout);
  const Camera cam = make_camera(request, box, layout);
  const bool iso = request.view == View::kIso;
  int ax = 0, ay = 1;
  if (request.view == View::kFront) ay = 2;
  if (request.view == View::kSide) ax = 1, ay = 2;
  std::optional<std::array<double, 4>> scissor;
  if (!iso) scissor = layout.plot;
  return Frame{
      request, *request.world, *request.mission, std::move(kept), box, layout, cam, iso, ax,
      ay,      scissor};
}

// 1. Background: grid (and in iso the floor and back walls), under everything.
void draw_background(Canvas& canvas, const Frame& f) {
  if (f.iso) {
    draw_iso_background(canvas, f.cam, f.layout, f.box);
  } else {
    draw_ortho_grid(canvas, f.layout, OrthoAxes(f.cam, f.layout, f.ax, f.ay, f.world.map),
                    f.world.map);
  }
  canvas.flush({false, false, true, false, f.scissor});
}

Rgba face_color(const Face& face, float alpha) {
  const Rgb base = building_color();
  return Rgba{base[0] * face.intensity, base[1] * face.intensity, base[2] * face.intensity, alpha};
}

void draw_building_edges(Canvas& canvas, const Frame& f, const BuildingGeometry& geometry) {
  const Rgba edge_color{0.30f, 0.33f, 0.38f, f.request.translucent_buildings ? 0.3f : 0.9f};
  const double edge_width = 0.45 * f.layout.u;
  for (const auto& [a, b] : geometry.edges) {
    canvas.segment(clip(f.cam, a), clip(f.cam, b), edge_width, edge_color);
  }
  canvas.flush({true, false, true, false, f.scissor});
}

// 2. Buildings, opaque: faces pushed back so their edges and paths on them win ties.
void draw_opaque_buildings(Canvas& canvas, const Frame& f, const BuildingGeometry& geometry) {
  for (const Face& face : geometry.faces) {
    canvas.triangle(clip(f.cam, face.a), clip(f.cam, face.b), clip(f.cam, face.c),
                    face_color(face, 1.0f));
  }
  canvas.flush({true, true, false, true, f.scissor});
  draw_building_edges(canvas, f, geometry);
}

// 3. Planner boxes as wireframes.
void draw_boxes(Canvas& canvas, const Frame& f) {
  if (f.request.boxes == nullptr) return;
  const Rgba wire{0.35f, 0.35f, 0.42f, 0.85f};
  for (const auto& ob : f.request.boxes->boxes) {
    const auto corners = ob.inflated.corners();  // world frame, Eigen's corner order
    for (int i = 0; i < 8; ++i) {
      for (int axis = 0; axis < 3; ++axis) {
        if (i & (1 << axis)) continue;  // each edge once: from the corner with the bit clear
        const Eigen::Vector3d& c0 = corners[static_cast<std::size_t>(i)];
        const Eigen::Vector3d& c1 = corners[static_cast<std::size_t>(i | (1 << axis))];
        canvas.segment(clip(f.cam, c0), clip(f.cam, c1), 0.5 * f.layout.u, wire);
      }
    }
  }
  canvas.flush({true, false, true, false, f.scissor});
}

double path_width(const Frame& f) { return 1.5 * f.layout.u; }

// 4a. In iso each path casts a faint shadow straight down on the floor, to read its altitude.
void draw_path_shadows(Canvas& canvas, const Frame& f) {
  for (std::size_t i = 0; i < f.request.paths.size(); ++i) {
    const auto& path = f.request.paths[i];
    const Rgb c = path.color.value_or(path_palette(static_cast<int>(i)));
    std::vector<Eigen::Vector4d> points;
    for (Eigen::Vector3d p : path_points(path.trajectory, 8)) {
      p.z() = f.box.min().z();
      points.push_back(clip(f.cam, p));
    }
    // Pre-mixed with the floor's grey rather than blended: the round joins overlap.
    auto mix = [](float v) { return 0.3f * v + 0.7f * 0.955f; };
    canvas.polyline(points, 0.6 * path_width(f), {mix(c[0]), mix(c[1]), mix(c[2]), 1.0f});
  }
  canvas.flush({true, false, false, false, f.scissor});
}

// 4b. Paths: thick ribbons with round joins, a dot at every sample (the discrete steps).
void draw_paths(Canvas& canvas, const Frame& f) {
  const double width = path_width(f);
  for (std::size_t i = 0; i < f.request.paths.size(); ++i) {
    const auto& path = f.request.paths[i];
    const Rgba color = rgba(path.color.value_or(path_palette(static_cast<int>(i))));
    std::vector<Eigen::Vector4d> points;
    for (const auto& p : path_points(path.trajectory, 8)) points.push_back(clip(f.cam, p));
    canvas.polyline(points, width, color);
    for (const auto& s : path.trajectory.samples) {
      canvas.disc(clip(f.cam, s.position), 1.15 * width, color);
    }
    // One draw per path: later paths sit on earlier ones where they overlap.
    canvas.flush({true, true, false, false, f.scissor});
  }
}

// 5. Translucent buildings over the paths, back to front, depth writes off.
void draw_translucent_buildings(Canvas& canvas, const Frame& f, const BuildingGeometry& geometry) {
  std::vector<const Face*> order;
  order.reserve(geometry.faces.size());
  for (const Face& face : geometry.faces) order.push_back(&face);
  std::stable_sort(order.begin(), order.end(),
                   [](const Face* x, const Face* y) { return x->depth > y->depth; });
  for (const Face* face : order) {
    canvas.triangle(clip(f.cam, face->a), clip(f.cam, face->b), clip(f.cam, face->c),
                    face_color(*face, 0.35f));
  }
  canvas.flush({true, false, true, false, f.scissor});
  draw_building_edges(canvas, f, geometry);
}

// 6. Overlay: start and goal markers, axes, legend, title.
void draw_overlay(Canvas& canvas, const Frame& f) {
  const double u = f.layout.u;
  const Rgba ink = grey(0.12f);
  const Eigen::Vector2d s = project(f.cam, f.mission.start.position);
  const Eigen::Vector2d g = project(f.cam, f.mission.goal.position);
  canvas.circle(s.x(), s.y(), 4.6 * u, ink);
  canvas.circle(s.x(), s.y(), 3.8 * u, rgba(start_color()));
  canvas.star(g.x(), g.y(), 7.0 * u, 3.2 * u, ink);
  canvas.star(g.x(), g.y(), 5.8 * u, 2.6 * u, rgba(goal_color()));
  canvas.flush({false, false, true, false, f.scissor});
  if (f.iso) {
    draw_iso_labels(canvas, f.cam, f.layout, f.box);
  } else {
    draw_ortho_axes(canvas, f.layout, OrthoAxes(f.cam, f.layout, f.ax, f.ay, f.world.map));
  }
  draw_legend(canvas, f.request, f.layout);
  if (!f.request.title.empty()) {
    canvas.text(f.request.title, 0.5 * f.request.width, f.layout.title_y, f.layout.title_scale, ink,
                HAlign::kCenter, VAlign::kTop);
  }
  canvas.flush({false, false, true, false, std::nullopt});
}

}  // namespace

Camera camera_for(const RenderRequest& request) {
  check_request(request);
  const auto kept = drawn_buildings(*request.world);
  const Layout layout = layout_figure(request);
  check_room(request, layout);
  return make_camera(request, framed_box(request, kept), layout);
}

Eigen::Vector2d project(const Camera& camera, const Eigen::Vector3d& world) {
  const Eigen::Vector4d q = camera.world_to_clip * world.homogeneous();
  return {(q.x() / q.w() + 1.0) * 0.5 * camera.width, (1.0 - q.y() / q.w()) * 0.5 * camera.height};
}

Image render_scene(const RenderRequest& request) {
  check_request(request);
  OffscreenContext context(request.width, request.height, request.samples);
  return render_scene(context, request);
}

Image render_scene(OffscreenContext& context, const RenderRequest& request) {
  check_request(request);
  if (context.width() != request.width || context.height() != request.height) {
    throw Error(fmt::format("render_scene: context is {}x{} but the request is {}x{}",
                            context.width(), context.height(), request.width, request.height));
  }
  const Frame frame = frame_for(request);
  context.clear({1.0f, 1.0f, 1.0f, 1.0f});
  Canvas canvas(request.width, request.height);
  draw_background(canvas, frame);
  const BuildingGeometry geometry =
      building_geometry(frame.world, frame.kept, frame.cam, view_forward(request.view));
  if (!request.translucent_buildings) draw_opaque_buildings(canvas, frame, geometry);
  draw_boxes(canvas, frame);
  if (frame.iso) draw_path_shadows(canvas, frame);
  draw_paths(canvas, frame);
  if (request.translucent_buildings) draw_translucent_buildings(canvas, frame, geometry);
  draw_overlay(canvas, frame);
  return context.read_pixels();
}

}  // namespace uavrhc
