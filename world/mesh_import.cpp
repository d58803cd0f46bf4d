#include "world/mesh_import.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numeric>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>

#include "world/error.h"
#include "world/internal/gltf_reader.h"
#include "world/internal/helper_process.h"
#include "world/internal/mesh_parts.h"
#include "world/internal/mesh_wire.h"
#include "world/vertex_weld.h"

namespace uavrhc {
namespace {

using Part = internal::MeshPart;
using FileContent = internal::MeshFileContent;

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string read_binary(const std::filesystem::path& path, std::size_t max_bytes = SIZE_MAX) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("cannot open mesh file {}", path.string()));
  std::string data;
  if (max_bytes == SIZE_MAX) {
    std::ostringstream ss;
    ss << in.rdbuf();
    data = ss.str();
  } else {
    data.resize(max_bytes);
    in.read(data.data(), static_cast<std::streamsize>(max_bytes));
    data.resize(static_cast<std::size_t>(in.gcount()));
  }
  return data;
}

// ---------------------------------------------------------------------------------------------
// assimp reader: OBJ, STL, PLY, COLLADA and everything else assimp knows.

// COLLADA's <asset><unit meter="..."/>: assimp applies it on the root node but does not report
// it, and there is no switch to turn it off, so read it to know what was applied.
double collada_unit(const std::filesystem::path& path) {
  // Searched by hand, not with std::regex: its matcher recurses once per character of
  // `[^>]*`, and a hostile file overflowed the stack.
  const std::string head = read_binary(path, 1 << 16);
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  for (std::size_t at = head.find("<unit"); at != std::string::npos;
       at = head.find("<unit", at + 1)) {
    const std::size_t after = at + 5;
    if (after >= head.size() || !(is_space(head[after]) || head[after] == '/')) continue;
    const std::size_t end = std::min(head.find('>', after), head.size());
    const std::string tag = head.substr(after, end - after);
    for (std::size_t m = tag.find("meter"); m != std::string::npos; m = tag.find("meter", m + 1)) {
      if (m == 0 || !is_space(tag[m - 1])) continue;
      std::size_t i = m + 5;
      while (i < tag.size() && is_space(tag[i])) ++i;
      if (i >= tag.size() || tag[i] != '=') continue;
      ++i;
      while (i < tag.size() && is_space(tag[i])) ++i;
      if (i >= tag.size() || tag[i] != '"') continue;
      const std::size_t close = tag.find('"', i + 1);
      if (close == std::string::npos) continue;
      try {
        const double unit = std::stod(tag.substr(i + 1, close - i - 1));
        if (unit > 0.0 && std::isfinite(unit)) return unit;
      } catch (const std::exception&) {
      }
      return 1.0;
    }
    return 1.0;
  }
  return 1.0;
}

// Upper bound on the reader's reply, bytes (a reply is about 30 bytes per vertex: 16 GiB is
// far past any mesh that fits this machine's memory).
constexpr std::uint64_t kMaxReaderReply = std::uint64_t{1} << 34;

// The reader's time limit: a minute, plus 10 s per MiB of file (the reader reads the 108 KiB
// Fuerth tile in 0.07 s, process start included), or UAVRHC_MESH_READER_TIMEOUT_S (the fuzz
// harness: 0.5 s).
double reader_time_limit(const std::filesystem::path& path) {
  if (const char* env = std::getenv("UAVRHC_MESH_READER_TIMEOUT_S"); env != nullptr) {
    char* end = nullptr;
    const double s = std::strtod(env, &end);
    if (end == env || *end != '\0' || !(s > 0.0 && s <= 1e6)) {
      throw Error(
          fmt::format("UAVRHC_MESH_READER_TIMEOUT_S is \"{}\": expected seconds in (0, 1e6]", env));
    }
    return s;
  }
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  return 60.0 + (ec ? 0.0 : 10.0 * static_cast<double>(bytes) / (1 << 20));
}

// assimp runs in the mesh reader process (world/internal/mesh_reader_main.cpp): a file that
// crashes, hangs or exhausts assimp ends that process, and this one reports it as an error.
FileContent read_with_assimp(const std::filesystem::path& path) {
  const std::string reader =
      internal::find_helper("uavrhc-mesh-reader", "UAVRHC_MESH_READER",
                            UAVRHC_INSTALLED_MESH_READER, UAVRHC_BUILD_MESH_READER);
  if (reader.empty()) {
    throw Error(
        fmt::format("{}: no mesh reader to run assimp (set UAVRHC_MESH_READER to the path of "
                    "uavrhc-mesh-reader)",
                    path.string()));
  }
  const double limit_s = reader_time_limit(path);
  const internal::HelperRun run =
      internal::run_helper(reader, {path.string()}, limit_s, kMaxReaderReply);
  if (!run.failure.empty()) {
    throw Error(fmt::format(
        "{}: assimp cannot read it: its reader process {}: {} (`{} {} 3>/dev/null` shows what "
        "it printed)",
        path.string(), run.failure,
        run.timed_out ? "a file assimp loops on ends so, and so does a file too large for the "
                        "limit (UAVRHC_MESH_READER_TIMEOUT_S sets it)"
                      : "the file is malformed in a way assimp does not guard against",
        reader, path.string()));
  }
  std::string refusal;
  FileContent content;
  try {
    content = internal::decode_mesh_reply(run.output, &refusal);
  } catch (const internal::MeshWireError& e) {
    throw Error(fmt::format("{}: the mesh reader {} replied with no whole answer ({})",
                            path.string(), reader, e.what()));
  }
  if (!refusal.empty()) {
    throw Error(fmt::format("{}: assimp cannot read it: {}", path.string(), refusal));
  }
  const std::string ext = lower_extension(path);
  if (ext == ".dae" || ext == ".zae") {
    content.applied_unit = collada_unit(path);
    content.declares_unit = true;
  }
  if (ext == ".gltf" || ext == ".glb") content.declares_unit = true;
  // SortByPType gives a mesh's lines its own aiMesh with the same name: merge them back by
  // mesh name so one named mesh stays one mesh instance.
  std::map<std::pair<int, std::string>, int> ids;
  for (Part& p : content.parts) {
    auto it = ids.emplace(std::make_pair(p.node, p.mesh_name), p.mesh_id).first;
    if (!p.mesh_name.empty()) p.mesh_id = it->second;
  }
  return content;
}

// A PLY header read by its grammar (the PLY format, Turk 1994): "ply", one "format ascii |
// binary_little_endian | binary_big_endian 1.0", "comment" and "obj_info" lines, "element NAME
// COUNT" and its "property TYPE NAME" / "property list TYPE TYPE NAME" lines. assimp 5.2 loops
// forever on some headers it half-understands (found by assimp_fuzz: "format ascii 1.0delemen"),
// so every line must be one of these. Then an ASCII body is walked against the header: every
// element's properties present (a list holds as many entries as its count says) and face
// indices below the vertex count (assimp aborts in its Triangulate step on a face shorter than
// its count).
struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<bool> is_list;  // per property
};

struct PlyHeader {
  std::vector<PlyElement> elements;
  bool ascii = false;
};

// The header by its grammar: ply, one format, then comments, elements and their properties.
PlyHeader read_ply_header(const std::filesystem::path& path, const std::string& header) {
  static const std::set<std::string> kTypes = {
      "char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
      "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  std::istringstream h(header);
  std::string line;
  PlyHeader out;
  bool has_format = false;
  int number = 0;
  const auto bad = [&](const std::string& expected) {
    return Error(fmt::format("{}: PLY header line {} \"{}\": expected {}", path.string(), number,
                             line.substr(0, 60), expected));
  };
  while (std::getline(h, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (number == 1) {
      if (line != "ply") throw bad("\"ply\"");
      continue;
    }
    if (w.empty()) throw bad("ply, format, comment, obj_info, element or property");
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (has_format || w.size() != 3 || w[2] != "1.0" ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian")) {
        throw bad("one \"format ascii|binary_little_endian|binary_big_endian 1.0\"");
      }
      has_format = true;
      out.ascii = w[1] == "ascii";
    } else if (w[0] == "element") {
      PlyElement e;
      char* end = nullptr;
      e.count = w.size() == 3 ? std::strtoll(w[2].c_str(), &end, 10) : -1;
      if (w.size() != 3 || *end != '\0' || e.count < 0 || e.count > (1LL << 32)) {
        throw bad("\"element NAME COUNT\" (a count up to 2^32)");
      }
      e.name = w[1];
      out.elements.push_back(e);
    } else if (w[0] == "property") {
      const bool list =
          w.size() == 5 && w[1] == "list" && kTypes.count(w[2]) > 0 && kTypes.count(w[3]) > 0;
      if (out.elements.empty() || !(list || (w.size() == 3 && kTypes.count(w[1]) > 0))) {
        throw bad("\"property TYPE NAME\" or \"property list TYPE TYPE NAME\" after an element");
      }
      out.elements.back().is_list.push_back(list);
    } else {
      throw bad("ply, format, comment, obj_info, element or property");
    }
  }
  if (!has_format) {
    throw Error(fmt::format("{}: PLY header has no format line: expected \"format ascii 1.0\"",
                            path.string()));
  }
  return out;
}

// One list property of element e's item i in an ASCII body: its count, then its entries (a
// face's below the vertex count).
void check_ply_list(const std::filesystem::path& path, const PlyElement& e, long long i, double n,
                    long long vertices, std::istream* body) {
  if (!(n >= 0 && n <= 1e6 && std::floor(n) == n)) {
    throw Error(fmt::format("{}: PLY element '{}' {}: list count {} is not a count", path.string(),
                            e.name, i, n));
  }
  for (long long k = 0; k < static_cast<long long>(n); ++k) {
    double index = 0;
    if (!(*body >> index)) {
      throw Error(fmt::format("{}: PLY element '{}' {}: its list of {} ends early", path.string(),
                              e.name, i, n));
    }
    if (e.name == "face" && !(index >= 0 && index < static_cast<double>(vertices))) {
      throw Error(fmt::format("{}: PLY face {}: index {} is not below the {} vertices",
                              path.string(), i, index, vertices));
    }
  }
}

// An ASCII body against its header: every element's items and lists where the header says.
void check_ply_body(const std::filesystem::path& path, const PlyHeader& header) {
  const std::string text = read_binary(path);
  std::istringstream body(text.substr(std::min(text.size(), text.find("end_header") + 10)));
  long long vertices = 0;
  for (const PlyElement& e : header.elements) {
    if (e.name == "vertex") vertices = e.count;
    // An element without properties has no bytes in the body: not walked (a count up to 2^32
    // of nothing would be billions of empty turns).
    if (e.is_list.empty()) continue;
    for (long long i = 0; i < e.count; ++i) {
      for (bool list : e.is_list) {
        double n = 0;
        if (!(body >> n)) {
          throw Error(fmt::format("{}: PLY body ends inside element '{}' {} of {}", path.string(),
                                  e.name, i, e.count));
        }
        if (list) check_ply_list(path, e, i, n, vertices, &body);
      }
    }
  }
}

void check_ply(const std::filesystem::path& path, const std::string& header) {
  const PlyHeader h = read_ply_header(path, header);
  if (h.ascii) check_ply_body(path, h);
}

// Whether a tag's attribute text has ` count = "N"` (whitespace, then count, = and a quoted
// non-negative integer).
bool has_count_attribute(std::string_view tag) {
  const auto space = [](char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
  };
  for (std::size_t at = tag.find("count"); at != std::string_view::npos;
       at = tag.find("count", at + 1)) {
    if (at == 0 || !space(tag[at - 1])) continue;
    std::size_t i = at + 5;
    while (i < tag.size() && space(tag[i])) ++i;
    if (i >= tag.size() || tag[i] != '=') continue;
    ++i;
    while (i < tag.size() && space(tag[i])) ++i;
    if (i >= tag.size() || (tag[i] != '"' && tag[i] != '\'')) continue;
    std::size_t digits = ++i;
    while (digits < tag.size() && tag[digits] >= '0' && tag[digits] <= '9') ++digits;
    if (digits > i && digits < tag.size() && (tag[digits] == '"' || tag[digits] == '\'')) {
      return true;
    }
  }
  return false;
}

// assimp 5.2's COLLADA reader dereferences a null pointer for a data array without a `count`
// attribute (found by assimp_fuzz: `<float_array id="a" cound="9">`): every <float_array>,
// <int_array>, ... start tag must carry one. A plain scan: std::regex over the whole file cost
// 8 ms on the Gazebo block's 4 files.
void check_collada_arrays(const std::filesystem::path& path) {
  const std::string text = read_binary(path);
  static const std::string_view kNames[] = {"float", "int",    "bool", "Name",
                                            "IDREF", "SIDREF", "token"};
  const auto word = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  };
  const std::string_view all(text);
  for (std::size_t at = all.find("_array"); at != std::string_view::npos;
       at = all.find("_array", at + 1)) {
    std::size_t begin = at;
    while (begin > 0 && word(all[begin - 1]) && all[begin - 1] != '_') --begin;
    if (begin == 0 || all[begin - 1] != '<') continue;
    const std::string_view name = all.substr(begin, at - begin);
    if (std::find(std::begin(kNames), std::end(kNames), name) == std::end(kNames)) continue;
    const std::size_t after = at + 6;
    if (after >= all.size() || word(all[after])) continue;
    const std::size_t close = all.find('>', after);
    if (close == std::string_view::npos) break;
    if (!has_count_attribute(all.substr(after, close - after))) {
      const std::size_t line =
          1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + begin, '\n'));
      throw Error(
          fmt::format("{}: line {}: COLLADA <{}_array> without a count attribute: "
                      "expected count=\"N\"",
                      path.string(), line, name));
    }
  }
}

// Chooses the reader without exceptions for control flow: a glTF file is validated whole by
// the glTF reader, which says whether it decodes the file itself or assimp must.
FileContent read_content(const std::filesystem::path& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".ply") {
    // assimp 5.2's PLY reader loops forever on a header without end_header (found by
    // assimp_fuzz): checked here first.
    const std::string head = read_binary(path, 1 << 16);
    const std::size_t end = head.find("end_header");
    const std::size_t after = end == std::string::npos ? end : end + 10;
    if (head.rfind("ply", 0) != 0 || end == std::string::npos ||
        (end > 0 && head[end - 1] != '\n' && head[end - 1] != '\r') ||
        !(head.compare(after, 1, "\n") == 0 || head.compare(after, 2, "\r\n") == 0)) {
      throw Error(
          fmt::format("{}: expected a PLY file: \"ply\" then a header ending in an "
                      "\"end_header\" line within the first 64 KiB",
                      path.string()));
    }
    check_ply(path, head.substr(0, end));
  }
  if (ext == ".dae") check_collada_arrays(path);
  if (ext == ".gltf" || ext == ".glb") {
    const internal::GltfFile gltf = internal::GltfFile::open(path);
    if (gltf.route() == internal::GltfRoute::kOwnReader) return gltf.read_parts();
  }
  return read_with_assimp(path);
}

// Largest coordinate magnitude accepted after the transform, m (FCL and the MILP lose their
// precision far beyond; no map is that large).
constexpr double kMaxCoordinate = 1e7;

// ---------------------------------------------------------------------------------------------
// Format-independent part: filters, transform, welding, splitting, grouping, names.

// One mesh instance in world coordinates, welded by position.
struct Instance {
  int node = 0;
  std::string node_name;
  std::string mesh_name;
  TriangleMesh mesh;
};

struct Piece {
  std::string name;  // may be empty
  TriangleMesh mesh;
};

// Drops vertices no triangle uses (left behind by removed degenerate triangles).
void compact(TriangleMesh* mesh) {
  std::vector<int> remap(mesh->vertices.size(), -1);
  std::vector<Eigen::Vector3d> kept;
  for (auto& t : mesh->triangles) {
    for (int& index : t) {
      int& slot = remap[static_cast<std::size_t>(index)];
      if (slot < 0) {
        slot = static_cast<int>(kept.size());
        kept.push_back(mesh->vertices[static_cast<std::size_t>(index)]);
      }
      index = slot;
    }
  }
  mesh->vertices = std::move(kept);
}

int find_root(std::vector<int>* parent, int i) {
  while ((*parent)[i] != i) {
    (*parent)[i] = (*parent)[(*parent)[i]];
    i = (*parent)[i];
  }
  return i;
}

// One mesh per connected component of triangles (shared vertices), in order of each
// component's first triangle. Linear in the mesh: one remap table for all components (a vertex
// belongs to exactly one), where one per component made 10,000 disjoint triangles take 1.2 GB.
std::vector<TriangleMesh> connected_components(const TriangleMesh& mesh) {
  std::vector<int> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& t : mesh.triangles) {
    const int a = find_root(&parent, t[0]);
    for (int k = 1; k < 3; ++k) {
      const int b = find_root(&parent, t[k]);
      if (a != b) parent[b] = a;
    }
  }
  std::unordered_map<int, int> component_of_root;  // numbered by first triangle: deterministic
  std::vector<TriangleMesh> out;
  std::vector<int> slot_of(mesh.vertices.size(), -1);  // a vertex's index in its component
  for (const auto& t : mesh.triangles) {
    const int root = find_root(&parent, t[0]);
    auto [it, inserted] = component_of_root.emplace(root, static_cast<int>(out.size()));
    if (inserted) out.emplace_back();
    TriangleMesh& c = out[static_cast<std::size_t>(it->second)];
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      int& slot = slot_of[static_cast<std::size_t>(t[k])];
      if (slot < 0) {
        slot = static_cast<int>(c.vertices.size());
        c.vertices.push_back(mesh.vertices[static_cast<std::size_t>(t[k])]);
      }
      tri[k] = slot;
    }
    c.triangles.push_back(tri);
  }
  return out;
}

bool is_degenerate(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const double scale = std::max({ab.squaredNorm(), ac.squaredNorm(), (c - b).squaredNorm()});
  // Zero area up to rounding: |ab x ac| is twice the area; relative to the longest edge squared.
  return scale == 0.0 || ab.cross(ac).norm() <= 1e-12 * scale;
}

std::string file_unit_hint(const std::filesystem::path& path) {
  const std::string p = path.generic_string();
  if (p.find("/shared/data/cities/") != std::string::npos) {
    return " (the real city meshes are not part of the repository: they come from "
           "../shared/data/cities beside it; see the README.txt there)";
  }
  return "";
}

// ---------------------------------------------------------------------------------------------
// import_mesh's stages.

// The entry's regular expressions, compiled once.
struct Filters {
  std::optional<std::regex> include;
  std::optional<std::regex> exclude;
  std::optional<std::regex> group;
};

void check_mesh_path(const std::filesystem::path& path) {
  // A JSON string may hold "\u0000"; the OS would read the path only up to it (another file).
  const std::string& text = path.native();
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos) {
    throw Error(fmt::format(
        "the mesh path has a NUL character at byte {} (\"{}\" would be read): expected a path "
        "without NUL characters",
        nul, text.substr(0, nul)));
  }
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error(fmt::format("mesh file not found: {}{}", path.string(), file_unit_hint(path)));
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error(fmt::format("{}: not a regular file (a FIFO, device or folder is not read)",
                            path.string()));
  }
}

Filters compile_filters(const MeshSource& source) {
  const std::filesystem::path& path = source.path;
  Filters filters;
  try {
    if (source.include) filters.include.emplace(*source.include, std::regex::ECMAScript);
    if (source.exclude) filters.exclude.emplace(*source.exclude, std::regex::ECMAScript);
    if (source.group) filters.group.emplace(*source.group, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    throw Error(fmt::format("{}: malformed regular expression: {}", path.string(), e.what()));
  }
  if (filters.group && filters.group->mark_count() < 1) {
    throw Error(fmt::format("{}: the group regex \"{}\" needs one capture group", path.string(),
                            *source.group));
  }
  return filters;
}

// p = R_z * (U * (unit * T_node * q) - origin) + translate, as p = linear * T_node * q + offset.
struct SceneTransform {
  double unit_factor = 1.0;
  Eigen::Matrix3d linear = Eigen::Matrix3d::Identity();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

SceneTransform scene_transform(const MeshSource& source, const FileContent& content) {
  SceneTransform transform;
  transform.unit_factor = source.scale / content.applied_unit;
  if (source.units_from_file) {
    if (!content.declares_unit) {
      throw Error(
          fmt::format("{}: units \"file\": this format declares no unit; give \"units\" "
                      "or \"scale\"",
                      source.path.string()));
    }
    transform.unit_factor = 1.0;
  }
  Eigen::Matrix3d up = Eigen::Matrix3d::Identity();
  if (source.up_axis == 'y') up << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // +90 deg about x: y -> z
  const double yaw = source.rotate_z_deg * M_PI / 180.0;
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  transform.linear = rz * up * transform.unit_factor;
  transform.offset = source.translate - rz * source.origin;
  return transform;
}

template <typename T>
std::string base_name(const T& i) {
  return !i.mesh_name.empty() ? i.mesh_name : i.node_name;
}

// Mesh and node names are checked before any regular expression sees them.
void check_part_names(const std::filesystem::path& path, const Part& part) {
  for (const std::string* name : {&part.mesh_name, &part.node_name}) {
    if (name->size() > internal::kMaxMeshNameLength) {
      throw Error(fmt::format(
          "{}: a mesh or node name of {} characters (\"{}...\"): expected "
          "at most {}",
          path.string(), name->size(), name->substr(0, 20), internal::kMaxMeshNameLength));
    }
  }
}

bool part_kept(const Part& part, const MeshSource& source, const Filters& filters) {
  const auto matches = [&](const std::regex& re) {
    return std::regex_search(part.mesh_name, re) || std::regex_search(part.node_name, re);
  };
  bool keep = (!filters.include || matches(*filters.include)) &&
              !(filters.exclude && matches(*filters.exclude));
  if (!source.materials.empty() && std::find(source.materials.begin(), source.materials.end(),
                                             part.material) == source.materials.end()) {
    keep = false;
  }
  return keep;
}

// The part's vertices, checked and transformed, welded into its instance (exactly: kExactWeld,
// so that no coordinate moves); its triangles without the degenerate ones.
void add_part(const std::filesystem::path& path, const Part& part, const SceneTransform& transform,
              Instance* inst, VertexWeld* weld, ImportStats* st) {
  const Eigen::Matrix3d a = transform.linear * part.world.topLeftCorner<3, 3>();
  const Eigen::Vector3d b = transform.linear * part.world.topRightCorner<3, 1>() + transform.offset;
  std::vector<int> index_of(part.positions.size());
  for (std::size_t v = 0; v < part.positions.size(); ++v) {
    if (!part.positions[v].allFinite()) {
      throw Error(
          fmt::format("{}: mesh '{}': vertex {} is ({}, {}, {}): expected finite "
                      "numbers",
                      path.string(), base_name(part), v, part.positions[v].x(),
                      part.positions[v].y(), part.positions[v].z()));
    }
    const Eigen::Vector3d p = a * part.positions[v] + b;
    if (!(p.cwiseAbs().maxCoeff() <= kMaxCoordinate)) {
      throw Error(
          fmt::format("{}: mesh '{}': vertex {} lies at ({:g}, {:g}, {:g}) after the "
                      "transform (scale {}, origin, translate): expected coordinates "
                      "within +-{:g} m",
                      path.string(), base_name(part), v, p.x(), p.y(), p.z(), transform.unit_factor,
                      kMaxCoordinate));
    }
    bool fresh = false;
    index_of[v] = weld->add(p, &fresh);
    if (fresh) inst->mesh.vertices.push_back(p);
  }
  for (std::size_t f = 0; f < part.triangles.size(); ++f) {
    const auto& t = part.triangles[f];
    // Every reader's indices are checked here, once: assimp 5.2's PLY reader passes a face's
    // out-of-range vertex index through (found by assimp_fuzz).
    for (int c = 0; c < 3; ++c) {
      if (t[c] < 0 || static_cast<std::size_t>(t[c]) >= part.positions.size()) {
        throw Error(
            fmt::format("{}: mesh '{}': triangle {} uses vertex {}: expected an index "
                        "in [0, {})",
                        path.string(), base_name(part), f, t[c], part.positions.size()));
      }
    }
    const std::array<int, 3> tri = {index_of[static_cast<std::size_t>(t[0])],
                                    index_of[static_cast<std::size_t>(t[1])],
                                    index_of[static_cast<std::size_t>(t[2])]};
    const auto& vs = inst->mesh.vertices;
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] ||
        is_degenerate(vs[static_cast<std::size_t>(tri[0])], vs[static_cast<std::size_t>(tri[1])],
                      vs[static_cast<std::size_t>(tri[2])])) {
      ++st->degenerate_triangles;
      continue;
    }
    inst->mesh.triangles.push_back(tri);
    ++st->triangles;
  }
}

// Mesh instances in file order, (node, mesh id) -> one instance, filtered and transformed.
std::vector<Instance> collect_instances(const MeshSource& source, const FileContent& content,
                                        const Filters& filters, const SceneTransform& transform,
                                        ImportStats* st) {
  std::vector<Instance> instances;
  std::map<std::pair<int, int>, std::size_t> instance_of;
  std::vector<VertexWeld> welds;
  for (const Part& part : content.parts) {
    ++st->meshes_read;
    st->point_primitives += part.points;
    st->line_primitives += part.lines;
    if (part.triangles.empty()) continue;
    check_part_names(source.path, part);
    if (!part_kept(part, source, filters)) {
      ++st->meshes_filtered;
      continue;
    }
    auto [it, inserted] =
        instance_of.emplace(std::make_pair(part.node, part.mesh_id), instances.size());
    if (inserted) {
      instances.push_back({part.node, part.node_name, part.mesh_name, {}});
      welds.emplace_back(kExactWeld);
    }
    add_part(source.path, part, transform, &instances[it->second], &welds[it->second], st);
  }
  return instances;
}

// Split into pieces (buildings before grouping).
std::vector<Piece> split_instances(std::vector<Instance> instances, SplitMode split) {
  std::vector<Piece> pieces;
  if (split == SplitMode::kNode) {
    std::map<int, std::size_t> piece_of_node;
    for (Instance& inst : instances) {
      if (inst.mesh.empty()) continue;
      auto [it, inserted] = piece_of_node.emplace(inst.node, pieces.size());
      if (inserted) {
        pieces.push_back({!inst.node_name.empty() ? inst.node_name : inst.mesh_name, {}});
      }
      pieces[it->second].mesh.append(inst.mesh);
    }
    return pieces;
  }
  for (Instance& inst : instances) {
    if (inst.mesh.empty()) continue;
    if (split == SplitMode::kComponent) {
      std::vector<TriangleMesh> parts = connected_components(inst.mesh);
      const std::string name = base_name(inst);
      for (std::size_t c = 0; c < parts.size(); ++c) {
        std::string n = name;
        if (parts.size() > 1) n = fmt::format("{}#{}", name.empty() ? "part" : name, c + 1);
        pieces.push_back({n, std::move(parts[c])});
      }
    } else {
      pieces.push_back({base_name(inst), std::move(inst.mesh)});
    }
  }
  return pieces;
}

// Pieces whose name the group regex matches are merged by its first capture.
std::vector<Piece> group_pieces(std::vector<Piece> pieces, const std::regex& group) {
  std::vector<Piece> grouped;
  std::map<std::string, std::size_t> by_key;
  for (Piece& p : pieces) {
    std::smatch m;
    if (std::regex_search(p.name, m, group) && m[1].matched) {
      auto [it, inserted] = by_key.emplace(m[1].str(), grouped.size());
      if (inserted) {
        grouped.push_back({m[1].str(), std::move(p.mesh)});
      } else {
        grouped[it->second].mesh.append(p.mesh);
      }
    } else {
      grouped.push_back(std::move(p));
    }
  }
  return grouped;
}

// Names: the piece's own name, prefixed by the entry's name when there are several; unnamed
// pieces get "<prefix>#i"; duplicates get "#2", "#3", ... in file order.
std::vector<Building> name_buildings(std::vector<Piece> pieces, const MeshSource& source) {
  const std::string prefix = !source.name.empty() ? source.name : source.path.stem().string();
  std::vector<Building> buildings;
  buildings.reserve(pieces.size());
  std::set<std::string> used;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    std::string name;
    if (!source.name.empty() && pieces.size() == 1) {
      name = source.name;
    } else if (pieces[i].name.empty()) {
      name = fmt::format("{}#{}", prefix, i + 1);
    } else if (!source.name.empty()) {
      name = fmt::format("{}/{}", source.name, pieces[i].name);
    } else {
      name = pieces[i].name;
    }
    if (used.count(name) != 0) {
      int k = 2;
      while (used.count(fmt::format("{}#{}", name, k)) != 0) ++k;
      name = fmt::format("{}#{}", name, k);
    }
    used.insert(name);
    Building b;
    b.name = std::move(name);
    b.mesh = std::move(pieces[i].mesh);
    compact(&b.mesh);
    buildings.push_back(std::move(b));
  }
  return buildings;
}

}  // namespace

std::vector<Building> import_mesh(const MeshSource& source, ImportStats* stats) {
  ImportStats local_stats;
  ImportStats& st = stats != nullptr ? *stats : local_stats;
  const std::filesystem::path& path = source.path;
  check_mesh_path(path);
  const ImportStats before = st;
  const Filters filters = compile_filters(source);

  const FileContent content = read_content(path);
  const SceneTransform transform = scene_transform(source, content);
  std::vector<Piece> pieces =
      split_instances(collect_instances(source, content, filters, transform, &st), source.split);
  if (filters.group) pieces = group_pieces(std::move(pieces), *filters.group);
  std::vector<Building> buildings = name_buildings(std::move(pieces), source);
  if (buildings.empty()) {
    throw Error(
        fmt::format("{}: no triangles to build a building from ({} meshes read, {} removed "
                    "by include/exclude/materials, {} zero-area triangles): expected a "
                    "mesh file with at least one triangle",
                    path.string(), st.meshes_read - before.meshes_read,
                    st.meshes_filtered - before.meshes_filtered,
                    st.degenerate_triangles - before.degenerate_triangles));
  }
  return buildings;
}

}  // namespace uavrhc
