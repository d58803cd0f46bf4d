#include "render/viewer_html.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "world/error.h"
#include "world/file_io.h"

namespace uavrhc {
namespace render_detail {
// Defined in the generated viewer_assets.cpp (render/tools/embed_files.cpp).
std::string_view viewer_template_html();
std::string_view viewer_js();
std::string_view three_license();
std::string_view three_min_js();
std::string_view orbit_controls_js();
}  // namespace render_detail

namespace {

using Json = nlohmann::ordered_json;

std::string base64(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = static_cast<std::uint8_t>(bytes[i]) << 16 |
                            static_cast<std::uint8_t>(bytes[i + 1]) << 8 |
                            static_cast<std::uint8_t>(bytes[i + 2]);
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t v = static_cast<std::uint8_t>(bytes[i]) << 16;
    if (rest == 2) v |= static_cast<std::uint8_t>(bytes[i + 1]) << 8;
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// Little-endian binary writers (the page reads the buffers as typed arrays: every browser
// platform is little-endian).
void put_u32(std::string* out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out->push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}
void put_f64(std::string* out, double d) {
  std::uint64_t v;
  std::memcpy(&v, &d, sizeof v);
  for (int b = 0; b < 8; ++b) out->push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}

Json vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json rgb(const Rgb& c) { return Json::array({c[0], c[1], c[2]}); }

struct QuantKey {
  std::int64_t x, y, z;
  bool operator==(const QuantKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct QuantKeyHash {
  std::size_t operator()(const QuantKey& k) const {
    std::size_t h = 1469598103934665603ull;
    for (std::int64_t v : {k.x, k.y, k.z}) h = (h ^ static_cast<std::size_t>(v)) * 1099511628211ull;
    return h;
  }
};

// The edges drawn as lines (as the PNG figures draw them): where the two faces meet at more
// than 30 degrees, boundary and non-manifold edges. Orientation-free (|n1 . n2|), as field
// meshes are not consistently wound. Pairs of vertex indices, in first-occurrence order.
std::vector<std::uint32_t> feature_edges(const std::vector<QuantKey>& vertices,
                                         const std::vector<std::uint32_t>& indices,
                                         double quantum) {
  struct EdgeFaces {
    Eigen::Vector3d normal;
    int count = 0;
    bool feature = false;
  };
  std::unordered_map<std::uint64_t, std::size_t> slot;
  std::vector<std::pair<std::uint64_t, EdgeFaces>> edges;
  const double cos_feature = std::cos(30.0 * 3.14159265358979323846 / 180.0);
  auto point = [&](std::uint32_t i) {
    return Eigen::Vector3d(vertices[i].x * quantum, vertices[i].y * quantum,
                           vertices[i].z * quantum);
  };
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const Eigen::Vector3d a = point(indices[t]), b = point(indices[t + 1]),
                          c = point(indices[t + 2]);
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() > 0) n.normalize();
    for (int e = 0; e < 3; ++e) {
      std::uint32_t u = indices[t + e], v = indices[t + (e + 1) % 3];
      if (u > v) std::swap(u, v);
      const std::uint64_t key = static_cast<std::uint64_t>(u) << 32 | v;
      auto [it, added] = slot.emplace(key, edges.size());
      if (added) edges.push_back({key, EdgeFaces{n, 0, false}});
      EdgeFaces& f = edges[it->second].second;
      if (f.count == 1 && std::abs(f.normal.dot(n)) < cos_feature) f.feature = true;
      ++f.count;
    }
  }
  std::vector<std::uint32_t> out;
  for (const auto& [key, f] : edges) {
    if (f.feature || f.count != 2) {
      out.push_back(static_cast<std::uint32_t>(key >> 32));
      out.push_back(static_cast<std::uint32_t>(key & 0xffffffffu));
    }
  }
  return out;
}

// The layer's grid: `quantum`, doubled until the layer's span fits int32 offsets (a stray vertex
// far from the map coarsens this layer instead of stopping the page).
double layer_quantum(const std::vector<const TriangleMesh*>& meshes, double quantum) {
  Eigen::AlignedBox3d extent;
  for (const TriangleMesh* mesh : meshes) {
    for (const auto& tri : mesh->triangles) {
      for (int c = 0; c < 3; ++c) extent.extend(mesh->vertices[tri[c]]);
    }
  }
  const double kMaxOffset = 0.5 * static_cast<double>(std::numeric_limits<std::int32_t>::max());
  if (!extent.isEmpty() && std::isfinite(extent.sizes().maxCoeff())) {
    while (extent.sizes().maxCoeff() / quantum > kMaxOffset) quantum *= 2.0;
  }
  return quantum;
}

// The layer's triangles on the grid: vertices shared by position (in first occurrence order,
// so deterministic), triangles that collapse on the grid dropped.
struct GridMesh {
  std::vector<QuantKey> vertices;
  std::vector<std::uint32_t> indices;
};

GridMesh grid_mesh(const std::vector<const TriangleMesh*>& meshes, double quantum,
                   const std::string& what) {
  GridMesh out;
  std::unordered_map<QuantKey, std::uint32_t, QuantKeyHash> index_of;
  const double limit = 9.0e15;
  auto snap = [&](const Eigen::Vector3d& p) {
    QuantKey k{};
    std::int64_t* coordinate[3] = {&k.x, &k.y, &k.z};
    for (int i = 0; i < 3; ++i) {
      const double q = std::round(p[i] / quantum);
      if (!std::isfinite(q) || std::abs(q) > limit) {
        throw Error(
            fmt::format("viewer: {} vertex ({}, {}, {}) is not finite or too far from the "
                        "origin for a {} m grid",
                        what, p.x(), p.y(), p.z(), quantum));
      }
      *coordinate[i] = static_cast<std::int64_t>(q);
    }
    return k;
  };
  for (const TriangleMesh* mesh : meshes) {
    for (const auto& tri : mesh->triangles) {
      std::uint32_t id[3];
      for (int c = 0; c < 3; ++c) {
        const QuantKey key = snap(mesh->vertices[tri[c]]);
        auto [it, added] = index_of.emplace(key, static_cast<std::uint32_t>(out.vertices.size()));
        if (added) out.vertices.push_back(key);
        id[c] = it->second;
      }
      if (id[0] == id[1] || id[1] == id[2] || id[0] == id[2]) continue;
      out.indices.insert(out.indices.end(), id, id + 3);
    }
  }
  return out;
}

std::string u32_bytes(const std::vector<std::uint32_t>& values) {
  std::string bytes;
  bytes.reserve(values.size() * 4);
  for (std::uint32_t v : values) put_u32(&bytes, v);
  return bytes;
}

// One layer of triangles (buildings or terrain) as one indexed mesh on its grid, its positions
// as offsets from the lowest corner.
Json mesh_layer(const std::vector<const TriangleMesh*>& meshes, double quantum,
                const std::string& what, bool with_edges) {
  quantum = layer_quantum(meshes, quantum);
  const GridMesh mesh = grid_mesh(meshes, quantum, what);
  if (mesh.indices.empty()) return nullptr;
  QuantKey lo{std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::max(),
              std::numeric_limits<std::int64_t>::max()};
  QuantKey hi{std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::min(),
              std::numeric_limits<std::int64_t>::min()};
  for (const QuantKey& v : mesh.vertices) {
    lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
    hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
  }
  const std::int64_t span = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  if (span > std::numeric_limits<std::int32_t>::max()) {
    throw Error(fmt::format("viewer: {} spans {} m: too large for int32 positions on a {} m grid",
                            what, span * quantum, quantum));
  }
  std::string positions;
  positions.reserve(mesh.vertices.size() * 12);
  for (const QuantKey& v : mesh.vertices) {
    put_u32(&positions, static_cast<std::uint32_t>(v.x - lo.x));
    put_u32(&positions, static_cast<std::uint32_t>(v.y - lo.y));
    put_u32(&positions, static_cast<std::uint32_t>(v.z - lo.z));
  }
  Json j;
  j["quantum"] = quantum;
  j["origin"] = Json::array({lo.x, lo.y, lo.z});
  j["vertices"] = mesh.vertices.size();
  j["triangles"] = mesh.indices.size() / 3;
  j["positions"] = base64(positions);
  j["indices"] = base64(u32_bytes(mesh.indices));
  if (with_edges) {
    j["edges"] = base64(u32_bytes(feature_edges(mesh.vertices, mesh.indices, quantum)));
  }
  return j;
}

// Every '<', '>' and '&' of a JSON text as a \u escape, and U+2028 / U+2029 too (line ends to
// older JavaScript): they occur only inside strings, where the escape means the same. Without
// them a string could open "<!--", after which the HTML parser pairs a later "<script" with the
// element's "</script>" and the page's own script never starts, or close the element itself.
std::string script_safe(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (c == '<') {
      out += "\\u003c";
    } else if (c == '>') {
      out += "\\u003e";
    } else if (c == '&') {
      out += "\\u0026";
    } else if (c == '\xe2' && i + 2 < json.size() && json[i + 1] == '\x80' &&
               (json[i + 2] == '\xa8' || json[i + 2] == '\xa9')) {
      out += json[i + 2] == '\xa8' ? "\\u2028" : "\\u2029";
      i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

std::size_t triangle_count(const ViewerRequest& request) {
  std::size_t n = 0;
  for (const Building& b : request.world->buildings) {
    if (!b.terrain) n += b.mesh.triangles.size();
  }
  for (const TriangleMesh& m : request.terrain) n += m.triangles.size();
  return n;
}

}  // namespace

void check_viewer_request(const ViewerRequest& request) {
  if (request.world == nullptr || request.mission == nullptr) {
    throw Error("viewer request: world or mission is null: expected both");
  };
  const std::size_t triangles = triangle_count(request);
  if (triangles > kViewerMaxTriangles) {
    throw Error(fmt::format(
        "viewer: scene \"{}\" has {} triangles (buildings and terrain): more than the viewer's "
        "{} (the file would be about {} MB); write the outputs without the viewer "
        "(--no-viewer), or view a part of the map",
        request.world->name, triangles, kViewerMaxTriangles, triangles / 10000));
  }
  if (request.paths.size() > kViewerMaxPaths) {
    throw Error(fmt::format("viewer: {} paths: more than the viewer's {}", request.paths.size(),
                            kViewerMaxPaths));
  }
  std::size_t samples = 0;
  for (const PathInput& p : request.paths) samples += p.trajectory.samples.size();
  if (samples > kViewerMaxPathSamples) {
    throw Error(fmt::format(
        "viewer: {} path samples in all: more than the viewer's {} (the file would be about {} "
        "MB); view fewer or shorter trajectories",
        samples, kViewerMaxPathSamples, samples * 107 / 1000000));
  }

  if (!(request.quantum_m > 0.0) || !std::isfinite(request.quantum_m)) {
    throw Error(fmt::format("viewer request: quantum_m {}: expected a positive number of metres",
                            request.quantum_m));
  }
  if (request.world->map.isEmpty()) {
    throw Error(
        fmt::format("viewer request: scene \"{}\" has an empty map box", request.world->name));
  }
  for (std::size_t i = 0; i < request.paths.size(); ++i) {
    const PathInput& p = request.paths[i];
    if (p.trajectory.empty()) {
      throw Error(fmt::format("viewer request: path {} (\"{}\") has no samples", i, p.label));
    }
    if (!(p.trajectory.dt > 0.0) || !std::isfinite(p.trajectory.dt)) {
      throw Error(
          fmt::format("viewer request: path {} (\"{}\"): dt {}: expected a positive "
                      "number of seconds",
                      i, p.label, p.trajectory.dt));
    }
  }
}

namespace {

// Fills the template's markers in one pass over the template (a value is never searched for
// markers); each marker must occur exactly once (a template defect otherwise).
std::string fill(std::string_view text,
                 const std::vector<std::pair<std::string_view, std::string_view>>& values) {
  std::vector<std::pair<std::size_t, std::size_t>> at;  // position in text, index in values
  std::size_t size = text.size();
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::string_view marker = values[i].first;
    const std::size_t pos = text.find(marker);
    if (pos == std::string_view::npos ||
        text.find(marker, pos + marker.size()) != std::string_view::npos) {
      throw Error(fmt::format("viewer template: marker {} must occur exactly once", marker));
    }
    at.emplace_back(pos, i);
    size += values[i].second.size();
  }
  std::sort(at.begin(), at.end());
  std::string out;
  out.reserve(size);
  std::size_t from = 0;
  for (const auto& [pos, i] : at) {
    out.append(text.substr(from, pos - from));
    out.append(values[i].second);
    from = pos + values[i].first.size();
  }
  out.append(text.substr(from));
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

namespace {

// The page's data before its layers: the scene, the frame it draws in (centred on the map, so
// that float32 vertices stay precise for georeferenced scenes; the centre a multiple of the
// quantum), start, goal and colours.
Json scene_data(const ViewerRequest& request) {
  const World& world = *request.world;
  const Mission& mission = *request.mission;
  const double q = request.quantum_m;
  Eigen::Vector3d centre = world.map.center();
  for (int i = 0; i < 3; ++i) centre[i] = std::round(centre[i] / q) * q;
  Eigen::AlignedBox3d frame = world.map;
  frame.extend(mission.start.position);
  frame.extend(mission.goal.position);
  for (const PathInput& p : request.paths) {
    for (const auto& point : path_points(p.trajectory, 4)) frame.extend(point);
  }
  Json data;
  data["format"] = 1;
  data["title"] = request.title.empty() ? world.name : request.title;
  data["scene"] = world.name;
  data["quantum"] = q;
  data["centre"] = vec(centre);
  data["map"] = {{"min", vec(world.map.min())}, {"max", vec(world.map.max())}};
  data["frame"] = {{"min", vec(frame.min())}, {"max", vec(frame.max())}};
  data["start"] = vec(mission.start.position);
  data["goal"] = vec(mission.goal.position);
  data["radius"] = mission.vehicle.radius;
  data["translucent"] = request.translucent_buildings;
  data["colors"] = {{"building", rgb(building_color())},
                    {"start", rgb(start_color())},
                    {"goal", rgb(goal_color())}};
  return data;
}

// The planner's boxes: seven doubles a box, its min and max in its own frame, then the frame's
// yaw (radians; 0: axis-aligned, the world frame). Null without boxes.
Json boxes_json(const ViewerRequest& request) {
  if (request.boxes == nullptr || request.boxes->boxes.empty()) return nullptr;
  std::string bytes;
  for (const ObstacleBox& b : request.boxes->boxes) {
    for (int i = 0; i < 3; ++i) put_f64(&bytes, b.inflated.local().min()[i]);
    for (int i = 0; i < 3; ++i) put_f64(&bytes, b.inflated.local().max()[i]);
    put_f64(&bytes, b.inflated.yaw());
  }
  return {{"count", request.boxes->boxes.size()},
          {"layout", "min_xyz max_xyz yaw_rad (the box's frame)"},
          {"inflation", request.boxes->inflation},
          {"data", base64(bytes)}};
}

// Each path's samples: t, position, velocity and acceleration as doubles.
Json paths_json(const ViewerRequest& request) {
  Json paths = Json::array();
  for (std::size_t i = 0; i < request.paths.size(); ++i) {
    const PathInput& p = request.paths[i];
    std::string bytes;
    bytes.reserve(p.trajectory.samples.size() * 80);
    for (const TrajectorySample& s : p.trajectory.samples) {
      put_f64(&bytes, s.t);
      for (int a = 0; a < 3; ++a) put_f64(&bytes, s.position[a]);
      for (int a = 0; a < 3; ++a) put_f64(&bytes, s.velocity[a]);
      for (int a = 0; a < 3; ++a) put_f64(&bytes, s.acceleration[a]);
    }
    paths.push_back({{"label", p.label.empty() ? fmt::format("Path {}", i + 1) : p.label},
                     {"color", rgb(p.color.value_or(path_palette(static_cast<int>(i))))},
                     {"dt", p.trajectory.dt},
                     {"first_k", p.trajectory.samples.front().k},
                     {"samples", p.trajectory.samples.size()},
                     {"data", base64(bytes)}});
  }
  return paths;
}

// The template filled: the title, three.js and its licence, the data and the viewer's script.
std::string page_html(const Json& data) {
  std::string dumped;
  try {
    dumped = data.dump();
  } catch (const nlohmann::json::type_error& e) {
    // A title, label or scene name that is not UTF-8 (uavrhc refuses those where they enter:
    // app/names.h; a library caller gets the same answer as an Error).
    throw Error(
        fmt::format("viewer: a name (title, path label or scene name) is not valid "
                    "UTF-8: {}",
                    e.what()));
  }
  const std::string json = script_safe(dumped);
  std::string three;
  three.reserve(render_detail::three_min_js().size() + render_detail::orbit_controls_js().size() +
                64);
  three += "<script>\n";
  three += render_detail::three_min_js();
  three += "\n</script>\n<script>\n";
  three += render_detail::orbit_controls_js();
  three += "\n</script>";
  const std::string title = html_escape(data.at("title").get<std::string>());
  return fill(render_detail::viewer_template_html(),
              {{"{{TITLE}}", title},
               {"{{THREE_LICENSE}}", render_detail::three_license()},
               {"<!--{{THREE}}-->", three},
               {"/*{{DATA}}*/", json},
               {"/*{{VIEWER_JS}}*/", render_detail::viewer_js()}});
}

}  // namespace

std::string viewer_html(const ViewerRequest& request) {
  check_viewer_request(request);
  const World& world = *request.world;
  const double q = request.quantum_m;
  Json data = scene_data(request);
  // Terrain entries (`"terrain": true`) are the terrain layer, not buildings.
  std::vector<const TriangleMesh*> buildings;
  std::size_t building_count = 0;
  for (const Building& b : world.buildings) {
    if (b.terrain) continue;
    buildings.push_back(&b.mesh);
    ++building_count;
  }
  data["buildings"] = mesh_layer(buildings, q, "building", true);
  data["building_count"] = building_count;
  std::vector<const TriangleMesh*> terrain;
  for (const TriangleMesh& m : request.terrain) terrain.push_back(&m);
  data["terrain"] = mesh_layer(terrain, q, "terrain", false);
  data["boxes"] = boxes_json(request);
  data["paths"] = paths_json(request);
  return page_html(data);
}

void write_viewer_html(const std::filesystem::path& file, const ViewerRequest& request) {
  write_file_atomically(file, viewer_html(request));
}

}  // namespace uavrhc
