#include "world/mesh_import.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <unistd.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "planner/scene.h"
#include "skip.h"
#include "world/error.h"
#include "world/internal/mesh_wire.h"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using uavrhc::Building;
using uavrhc::ImportStats;
using uavrhc::MeshSource;
using uavrhc::SplitMode;

namespace {

fs::path fixture_dir() {
  static const fs::path dir = [] {
    fs::path d =
        fs::temp_directory_path() / ("uavrhc-mesh-import-test-" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

fs::path write_fixture(const std::string& name, const std::string& content) {
  const fs::path path = fixture_dir() / name;
  std::ofstream out(path, std::ios::binary);
  out << content;
  return path;
}

fs::path cities_dir() { return fs::path(UAVRHC_SHARED_DATA_DIR) / "cities"; }

bool have_cities() {
  if (fs::exists(cities_dir())) return true;
  uavrhc::test::skip("real city data absent (" + cities_dir().string() + ")");
  return false;
}

// OBJ text of an axis-aligned box (8 vertices, 6 quads with per-face normals, so assimp keeps
// separate vertices per face unless the loader welds them by position).
std::string obj_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int* base) {
  std::string s;
  for (int i = 0; i < 8; ++i) {
    const double x = (i & 1) ? hi.x() : lo.x();
    const double y = (i & 2) ? hi.y() : lo.y();
    const double z = (i & 4) ? hi.z() : lo.z();
    s += "v " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "\n";
  }
  s += "vn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\nvn 0 1 0\nvn -1 0 0\nvn 1 0 0\n";
  const int b = *base;
  const int nb = (b / 8) * 6;  // normals are numbered like vertices, 6 per box
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int f = 0; f < 6; ++f) {
    s += "f";
    for (int k = 0; k < 4; ++k) {
      s += " " + std::to_string(b + faces[f][k] + 1) + "//" + std::to_string(nb + f + 1);
    }
    s += "\n";
  }
  *base += 8;
  return s;
}

// OBJ text of named objects, each a list of boxes (written in order: the vertex numbering
// depends on it).
std::string obj_objects(
    const std::vector<std::pair<std::string, std::vector<Eigen::AlignedBox3d>>>& objects) {
  std::string s;
  int base = 0;
  for (const auto& [name, boxes] : objects) {
    s += "o " + name + "\n";
    for (const auto& b : boxes) s += obj_box(b.min(), b.max(), &base);
  }
  return s;
}

Eigen::AlignedBox3d aabb(double x0, double y0, double z0, double x1, double y1, double z1) {
  return Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1));
}

std::string base64(const std::vector<std::uint8_t>& data) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < data.size(); i += 3) {
    const std::uint32_t n = (data[i] << 16) | ((i + 1 < data.size() ? data[i + 1] : 0) << 8) |
                            (i + 2 < data.size() ? data[i + 2] : 0);
    out += k[(n >> 18) & 63];
    out += k[(n >> 12) & 63];
    out += i + 1 < data.size() ? k[(n >> 6) & 63] : '=';
    out += i + 2 < data.size() ? k[n & 63] : '=';
  }
  return out;
}

template <typename T>
void append_bytes(std::vector<std::uint8_t>* out, const std::vector<T>& values) {
  const std::size_t at = out->size();
  out->resize(at + values.size() * sizeof(T));
  std::memcpy(out->data() + at, values.data(), values.size() * sizeof(T));
}

// glTF fixture: a unit cube (plus one zero-area triangle) under node "tower" (rotated +90 deg
// about z, translated (10, 20, 30)) under node "parent" (translated (100, 0, 0)); a points and a
// lines primitive; a 50 x 50 ground square with material 1. Returns the JSON text.
std::string gltf_fixture(std::vector<std::uint8_t>* bin_out) {
  std::vector<float> pos;
  for (int i = 0; i < 8; ++i) {
    pos.push_back((i & 1) ? 1.f : 0.f);
    pos.push_back((i & 2) ? 1.f : 0.f);
    pos.push_back((i & 4) ? 1.f : 0.f);
  }
  pos.insert(pos.end(), {0.5f, 0.f, 0.f});                          // 8: midpoint of edge 0-1
  pos.insert(pos.end(), {0, 0, 0, 50, 0, 0, 50, 50, 0, 0, 50, 0});  // 9..12: ground
  std::vector<std::uint16_t> cube = {
      0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4, 2, 6,
      7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5, 0, 8, 1};  // the last one has zero area
  std::vector<std::uint16_t> points = {0, 7, 3};
  std::vector<std::uint16_t> lines = {0, 1, 1, 2};
  std::vector<std::uint16_t> ground = {9, 10, 11, 9, 11, 12};
  std::vector<std::uint8_t> bin;
  append_bytes(&bin, pos);  // 156 bytes
  const std::size_t cube_at = bin.size();
  append_bytes(&bin, cube);  // 78
  const std::size_t points_at = bin.size();
  append_bytes(&bin, points);  // 6
  const std::size_t lines_at = bin.size();
  append_bytes(&bin, lines);  // 8
  const std::size_t ground_at = bin.size();
  append_bytes(&bin, ground);  // 12
  while (bin.size() % 4 != 0) bin.push_back(0);
  *bin_out = bin;
  const double s = std::sqrt(0.5);
  const auto view = [](std::size_t offset, std::size_t length) {
    return "{\"buffer\": 0, \"byteOffset\": " + std::to_string(offset) +
           ", \"byteLength\": " + std::to_string(length) + "}";
  };
  const auto index_accessor = [](int view_index, std::size_t count) {
    return "{\"bufferView\": " + std::to_string(view_index) +
           ", \"componentType\": 5123, \"count\": " + std::to_string(count) +
           ", \"type\": \"SCALAR\"}";
  };
  std::string j = "{\"asset\": {\"version\": \"2.0\"}, \"scene\": 0,\n";
  j += "\"scenes\": [{\"nodes\": [0, 2, 3]}],\n";
  j += "\"nodes\": [{\"name\": \"parent\", \"translation\": [100, 0, 0], \"children\": [1]},\n";
  j += " {\"name\": \"tower\", \"mesh\": 0, \"translation\": [10, 20, 30], \"rotation\": [0, 0, " +
       std::to_string(s) + ", " + std::to_string(s) + "]},\n";
  j += " {\"name\": \"markers\", \"mesh\": 1}, {\"name\": \"ground\", \"mesh\": 2}],\n";
  j += "\"meshes\": [{\"name\": \"cube\", \"primitives\": [{\"attributes\": {\"POSITION\": 0}, "
       "\"indices\": 1, \"material\": 0}]},\n";
  j +=
      " {\"name\": \"marks\", \"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"indices\": 2, "
      "\"mode\": 0}, {\"attributes\": {\"POSITION\": 0}, \"indices\": 3, \"mode\": 1}]},\n";
  j +=
      " {\"name\": \"plane\", \"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"indices\": 4, "
      "\"material\": 1}]}],\n";
  j += "\"materials\": [{\"name\": \"wall\"}, {\"name\": \"terrain\"}],\n";
  j += "\"accessors\": [{\"bufferView\": 0, \"componentType\": 5126, \"count\": 13, \"type\": "
       "\"VEC3\", \"min\": [0, 0, 0], \"max\": [50, 50, 1]},\n " +
       index_accessor(1, cube.size()) + ",\n " + index_accessor(2, points.size()) + ",\n " +
       index_accessor(3, lines.size()) + ",\n " + index_accessor(4, ground.size()) + "],\n";
  j += "\"bufferViews\": [" + view(0, pos.size() * 4) + ", " + view(cube_at, cube.size() * 2) +
       ", " + view(points_at, points.size() * 2) + ", " + view(lines_at, lines.size() * 2) + ", " +
       view(ground_at, ground.size() * 2) + "],\n";
  j += "\"buffers\": [{\"byteLength\": " + std::to_string(bin.size()) +
       ", \"uri\": \"data:application/octet-stream;base64," + base64(bin) + "\"}]}\n";
  return j;
}

fs::path gltf_path() {
  std::vector<std::uint8_t> bin;
  return write_fixture("fixture.gltf", gltf_fixture(&bin));
}

fs::path glb_path() {
  std::vector<std::uint8_t> bin;
  std::string json = gltf_fixture(&bin);
  // GLB: the buffer is the BIN chunk (no uri).
  const std::size_t uri_at = json.find(", \"uri\"");
  json = json.substr(0, uri_at) + "}]}\n";
  while (json.size() % 4 != 0) json += ' ';
  std::string glb = "glTF";
  const auto u32 = [&](std::uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  u32(static_cast<std::uint32_t>(json.size()));
  u32(0x4E4F534Au);
  glb += json;
  u32(static_cast<std::uint32_t>(bin.size()));
  u32(0x004E4942u);
  glb.append(reinterpret_cast<const char*>(bin.data()), bin.size());
  return write_fixture("fixture.glb", glb);
}

const Building& find(const std::vector<Building>& b, const std::string& name) {
  for (const Building& x : b) {
    if (x.name == name) return x;
  }
  FAIL("no building named " << name);
  return b.front();
}

void require_box(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& lo,
                 const Eigen::Vector3d& hi, double tol = 1e-6) {
  INFO("box " << box.min().transpose() << " .. " << box.max().transpose());
  REQUIRE((box.min() - lo).cwiseAbs().maxCoeff() < tol);
  REQUIRE((box.max() - hi).cwiseAbs().maxCoeff() < tol);
}

// World-frame vertices of every triangle mesh, straight from assimp (node transforms applied
// here), as an independent reference for the loader.
std::map<std::string, Eigen::AlignedBox3d> assimp_bounds(const fs::path& path) {
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_SortByPType);
  REQUIRE(scene != nullptr);
  std::map<std::string, Eigen::AlignedBox3d> out;
  std::function<void(const aiNode*, aiMatrix4x4)> walk = [&](const aiNode* n, aiMatrix4x4 parent) {
    const aiMatrix4x4 w = parent * n->mTransformation;
    for (unsigned k = 0; k < n->mNumMeshes; ++k) {
      const aiMesh* m = scene->mMeshes[n->mMeshes[k]];
      if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
      Eigen::AlignedBox3d& box = out[m->mName.C_Str()];
      for (unsigned f = 0; f < m->mNumFaces; ++f) {
        for (unsigned i = 0; i < m->mFaces[f].mNumIndices; ++i) {
          const aiVector3D p = w * m->mVertices[m->mFaces[f].mIndices[i]];
          box.extend(Eigen::Vector3d(p.x, p.y, p.z));
        }
      }
    }
    for (unsigned c = 0; c < n->mNumChildren; ++c) walk(n->mChildren[c], w);
  };
  walk(scene->mRootNode, aiMatrix4x4());
  return out;
}

}  // namespace

TEST_CASE("the mesh reader's reply decodes to what was sent, and only a whole reply decodes",
          "[world][mesh]") {
  using uavrhc::internal::MeshWireError;
  uavrhc::internal::MeshFileContent sent;
  for (int k = 0; k < 2; ++k) {
    uavrhc::internal::MeshPart p;
    p.node = 3 + k;
    p.node_name = "node" + std::to_string(k);
    p.mesh_name = k == 0 ? "" : std::string(300, 'm');
    p.mesh_id = 7 * k;
    p.material = -1 + k;
    p.world(0, 3) = 12.5 * (k + 1);
    p.world(2, 1) = -0.25;
    for (int v = 0; v < 4 + k; ++v) p.positions.emplace_back(v, -v * 0.5, 1e-300 * v);
    p.triangles = {{0, 1, 2}, {2, 3, -5}};  // indices go as they are: import_mesh checks them
    p.points = k;
    p.lines = 2 * k;
    sent.parts.push_back(p);
  }
  const std::string bytes = uavrhc::internal::encode_mesh_parts(sent);
  std::string refusal;
  const auto got = uavrhc::internal::decode_mesh_reply(bytes, &refusal);
  CHECK(refusal.empty());
  REQUIRE(got.parts.size() == 2);
  for (int k = 0; k < 2; ++k) {
    const auto &a = sent.parts[k], &b = got.parts[k];
    CHECK(a.node == b.node);
    CHECK(a.node_name == b.node_name);
    CHECK(a.mesh_name == b.mesh_name);
    CHECK(a.mesh_id == b.mesh_id);
    CHECK(a.material == b.material);
    CHECK(a.world == b.world);
    CHECK(a.positions == b.positions);
    CHECK(a.triangles == b.triangles);
    CHECK(a.points == b.points);
    CHECK(a.lines == b.lines);
  }
  // Every prefix is cut short, a byte more is trailing garbage.
  int refused = 0;
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    std::string r;
    try {
      uavrhc::internal::decode_mesh_reply(bytes.substr(0, n), &r);
    } catch (const MeshWireError&) {
      ++refused;
    }
  }
  CHECK(refused == static_cast<int>(bytes.size()));
  CHECK_THROWS_AS(uavrhc::internal::decode_mesh_reply(bytes + "x", &refusal), MeshWireError);
  // A count past the end is refused before anything is allocated for it.
  std::string huge = bytes;
  const std::uint64_t parts = std::uint64_t{1} << 60;
  std::memcpy(huge.data() + 5, &parts, sizeof parts);
  CHECK_THROWS_WITH(uavrhc::internal::decode_mesh_reply(huge, &refusal),
                    Catch::Matchers::Contains("count past the end"));
  const auto none = uavrhc::internal::decode_mesh_reply(
      uavrhc::internal::encode_mesh_refusal("no such format"), &refusal);
  CHECK(none.parts.empty());
  CHECK(refusal == "no such format");
}

TEST_CASE("component split separates two disconnected boxes in one OBJ object", "[world][mesh]") {
  const std::string obj =
      obj_objects({{"pair", {aabb(0, 0, 0, 2, 3, 4), aabb(10, 0, 0, 11, 1, 5)}}});
  MeshSource src;
  src.path = write_fixture("pair.obj", obj);
  src.split = SplitMode::kComponent;
  ImportStats stats;
  const std::vector<Building> parts = uavrhc::import_mesh(src, &stats);
  REQUIRE(parts.size() == 2);
  CHECK(parts[0].name == "pair#1");
  CHECK(parts[1].name == "pair#2");
  require_box(parts[0].mesh.bounds(), {0, 0, 0}, {2, 3, 4});
  require_box(parts[1].mesh.bounds(), {10, 0, 0}, {11, 1, 5});
  // Welded by position although every face has its own normal: 8 vertices, 12 triangles.
  CHECK(parts[0].mesh.vertices.size() == 8);
  CHECK(parts[0].mesh.triangles.size() == 12);
  CHECK(stats.triangles == 24);

  src.split = SplitMode::kMesh;
  const std::vector<Building> whole = uavrhc::import_mesh(src, nullptr);
  REQUIRE(whole.size() == 1);
  CHECK(whole[0].name == "pair");
  require_box(whole[0].mesh.bounds(), {0, 0, 0}, {11, 3, 5});
}

TEST_CASE("an L-shaped building is one building with the L's bounds", "[world][mesh]") {
  const std::string obj =
      obj_objects({{"L_house", {aabb(0, 0, 0, 10, 4, 6), aabb(0, 4, 0, 4, 10, 6)}},
                   {"shed", {aabb(20, 20, 0, 22, 23, 2.5)}}});
  MeshSource src;
  src.path = write_fixture("l_house.obj", obj);
  const std::vector<Building> b = uavrhc::import_mesh(src, nullptr);
  REQUIRE(b.size() == 2);
  require_box(find(b, "L_house").mesh.bounds(), {0, 0, 0}, {10, 10, 6});
  require_box(find(b, "shed").mesh.bounds(), {20, 20, 0}, {22, 23, 2.5});

  SECTION("component split keeps the L whole: its two boxes share vertices") {
    src.split = SplitMode::kComponent;
    CHECK(uavrhc::import_mesh(src, nullptr).size() == 2);
  }
  SECTION("include and exclude match object names") {
    src.include = "^L_";
    ImportStats stats;
    const auto only = uavrhc::import_mesh(src, &stats);
    REQUIRE(only.size() == 1);
    CHECK(only[0].name == "L_house");
    CHECK(stats.meshes_filtered == 1);
    src.include.reset();
    src.exclude = "house";
    const auto rest = uavrhc::import_mesh(src, nullptr);
    REQUIRE(rest.size() == 1);
    CHECK(rest[0].name == "shed");
  }
  SECTION("the entry name prefixes several buildings") {
    src.name = "block";
    const auto named = uavrhc::import_mesh(src, nullptr);
    CHECK(named[0].name == "block/L_house");
    CHECK(named[1].name == "block/shed");
  }
}

TEST_CASE("glTF node transforms, primitives, materials and filters", "[world][mesh]") {
  for (const fs::path& path : {gltf_path(), glb_path()}) {
    INFO(path.string());
    MeshSource src;
    src.path = path;
    ImportStats stats;
    const std::vector<Building> b = uavrhc::import_mesh(src, &stats);
    // The cube: rotate +90 deg about z ((x, y) -> (-y, x)), then + (10, 20, 30), then + (100,0,0).
    REQUIRE(b.size() == 2);
    const Building& cube = find(b, "cube");
    require_box(cube.mesh.bounds(), {109, 20, 30}, {110, 21, 31});
    CHECK(cube.mesh.triangles.size() == 12);
    CHECK(cube.mesh.vertices.size() == 8);  // the zero-area triangle's extra vertex is gone
    require_box(find(b, "plane").mesh.bounds(), {0, 0, 0}, {50, 50, 0});
    CHECK(stats.point_primitives == 3);
    CHECK(stats.line_primitives == 2);
    CHECK(stats.degenerate_triangles == 1);
    CHECK(stats.triangles == 14);

    SECTION("materials") {
      src.materials = {0};
      ImportStats s2;
      const auto walls = uavrhc::import_mesh(src, &s2);
      REQUIRE(walls.size() == 1);
      CHECK(walls[0].name == "cube");
      CHECK(s2.meshes_filtered == 1);
    }
    SECTION("node names match too") {
      src.exclude = "^grou";
      const auto kept = uavrhc::import_mesh(src, nullptr);
      REQUIRE(kept.size() == 1);
      CHECK(kept[0].name == "cube");
    }
    SECTION("split by node names buildings after their nodes") {
      src.split = SplitMode::kNode;
      const auto nodes = uavrhc::import_mesh(src, nullptr);
      REQUIRE(nodes.size() == 2);
      CHECK(nodes[0].name == "tower");
      CHECK(nodes[1].name == "ground");
    }
  }
}

TEST_CASE("placement: scale, up axis, origin, rotation and translation", "[world][mesh]") {
  MeshSource src;
  src.path = gltf_path();
  src.materials = {0};
  src.scale = 2.0;
  src.up_axis = 'y';
  src.origin = Eigen::Vector3d(200, 0, 0);
  src.rotate_z_deg = 90;
  src.translate = Eigen::Vector3d(1, 2, 3);
  const auto b = uavrhc::import_mesh(src, nullptr);
  REQUIRE(b.size() == 1);
  // file box [109,110]x[20,21]x[30,31] -> x2 -> [218,220]x[40,42]x[60,62]; y up: (x,y,z) ->
  // (x,-z,y): [218,220]x[-62,-60]x[40,42]; - origin: [18,20]x[-62,-60]x[40,42];
  // R_z(90): (x,y) -> (-y,x): [60,62]x[18,20]; + (1,2,3).
  require_box(b[0].mesh.bounds(), {61, 20, 43}, {63, 22, 45});
}

TEST_CASE("the glTF reader agrees with assimp", "[world][mesh]") {
  // assimp renumbers materials and copies whole shared vertex buffers, but the triangles it
  // gives each named mesh must be ours.
  const auto compare = [](const fs::path& path, const std::vector<int>& materials) {
    MeshSource src;
    src.path = path;
    src.materials = materials;
    const auto ours = uavrhc::import_mesh(src, nullptr);
    const auto ref = assimp_bounds(path);
    REQUIRE_FALSE(ours.empty());
    for (const auto& b : ours) {
      INFO(b.name);
      REQUIRE(ref.count(b.name) == 1);
      require_box(b.mesh.bounds(), ref.at(b.name).min(), ref.at(b.name).max(), 1e-6);
    }
    return ours.size();
  };
  CHECK(compare(gltf_path(), {}) == 2);
  if (!have_cities()) return;
  // Delft: one vertex buffer shared by all 570 meshes; 160 buildings (material 0).
  CHECK(compare(cities_dir() / "delft-centre-lod1" / "delft.gltf", {0}) == 160);
}

TEST_CASE("STL and PLY", "[world][mesh]") {
  SECTION("ASCII STL") {
    std::string stl = "solid tent\n";
    const auto facet = [&](Eigen::Vector3d a, Eigen::Vector3d b, Eigen::Vector3d c) {
      stl += " facet normal 0 0 0\n  outer loop\n";
      for (const auto& v : {a, b, c}) {
        stl += "   vertex " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " +
               std::to_string(v.z()) + "\n";
      }
      stl += "  endloop\n endfacet\n";
    };
    const Eigen::Vector3d p0(0, 0, 0), p1(4, 0, 0), p2(0, 3, 0), p3(0, 0, 2);
    facet(p0, p2, p1);
    facet(p0, p1, p3);
    facet(p1, p2, p3);
    facet(p2, p0, p3);
    stl += "endsolid tent\n";
    MeshSource src;
    src.path = write_fixture("tent.stl", stl);
    src.split = SplitMode::kComponent;
    const auto b = uavrhc::import_mesh(src, nullptr);
    REQUIRE(b.size() == 1);
    CHECK(b[0].mesh.vertices.size() == 4);
    CHECK(b[0].mesh.triangles.size() == 4);
    require_box(b[0].mesh.bounds(), {0, 0, 0}, {4, 3, 2});
  }
  SECTION("binary STL in millimetres") {
    std::string stl(80, ' ');
    const std::uint32_t n = 2;
    stl.append(reinterpret_cast<const char*>(&n), 4);
    const float tris[2][9] = {{0, 0, 0, 1000, 0, 0, 0, 2000, 0}, {0, 0, 0, 0, 2000, 0, 0, 0, 500}};
    for (const auto& t : tris) {
      const float normal[3] = {0, 0, 0};
      stl.append(reinterpret_cast<const char*>(normal), 12);
      stl.append(reinterpret_cast<const char*>(t), 36);
      stl.append(2, '\0');
    }
    MeshSource src;
    src.path = write_fixture("bin.stl", stl);
    src.scale = 0.001;
    const auto b = uavrhc::import_mesh(src, nullptr);
    REQUIRE(b.size() == 1);
    CHECK(b[0].mesh.vertices.size() == 4);  // (0,0,0) and (0,2000,0) are shared
    require_box(b[0].mesh.bounds(), {0, 0, 0}, {1, 2, 0.5});
  }
  SECTION("ASCII PLY with quads") {
    const std::string ply =
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
        "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n3 0 0\n0 2 0\n3 2 0\n0 0 7\n3 0 7\n0 2 7\n3 2 7\n"
        "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";
    MeshSource src;
    src.path = write_fixture("box.ply", ply);
    ImportStats stats;
    const auto b = uavrhc::import_mesh(src, &stats);
    REQUIRE(b.size() == 1);
    CHECK(stats.triangles == 12);
    require_box(b[0].mesh.bounds(), {0, 0, 0}, {3, 2, 7});
  }
}

TEST_CASE("COLLADA units and up axis", "[world][mesh]") {
  // A 100 x 200 x 300 inch box, Z up, under a node translated by (1000, 0, 50) inches.
  std::string pos;
  for (int i = 0; i < 8; ++i) {
    pos += std::to_string((i & 1) ? 100 : 0) + " " + std::to_string((i & 2) ? 200 : 0) + " " +
           std::to_string((i & 4) ? 300 : 0) + " ";
  }
  const std::string dae =
      "<?xml version=\"1.0\"?>\n<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" "
      "version=\"1.4.1\">\n<asset><unit name=\"inch\" meter=\"0.0254\"/><up_axis>Z_UP</up_axis>"
      "</asset>\n<library_geometries><geometry id=\"g\" name=\"g\"><mesh>"
      "<source id=\"p\"><float_array id=\"pa\" count=\"24\">" +
      pos +
      "</float_array>"
      "<technique_common><accessor source=\"#pa\" count=\"8\" stride=\"3\"><param name=\"X\" "
      "type=\"float\"/><param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/>"
      "</accessor></technique_common></source><vertices id=\"v\"><input semantic=\"POSITION\" "
      "source=\"#p\"/></vertices><triangles count=\"12\"><input semantic=\"VERTEX\" source=\"#v\" "
      "offset=\"0\"/><p>0 2 3 0 3 1 4 5 7 4 7 6 0 1 5 0 5 4 2 6 7 2 7 3 0 4 6 0 6 2 1 3 7 1 7 5"
      "</p></triangles></mesh></geometry></library_geometries>\n<library_visual_scenes>"
      "<visual_scene id=\"s\"><node id=\"n\" name=\"block\"><translate>1000 0 50</translate>"
      "<instance_geometry url=\"#g\"/></node></visual_scene></library_visual_scenes>\n"
      "<scene><instance_visual_scene url=\"#s\"/></scene></COLLADA>\n";
  MeshSource src;
  src.path = write_fixture("block.dae", dae);
  const Eigen::Vector3d lo_in(1000, 0, 50);
  const Eigen::Vector3d hi_in(1100, 200, 350);
  SECTION("units: file") {
    src.units_from_file = true;
    const auto b = uavrhc::import_mesh(src, nullptr);
    REQUIRE(b.size() == 1);
    require_box(b[0].mesh.bounds(), lo_in * 0.0254, hi_in * 0.0254);
  }
  SECTION("units: inch gives the same, not the unit twice") {
    src.scale = 0.0254;
    require_box(uavrhc::import_mesh(src, nullptr)[0].mesh.bounds(), lo_in * 0.0254, hi_in * 0.0254);
  }
  SECTION("scale 1 keeps the file's numbers") {
    require_box(uavrhc::import_mesh(src, nullptr)[0].mesh.bounds(), lo_in, hi_in, 1e-4);
  }
  SECTION("units: file on a format without units is an error") {
    MeshSource obj;
    obj.path = write_fixture("nounit.obj", obj_objects({{"a", {aabb(0, 0, 0, 1, 1, 1)}}}));
    obj.units_from_file = true;
    REQUIRE_THROWS_WITH(uavrhc::import_mesh(obj, nullptr), Contains("declares no unit"));
  }
}

TEST_CASE("group merges named parts into buildings", "[world][mesh]") {
  const std::string obj = obj_objects({{"GUID_A_1", {aabb(0, 0, 0, 1, 1, 1)}},
                                       {"GUID_A_2", {aabb(1, 0, 0, 2, 1, 3)}},
                                       {"GUID_B_1", {aabb(5, 5, 0, 6, 6, 1)}},
                                       {"other", {aabb(9, 9, 0, 10, 10, 1)}}});
  MeshSource src;
  src.path = write_fixture("parts.obj", obj);
  src.group = "^GUID_(.*)_[0-9]+$";
  const auto b = uavrhc::import_mesh(src, nullptr);
  REQUIRE(b.size() == 3);
  require_box(find(b, "A").mesh.bounds(), {0, 0, 0}, {2, 1, 3});
  require_box(find(b, "B").mesh.bounds(), {5, 5, 0}, {6, 6, 1});
  find(b, "other");
  src.group = "no capture";
  REQUIRE_THROWS_WITH(uavrhc::import_mesh(src, nullptr), Contains("capture group"));
}

TEST_CASE("missing mesh files name the path", "[world][mesh]") {
  MeshSource src;
  src.path = fixture_dir() / "nope.obj";
  REQUIRE_THROWS_WITH(uavrhc::import_mesh(src, nullptr),
                      Contains("mesh file not found: " + src.path.string()));
  src.path = "/somewhere/shared/data/cities/x/y.gltf";
  REQUIRE_THROWS_WITH(uavrhc::import_mesh(src, nullptr), Contains("y.gltf") &&
                                                             Contains("../shared/data/cities") &&
                                                             Contains("README.txt"));
}

TEST_CASE("real city meshes", "[world][mesh][data]") {
  if (!have_cities()) return;
  SECTION("Fuerth: 111 buildings") {
    MeshSource src;
    src.path = cities_dir() / "fuerth-bavaria-lod2" / "LOD2_4424_5482_solid_local.obj";
    src.origin = Eigen::Vector3d(0, 0, 310);
    const auto b = uavrhc::import_mesh(src, nullptr);
    CHECK(b.size() == 111);
    Eigen::AlignedBox3d all;
    for (const auto& x : b) all.extend(x.mesh.bounds());
    require_box(all, {48.79, 14.69, 0.19}, {252.33, 213.83, 20.28}, 0.01);
  }
  SECTION("Delft: 160 buildings with material 0") {
    MeshSource src;
    src.path = cities_dir() / "delft-centre-lod1" / "delft.gltf";
    src.materials = {0};
    src.origin = Eigen::Vector3d(84600, 447400, 0);
    ImportStats stats;
    const auto b = uavrhc::import_mesh(src, &stats);
    CHECK(b.size() == 160);
    CHECK(stats.meshes_read == 570);
    CHECK(stats.meshes_filtered == 410);
    double max_x = 0.0;
    for (const auto& x : b) max_x = std::max(max_x, x.mesh.bounds().sizes().x());
    CHECK(max_x == Approx(73.2).margin(0.1));  // SOURCE.txt: largest building 73.2 m in x
  }
  SECTION("Den Haag: 844 buildings grouped, 1,990 solids, no terrain") {
    MeshSource src;
    src.path = cities_dir() / "denhaag-01-lod2" / "DenHaag_01.gltf";
    src.scale = 0.001;
    src.exclude = "^tin_";
    ImportStats stats;
    const auto solids = uavrhc::import_mesh(src, &stats);
    CHECK(solids.size() == 1990);
    CHECK(stats.triangles + stats.degenerate_triangles < 41183);  // terrain triangles gone
    src.group = "^GUID_([0-9A-F]{8}(?:-[0-9A-F]{4}){3}-[0-9A-F]{12})_[0-9]+$";
    const auto buildings = uavrhc::import_mesh(src, nullptr);
    CHECK(buildings.size() == 844);
    for (const auto& x : buildings) {
      INFO(x.name);
      REQUIRE(x.mesh.bounds().sizes().head<2>().maxCoeff() < 150.0);
    }
    // Without the filter the terrain is there and spans the tile.
    src.exclude.reset();
    src.group.reset();
    const auto with_terrain = uavrhc::import_mesh(src, nullptr);
    REQUIRE(with_terrain.size() == 1991);
    CHECK(find(with_terrain, "tin_01_Component_1").mesh.bounds().sizes().x() > 600.0);
  }
  SECTION("Gazebo COLLADA buildings: metres, Z up, base at z = 0") {
    struct Expect {
      const char* file;
      double x, y, z;
    };
    // SOURCE.txt's extents, reordered from assimp's Y up to Z up.
    const Expect expect[] = {{"house_1.dae", 11.0, 8.6, 5.1},
                             {"water_tower.dae", 6.2, 6.2, 23.3},
                             {"fire_station.dae", 21.5, 11.9, 11.4},
                             {"law_office.dae", 7.1, 6.3, 13.9}};
    for (const Expect& e : expect) {
      INFO(e.file);
      MeshSource src;
      src.path = cities_dir() / "gazebo-buildings-dae" / e.file;
      src.units_from_file = true;
      const auto b = uavrhc::import_mesh(src, nullptr);
      REQUIRE(b.size() == 1);
      const Eigen::AlignedBox3d box = b[0].mesh.bounds();
      CHECK(box.sizes().x() == Approx(e.x).epsilon(0.05));
      CHECK(box.sizes().y() == Approx(e.y).epsilon(0.05));
      CHECK(box.sizes().z() == Approx(e.z).epsilon(0.05));
      CHECK(std::abs(box.min().z()) < 0.2);
      // Placed near the model origin, not at the unscaled node translation (157 inch ~ 4 m
      // would be fine; 157 m is the bug).
      CHECK(box.center().head<2>().norm() < 5.0);
    }
  }
}
