#include "world/mesh_import.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>

#include "world/error.h"

namespace uavrhc {
namespace {

using json = nlohmann::json;

// One primitive set of one mesh referenced by one node, in the file's frame before the node
// transform. Readers (assimp, glTF) produce these; everything after is format independent.
struct Part {
  int node = 0;  // node index in traversal order
  std::string node_name;
  std::string mesh_name;
  int mesh_id = 0;  // parts with the same (node, mesh_id) are one mesh instance
  int material = 0;
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 3>> triangles;
  int points = 0;
  int lines = 0;
};

struct FileContent {
  std::vector<Part> parts;
  double applied_unit = 1.0;   // unit scale the reader already applied (COLLADA <unit meter>)
  bool declares_unit = false;  // the format defines its unit (COLLADA, glTF)
};

// Thrown by the glTF reader for features it does not decode; assimp reads those files.
struct UnsupportedGltf {};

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
// glTF 2.0 reader (positions, indices, node transforms, names, materials).
//
// assimp 5.2's glTF importer copies a primitive's whole POSITION accessor into its aiMesh. The
// Dutch tiles share one vertex accessor among all meshes, so Den Haag becomes 1,991 x 22,997 =
// 45.8 million vertices (560 MB, ~1.9 s before any post-processing; JoinIdenticalVertices then
// takes another ~6 s and `assimp info`'s extra steps the rest of its 33 s). Reading only the
// referenced vertices takes tens of milliseconds. Files with features this reader does not
// decode (sparse or quantised accessors, compression extensions) go to assimp.

std::vector<std::uint8_t> decode_base64(const std::string& text) {
  static const std::array<int, 256> kTable = [] {
    std::array<int, 256> t{};
    t.fill(-1);
    const char* chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(chars[i])] = i;
    t['-'] = 62;
    t['_'] = 63;
    return t;
  }();
  std::vector<std::uint8_t> out;
  out.reserve(text.size() * 3 / 4);
  int bits = 0;
  int value = 0;
  for (unsigned char c : text) {
    if (c == '=') break;
    const int v = kTable[c];
    if (v < 0) continue;
    value = (value << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((value >> bits) & 0xff));
    }
  }
  return out;
}

std::string percent_decode(const std::string& uri) {
  std::string out;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size()) {
      out.push_back(static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(uri[i]);
    }
  }
  return out;
}

class GltfReader {
 public:
  explicit GltfReader(const std::filesystem::path& path) : path_(path) {}

  FileContent read() {
    const std::string data = read_binary(path_);
    std::vector<std::uint8_t> glb_bin;
    std::string json_text;
    if (data.size() >= 12 && std::memcmp(data.data(), "glTF", 4) == 0) {
      std::size_t offset = 12;
      while (offset + 8 <= data.size()) {
        std::uint32_t length = 0;
        std::uint32_t type = 0;
        std::memcpy(&length, data.data() + offset, 4);
        std::memcpy(&type, data.data() + offset + 4, 4);
        if (offset + 8 + length > data.size()) fail("truncated GLB chunk");
        if (type == 0x4E4F534Au) json_text.assign(data.data() + offset + 8, length);
        if (type == 0x004E4942u) {
          glb_bin.assign(data.begin() + static_cast<std::ptrdiff_t>(offset + 8),
                         data.begin() + static_cast<std::ptrdiff_t>(offset + 8 + length));
        }
        offset += 8 + ((length + 3u) & ~3u);
      }
    } else {
      json_text = data;
    }
    try {
      doc_ = json::parse(json_text);
    } catch (const json::parse_error& e) {
      fail(fmt::format("not valid glTF JSON: {}", e.what()));
    }
    if (doc_.contains("extensionsRequired") && !doc_["extensionsRequired"].empty()) {
      throw UnsupportedGltf{};
    }
    for (const json& buffer : doc_.value("buffers", json::array())) {
      if (!buffer.contains("uri")) {
        buffers_.push_back(glb_bin);
        continue;
      }
      const std::string uri = buffer["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) {
        const std::size_t comma = uri.find(',');
        if (comma == std::string::npos || uri.find(";base64") > comma) throw UnsupportedGltf{};
        buffers_.push_back(decode_base64(uri.substr(comma + 1)));
      } else {
        const std::filesystem::path file = path_.parent_path() / percent_decode(uri);
        if (!std::filesystem::exists(file)) {
          fail(fmt::format("its buffer file {} is missing", file.string()));
        }
        const std::string bytes = read_binary(file);
        buffers_.emplace_back(bytes.begin(), bytes.end());
      }
    }

    FileContent content;
    content.declares_unit = true;  // glTF is metres by definition
    const json& nodes = doc_.value("nodes", json::array());
    std::vector<int> roots;
    if (doc_.contains("scenes") && !doc_["scenes"].empty()) {
      const std::size_t scene = doc_.value("scene", 0);
      for (const json& n : doc_["scenes"].at(scene).value("nodes", json::array())) {
        roots.push_back(n.get<int>());
      }
    } else {
      std::vector<bool> is_child(nodes.size(), false);
      for (const json& n : nodes) {
        for (const json& c : n.value("children", json::array())) is_child.at(c.get<int>()) = true;
      }
      for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (!is_child[i]) roots.push_back(static_cast<int>(i));
      }
    }
    int order = 0;
    std::function<void(int, const Eigen::Matrix4d&, int)> walk =
        [&](int index, const Eigen::Matrix4d& parent, int depth) {
          if (depth > 256) fail("node hierarchy too deep (a cycle?)");
          const json& node = nodes.at(static_cast<std::size_t>(index));
          const Eigen::Matrix4d world = parent * local_transform(node);
          const int node_order = order++;
          if (node.contains("mesh")) {
            read_mesh(node["mesh"].get<int>(), node_order, node.value("name", std::string()), world,
                      &content.parts);
          }
          for (const json& c : node.value("children", json::array())) {
            walk(c.get<int>(), world, depth + 1);
          }
        };
    for (int r : roots) walk(r, Eigen::Matrix4d::Identity(), 0);
    return content;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(fmt::format("{}: {}", path_.string(), what));
  }

  static Eigen::Matrix4d local_transform(const json& node) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    if (node.contains("matrix")) {
      const json& a = node["matrix"];
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r)
          m(r, c) = a.at(static_cast<std::size_t>(c * 4 + r)).get<double>();
      }
      return m;
    }
    Eigen::Affine3d t = Eigen::Affine3d::Identity();
    if (node.contains("translation")) {
      const json& v = node["translation"];
      t.translate(
          Eigen::Vector3d(v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>()));
    }
    if (node.contains("rotation")) {
      const json& q = node["rotation"];  // x, y, z, w
      t.rotate(Eigen::Quaterniond(q.at(3).get<double>(), q.at(0).get<double>(),
                                  q.at(1).get<double>(), q.at(2).get<double>())
                   .normalized());
    }
    if (node.contains("scale")) {
      const json& s = node["scale"];
      t.scale(Eigen::Vector3d(s.at(0).get<double>(), s.at(1).get<double>(), s.at(2).get<double>()));
    }
    return t.matrix();
  }

  // The bytes of accessor `index` and its element stride.
  std::pair<const std::uint8_t*, std::size_t> accessor_data(const json& accessor,
                                                            std::size_t element_size) const {
    if (accessor.contains("sparse") || !accessor.contains("bufferView")) throw UnsupportedGltf{};
    const json& view = doc_.at("bufferViews").at(accessor["bufferView"].get<std::size_t>());
    const std::size_t buffer = view.at("buffer").get<std::size_t>();
    if (buffer >= buffers_.size()) fail("accessor refers to a missing buffer");
    const std::size_t stride = view.value("byteStride", element_size);
    const std::size_t offset =
        view.value("byteOffset", std::size_t{0}) + accessor.value("byteOffset", std::size_t{0});
    const std::size_t count = accessor.at("count").get<std::size_t>();
    if (count > 0 && offset + stride * (count - 1) + element_size > buffers_[buffer].size()) {
      fail("accessor runs past the end of its buffer");
    }
    return {buffers_[buffer].data() + offset, stride};
  }

  void read_mesh(int mesh_index, int node_order, const std::string& node_name,
                 const Eigen::Matrix4d& world, std::vector<Part>* parts) {
    const json& mesh = doc_.at("meshes").at(static_cast<std::size_t>(mesh_index));
    for (const json& prim : mesh.value("primitives", json::array())) {
      if (prim.contains("extensions")) throw UnsupportedGltf{};
      Part part;
      part.node = node_order;
      part.node_name = node_name;
      part.mesh_name = mesh.value("name", std::string());
      part.mesh_id = mesh_index;
      part.material = prim.value("material", 0);
      part.world = world;
      const int mode = prim.value("mode", 4);
      const json& attributes = prim.at("attributes");
      if (!attributes.contains("POSITION")) continue;
      const json& pos = doc_.at("accessors").at(attributes["POSITION"].get<std::size_t>());
      if (pos.value("componentType", 0) != 5126 || pos.value("type", "") != "VEC3") {
        throw UnsupportedGltf{};  // quantised positions
      }
      const std::size_t vertex_count = pos.at("count").get<std::size_t>();
      const auto [pos_bytes, pos_stride] = accessor_data(pos, 12);

      std::vector<std::uint32_t> indices;
      if (prim.contains("indices")) {
        const json& acc = doc_.at("accessors").at(prim["indices"].get<std::size_t>());
        const int type = acc.value("componentType", 0);
        const std::size_t size = type == 5121 ? 1 : type == 5123 ? 2 : type == 5125 ? 4 : 0;
        if (size == 0) fail("index accessor has an invalid component type");
        const auto [bytes, stride] = accessor_data(acc, size);
        const std::size_t n = acc.at("count").get<std::size_t>();
        indices.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint8_t* p = bytes + i * stride;
          if (size == 1) indices[i] = *p;
          if (size == 2) {
            std::uint16_t v = 0;
            std::memcpy(&v, p, 2);
            indices[i] = v;
          }
          if (size == 4) std::memcpy(&indices[i], p, 4);
          if (indices[i] >= vertex_count) fail("an index exceeds the vertex count");
        }
      } else {
        indices.resize(vertex_count);
        std::iota(indices.begin(), indices.end(), 0u);
      }
      const std::size_t n = indices.size();
      std::vector<std::array<std::uint32_t, 3>> tris;
      if (mode == 0) part.points += static_cast<int>(n);
      if (mode == 1) part.lines += static_cast<int>(n / 2);
      if (mode == 2 && n >= 2) part.lines += static_cast<int>(n);
      if (mode == 3 && n >= 2) part.lines += static_cast<int>(n - 1);
      if (mode == 4) {
        for (std::size_t i = 0; i + 2 < n; i += 3)
          tris.push_back({indices[i], indices[i + 1], indices[i + 2]});
      }
      if (mode == 5) {
        for (std::size_t i = 0; i + 2 < n; ++i) {
          if (i % 2 == 0)
            tris.push_back({indices[i], indices[i + 1], indices[i + 2]});
          else
            tris.push_back({indices[i + 1], indices[i], indices[i + 2]});
        }
      }
      if (mode == 6) {
        for (std::size_t i = 1; i + 1 < n; ++i)
          tris.push_back({indices[0], indices[i], indices[i + 1]});
      }
      // Only the referenced vertices: the Dutch tiles share one accessor among all meshes.
      std::unordered_map<std::uint32_t, int> local;
      local.reserve(tris.size() * 2);
      for (const auto& t : tris) {
        std::array<int, 3> tri{};
        for (int k = 0; k < 3; ++k) {
          auto [it, inserted] = local.emplace(t[k], static_cast<int>(part.positions.size()));
          if (inserted) {
            float xyz[3];
            std::memcpy(xyz, pos_bytes + t[k] * pos_stride, 12);
            part.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
          }
          tri[k] = it->second;
        }
        part.triangles.push_back(tri);
      }
      parts->push_back(std::move(part));
    }
  }

  std::filesystem::path path_;
  json doc_;
  std::vector<std::vector<std::uint8_t>> buffers_;
};

// ---------------------------------------------------------------------------------------------
// assimp reader: OBJ, STL, PLY, COLLADA and everything else assimp knows.

// COLLADA's <asset><unit meter="..."/>: assimp applies it on the root node but does not report
// it, and there is no switch to turn it off, so read it to know what was applied.
double collada_unit(const std::filesystem::path& path) {
  const std::string head = read_binary(path, 1 << 16);
  static const std::regex kUnit(R"re(<unit\b[^>]*\bmeter\s*=\s*"([^"]+)")re");
  std::smatch m;
  if (std::regex_search(head, m, kUnit)) {
    try {
      const double unit = std::stod(m[1].str());
      if (unit > 0.0) return unit;
    } catch (const std::exception&) {
    }
  }
  return 1.0;
}

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  for (unsigned r = 0; r < 4; ++r) {
    for (unsigned c = 0; c < 4; ++c) e(r, c) = m[r][c];
  }
  return e;
}

FileContent read_with_assimp(const std::filesystem::path& path) {
  Assimp::Importer importer;
  // Keep COLLADA's own up axis: the scene's up_axis then means the same for every format.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // No JoinIdenticalVertices / GenBoundingBoxes: vertices are welded below by position only
  // (assimp's step also compares normals and UVs, which cuts a box into six faces for `component`
  // splitting) and bounds come from the transformed vertices.
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw Error(
        fmt::format("{}: assimp cannot read it: {}", path.string(), importer.GetErrorString()));
  }
  FileContent content;
  const std::string ext = lower_extension(path);
  if (ext == ".dae" || ext == ".zae") {
    content.applied_unit = collada_unit(path);
    content.declares_unit = true;
  }
  if (ext == ".gltf" || ext == ".glb") content.declares_unit = true;
  int order = 0;
  std::function<void(const aiNode*, const Eigen::Matrix4d&)> walk =
      [&](const aiNode* node, const Eigen::Matrix4d& parent) {
        const Eigen::Matrix4d world = parent * to_eigen(node->mTransformation);
        const int node_order = order++;
        for (unsigned k = 0; k < node->mNumMeshes; ++k) {
          const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
          Part part;
          part.node = node_order;
          part.node_name = node->mName.C_Str();
          part.mesh_name = mesh->mName.C_Str();
          part.mesh_id = static_cast<int>(node->mMeshes[k]);
          part.material = static_cast<int>(mesh->mMaterialIndex);
          part.world = world;
          part.positions.reserve(mesh->mNumVertices);
          for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
            const aiVector3D& p = mesh->mVertices[v];
            part.positions.emplace_back(p.x, p.y, p.z);
          }
          for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices == 1) ++part.points;
            if (face.mNumIndices == 2) ++part.lines;
            if (face.mNumIndices == 3) {
              part.triangles.push_back({static_cast<int>(face.mIndices[0]),
                                        static_cast<int>(face.mIndices[1]),
                                        static_cast<int>(face.mIndices[2])});
            }
          }
          content.parts.push_back(std::move(part));
        }
        for (unsigned c = 0; c < node->mNumChildren; ++c) walk(node->mChildren[c], world);
      };
  walk(scene->mRootNode, Eigen::Matrix4d::Identity());
  // SortByPType gives a mesh's lines its own aiMesh with the same name: merge them back by
  // mesh name so one named mesh stays one mesh instance.
  std::map<std::pair<int, std::string>, int> ids;
  for (Part& p : content.parts) {
    auto it = ids.emplace(std::make_pair(p.node, p.mesh_name), p.mesh_id).first;
    if (!p.mesh_name.empty()) p.mesh_id = it->second;
  }
  return content;
}

// ---------------------------------------------------------------------------------------------
// Format-independent part: filters, transform, welding, splitting, grouping, names.

struct PositionHash {
  std::size_t operator()(const Eigen::Vector3d& p) const {
    std::size_t h = 1469598103934665603ull;
    for (int i = 0; i < 3; ++i) {
      std::uint64_t bits = 0;
      const double v = p[i] == 0.0 ? 0.0 : p[i];  // -0 == +0
      std::memcpy(&bits, &v, 8);
      h = (h ^ bits) * 1099511628211ull;
    }
    return h;
  }
};
struct PositionEqual {
  bool operator()(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const { return a == b; }
};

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
  std::map<int, int> component_of_root;  // ordered by first triangle: deterministic
  std::vector<TriangleMesh> out;
  std::vector<std::vector<int>> remap;
  for (const auto& t : mesh.triangles) {
    const int root = find_root(&parent, t[0]);
    auto [it, inserted] = component_of_root.emplace(root, static_cast<int>(out.size()));
    if (inserted) {
      out.emplace_back();
      remap.emplace_back(mesh.vertices.size(), -1);
    }
    TriangleMesh& c = out[static_cast<std::size_t>(it->second)];
    std::vector<int>& r = remap[static_cast<std::size_t>(it->second)];
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      int& slot = r[static_cast<std::size_t>(t[k])];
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

}  // namespace

std::vector<Building> import_mesh(const MeshSource& source, ImportStats* stats) {
  ImportStats local_stats;
  ImportStats& st = stats != nullptr ? *stats : local_stats;
  const std::filesystem::path& path = source.path;
  if (!std::filesystem::is_regular_file(path)) {
    throw Error(fmt::format("mesh file not found: {}{}", path.string(), file_unit_hint(path)));
  }
  std::optional<std::regex> include;
  std::optional<std::regex> exclude;
  std::optional<std::regex> group;
  try {
    if (source.include) include.emplace(*source.include, std::regex::ECMAScript);
    if (source.exclude) exclude.emplace(*source.exclude, std::regex::ECMAScript);
    if (source.group) group.emplace(*source.group, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    throw Error(fmt::format("{}: malformed regular expression: {}", path.string(), e.what()));
  }
  if (group && group->mark_count() < 1) {
    throw Error(fmt::format("{}: the group regex \"{}\" needs one capture group", path.string(),
                            *source.group));
  }

  FileContent content;
  const std::string ext = lower_extension(path);
  bool done = false;
  if (ext == ".gltf" || ext == ".glb") {
    try {
      content = GltfReader(path).read();
      done = true;
    } catch (const UnsupportedGltf&) {
    }
  }
  if (!done) content = read_with_assimp(path);

  double unit_factor = source.scale / content.applied_unit;
  if (source.units_from_file) {
    if (!content.declares_unit) {
      throw Error(
          fmt::format("{}: units \"file\": this format declares no unit; give \"units\" "
                      "or \"scale\"",
                      path.string()));
    }
    unit_factor = 1.0;
  }
  // p = R_z * (U * (unit * T_node * q) - origin) + translate
  Eigen::Matrix3d up = Eigen::Matrix3d::Identity();
  if (source.up_axis == 'y') up << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // +90 deg about x: y -> z
  const double yaw = source.rotate_z_deg * M_PI / 180.0;
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d linear = rz * up * unit_factor;
  const Eigen::Vector3d offset = source.translate - rz * source.origin;

  // Mesh instances in file order: (node, mesh id) -> index.
  std::vector<Instance> instances;
  std::map<std::pair<int, int>, std::size_t> instance_of;
  std::vector<std::unordered_map<Eigen::Vector3d, int, PositionHash, PositionEqual>> welds;
  for (const Part& part : content.parts) {
    ++st.meshes_read;
    st.point_primitives += part.points;
    st.line_primitives += part.lines;
    if (part.triangles.empty()) continue;
    const auto matches = [&](const std::regex& re) {
      return std::regex_search(part.mesh_name, re) || std::regex_search(part.node_name, re);
    };
    bool keep = (!include || matches(*include)) && !(exclude && matches(*exclude));
    if (!source.materials.empty() && std::find(source.materials.begin(), source.materials.end(),
                                               part.material) == source.materials.end()) {
      keep = false;
    }
    if (!keep) {
      ++st.meshes_filtered;
      continue;
    }
    auto [it, inserted] =
        instance_of.emplace(std::make_pair(part.node, part.mesh_id), instances.size());
    if (inserted) {
      instances.push_back({part.node, part.node_name, part.mesh_name, {}});
      welds.emplace_back();
    }
    Instance& inst = instances[it->second];
    auto& weld = welds[it->second];
    const Eigen::Matrix3d a = linear * part.world.topLeftCorner<3, 3>();
    const Eigen::Vector3d b = linear * part.world.topRightCorner<3, 1>() + offset;
    std::vector<int> index_of(part.positions.size());
    for (std::size_t v = 0; v < part.positions.size(); ++v) {
      const Eigen::Vector3d p = a * part.positions[v] + b;
      auto [w, fresh] = weld.emplace(p, static_cast<int>(inst.mesh.vertices.size()));
      if (fresh) inst.mesh.vertices.push_back(p);
      index_of[v] = w->second;
    }
    for (const auto& t : part.triangles) {
      const std::array<int, 3> tri = {index_of[static_cast<std::size_t>(t[0])],
                                      index_of[static_cast<std::size_t>(t[1])],
                                      index_of[static_cast<std::size_t>(t[2])]};
      const auto& vs = inst.mesh.vertices;
      if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] ||
          is_degenerate(vs[static_cast<std::size_t>(tri[0])], vs[static_cast<std::size_t>(tri[1])],
                        vs[static_cast<std::size_t>(tri[2])])) {
        ++st.degenerate_triangles;
        continue;
      }
      inst.mesh.triangles.push_back(tri);
      ++st.triangles;
    }
  }

  // Split into pieces (buildings before grouping).
  std::vector<Piece> pieces;
  const auto base_name = [](const Instance& i) {
    return !i.mesh_name.empty() ? i.mesh_name : i.node_name;
  };
  if (source.split == SplitMode::kNode) {
    std::map<int, std::size_t> piece_of_node;
    for (Instance& inst : instances) {
      if (inst.mesh.empty()) continue;
      auto [it, inserted] = piece_of_node.emplace(inst.node, pieces.size());
      if (inserted) {
        pieces.push_back({!inst.node_name.empty() ? inst.node_name : inst.mesh_name, {}});
      }
      pieces[it->second].mesh.append(inst.mesh);
    }
  } else {
    for (Instance& inst : instances) {
      if (inst.mesh.empty()) continue;
      if (source.split == SplitMode::kComponent) {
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
  }

  if (group) {
    std::vector<Piece> grouped;
    std::map<std::string, std::size_t> by_key;
    for (Piece& p : pieces) {
      std::smatch m;
      if (std::regex_search(p.name, m, *group) && m[1].matched) {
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
    pieces = std::move(grouped);
  }

  // Names: the piece's own name, prefixed by the entry's name when there are several; unnamed
  // pieces get "<prefix>#i"; duplicates get "#2", "#3", ... in file order.
  const std::string prefix = !source.name.empty() ? source.name : path.stem().string();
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

}  // namespace uavrhc
