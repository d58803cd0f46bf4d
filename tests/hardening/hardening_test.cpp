// Issue 13: every hostile input the issue lists, with the smallest input that showed it, read
// by the real parsers; each is a clear Error naming the file, the field and what was expected
// (or, for valid inputs that broke before, the right result).
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "hardening_support.h"
#include "planner/min_steps.h"
#include "planner/scene.h"
#include "world/collision_check.h"
#include "world/error.h"
#include "world/file_io.h"
#include "world/kinematics.h"
#include "world/mesh_import.h"
#include "world/obstacle_boxes.h"
#include "world/trajectory.h"

using hardening::triangle_gltf;
using hardening::write_gltf;
using uavrhc::Error;
using uavrhc::MeshSource;

namespace {

std::vector<uavrhc::Building> import(const fs::path& path) {
  MeshSource src;
  src.path = path;
  return uavrhc::import_mesh(src, nullptr);
}

// A scene of one box building; `patch` is merged into it (JSON merge patch).
std::string scene_text(const json& patch = json::object()) {
  json s = {{"map", {{"min", {0, 0, 0}}, {"max", {100, 100, 50}}}},
            {"buildings", json::array({{{"box", {{"min", {40, 40, 0}}, {"max", {60, 60, 30}}}}}})},
            {"start", {{"position", {10, 10, 5}}}},
            {"goal", {{"position", {90, 90, 5}}}}};
  s.merge_patch(patch);
  return s.dump();
}

uavrhc::Scene parse(const std::string& text, const std::string& name = "s.json") {
  return uavrhc::parse_scene(text, scratch() / name);
}

// An OBJ cube [0,1]^3 (12 triangles); `extra` appended.
std::string obj_cube(const std::string& extra = "") {
  std::string s;
  for (int i = 0; i < 8; ++i) {
    s += "v " + std::to_string(i & 1) + " " + std::to_string((i >> 1) & 1) + " " +
         std::to_string((i >> 2) & 1) + "\n";
  }
  s += extra;
  s += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  return s;
}

}  // namespace

// ---- geometry: NaN vertices -----------------------------------------------------------------

TEST_CASE("an OBJ vertex of NaN is an error at import, naming the file and the vertex",
          "[hardening][mesh]") {
  // One NaN vertex used by a face: it made a cube "collision free" for a path through it.
  const fs::path one = write("nan1.obj", obj_cube("v nan nan nan\nf 1 2 9\n"));
  CHECK_THROWS_WITH(import(one), Contains("nan1.obj") && Contains("vertex") &&
                                     Contains("expected finite numbers"));
  // Sixteen NaN vertices: FCL's AABB tree crashed on them.
  std::string sixteen;
  for (int i = 0; i < 16; ++i) sixteen += "v nan nan nan\n";
  for (int i = 0; i < 14; ++i) {
    sixteen += "f " + std::to_string(9 + i) + " " + std::to_string(10 + i) + " " +
               std::to_string(11 + i) + "\n";
  }
  const fs::path many = write("nan16.obj", obj_cube(sixteen));
  CHECK_THROWS_WITH(import(many), Contains("nan16.obj") && Contains("expected finite numbers"));
  // The same cube without NaN loads: 12 triangles.
  const auto ok = import(write("cube.obj", obj_cube()));
  REQUIRE(ok.size() == 1);
  CHECK(ok[0].mesh.triangles.size() == 12);
}

TEST_CASE("the collision checker refuses NaN vertices before FCL sees them",
          "[hardening][verify]") {
  uavrhc::Building b;
  b.name = "nan-cube";
  b.mesh =
      uavrhc::box_mesh(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)));
  b.mesh.vertices[3] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  CHECK_THROWS_WITH(uavrhc::CollisionChecker({b}),
                    Contains("nan-cube") && Contains("expected finite coordinates"));
}

TEST_CASE("random bytes as an OBJ and a scale that overflows are errors, not an empty city",
          "[hardening][mesh]") {
  std::string noise;
  std::uint32_t x = 12345;
  for (int i = 0; i < 4096; ++i) {
    x = x * 1664525u + 1013904223u;
    noise.push_back(static_cast<char>(x >> 24));
  }
  const fs::path bytes = write("noise.obj", noise);
  // assimp either refuses it or reads no triangle: both name the file, exit 2 in the CLI.
  CHECK_THROWS_WITH(import(bytes), Contains("noise.obj"));
  // scale 1e308 made every triangle "zero-area" (inf coordinates): now a range error.
  write("cube.obj", obj_cube());
  CHECK_THROWS_WITH(
      parse(scene_text({{"buildings", json::array({{{"mesh", "cube.obj"}, {"scale", 1e308}}})}})),
      Contains("s.json") && Contains("/buildings/0/scale") &&
          Contains("expected a number in [1e-06, 1e+06]"));
  // Inside the range, but the file's numbers times the scale leave +-1e7 m: named.
  write("far.obj", "v 0 0 0\nv 1e12 0 0\nv 0 1e12 0\nf 1 2 3\n");
  CHECK_THROWS_WITH(parse(scene_text({{"buildings", json::array({{{"mesh", "far.obj"}}})}})),
                    Contains("far.obj") && Contains("within +-1e+07 m"));
}

// ---- scene JSON: nesting, numbers, null, ranges, names ------------------------------------

TEST_CASE("a scene nested 100,000 deep is refused before the JSON library recurses",
          "[hardening][scene]") {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  CHECK_THROWS_WITH(parse(deep, "deep.json"),
                    Contains("deep.json") && Contains("nest deeper than 64 levels"));
  // In a field, and brackets inside strings do not count.
  json ok = json::parse(scene_text());
  ok["name"] = std::string(500, '[');
  CHECK(parse(ok.dump()).world.name.size() == 500);
}

TEST_CASE("1e400 names the file", "[hardening][scene]") {
  std::string text = scene_text();
  text.replace(text.find("100,100,50"), 10, "100,100,1e400");
  CHECK_THROWS_WITH(parse(text, "big.json"), Contains("big.json") && Contains("not valid JSON"));
}

TEST_CASE("null in an optional field is an error naming the field", "[hardening][scene]") {
  const std::vector<std::pair<json, std::string>> cases = {
      {{{"name", nullptr}}, "/name"},
      {{{"vehicle", {{"radius", nullptr}}}}, "/vehicle/radius"},
      {{{"vehicle", {{"v_max", nullptr}}}}, "/vehicle/v_max"},
      {{{"vehicle", {{"a_max", nullptr}}}}, "/vehicle/a_max"},
      {{{"vehicle", {{"limit_norm", nullptr}}}}, "/vehicle/limit_norm"},
      {{{"vehicle", {{"poly_facets", nullptr}}}}, "/vehicle/poly_facets"},
      {{{"planner", {{"dt", nullptr}}}}, "/planner/dt"},
      {{{"planner", {{"weights", nullptr}}}}, "/planner/weights"},
      {{{"planner", {{"avoidance", nullptr}}}}, "/planner/avoidance"},
      {{{"planner", {{"formulation", nullptr}}}}, "/planner/formulation"},
      {{{"planner", {{"time_limit_s", nullptr}}}}, "/planner/time_limit_s"},
      {{{"planner", {{"max_steps", nullptr}}}}, "/planner/max_steps"},
      {{{"planner", {{"margin", nullptr}}}}, "/planner/margin"},
      {{{"planner", {{"threads", nullptr}}}}, "/planner/threads"},
      {{{"planner", {{"adaptive", nullptr}}}}, "/planner/adaptive"},
      {{{"obstacles", nullptr}}, "/obstacles"},
  };
  for (const auto& [patch, pointer] : cases) {
    // merge_patch deletes keys set to null: build the object by hand.
    json s = json::parse(scene_text());
    for (const auto& [key, value] : patch.items()) {
      if (value.is_null()) {
        s[key] = nullptr;
      } else {
        for (const auto& [k2, v2] : value.items()) s[key][k2] = v2;
      }
    }
    INFO(pointer);
    CHECK_THROWS_WITH(parse(s.dump()),
                      Contains("s.json: " + pointer) && Contains("null is not a value here"));
  }
}

TEST_CASE("numbers outside the README's ranges are errors naming the field", "[hardening][scene]") {
  const std::vector<std::tuple<json, std::string, std::string>> cases = {
      {{{"vehicle", {{"v_max", 1e-3}}}}, "/vehicle/v_max", "[0.01, 1000]"},
      {{{"vehicle", {{"v_max", 1e-320}}}}, "/vehicle/v_max", "[0.01, 1000]"},
      {{{"vehicle", {{"a_max", 1e-320}}}}, "/vehicle/a_max", "[0.01, 1000]"},
      {{{"planner", {{"dt", 1e-320}}}}, "/planner/dt", "[0.001, 100]"},
      {{{"planner", {{"weights", {{"a", 1e308}}}}}}, "/planner/weights/a", "[0, 1e+06]"},
      {{{"planner", {{"weights", {{"b", 1e308}}}}}}, "/planner/weights/b", "[0, 1e+06]"},
      {{{"planner", {{"threads", 1000}}}}, "/planner/threads", "[1, 64]"},
      {{{"planner", {{"max_steps", 1000000}}}}, "/planner/max_steps", "[1, 10000]"},
      {{{"planner", {{"relative_gap", 5}}}}, "/planner/relative_gap", "[0, 1]"},
      {{{"start", {{"position", {1e7, 0, 0}}}}}, "/start/position/0", "[-1e+06, 1e+06]"},
      {{{"start", {{"velocity", {1e4, 0, 0}}}}}, "/start/velocity/0", "[-1000, 1000]"},
  };
  for (const auto& [patch, pointer, range] : cases) {
    INFO(pointer);
    CHECK_THROWS_WITH(parse(scene_text(patch)), Contains("s.json: " + pointer) && Contains(range));
  }
}

TEST_CASE("long names and patterns are refused before std::regex sees them",
          "[hardening][scene][mesh]") {
  // A mesh name of 30,000 characters with exclude ".*b": std::regex recursed per character and
  // overflowed the stack (20,000 passed).
  json doc = triangle_gltf("long.bin");
  doc["meshes"][0]["name"] = std::string(30000, 'a');
  write_gltf("long", doc);
  for (const char* key : {"include", "exclude", "group"}) {
    INFO(key);
    const std::string pattern = std::string(key) == "group" ? "(.*)b" : ".*b";
    CHECK_THROWS_WITH(
        parse(scene_text({{"buildings", json::array({{{"mesh", "long.gltf"}, {key, pattern}}})}})),
        Contains("long.gltf") && Contains("/meshes/0/name") &&
            Contains("at most 1024 characters, got 30000"));
  }
  // Through assimp (an OBJ object name): aiString keeps at most 1024 characters itself.
  write("longname.obj", "o " + std::string(30000, 'a') + "\n" + obj_cube());
  const auto named = import(scratch() / "longname.obj");
  REQUIRE(named.size() == 1);
  CHECK(named[0].name.size() <= 1024);
  CHECK_THROWS_WITH(
      parse(scene_text({{"buildings", json::array({{{"mesh", "long.gltf"},
                                                    {"include", std::string(300, 'a')}}})}})),
      Contains("/buildings/0/include") && Contains("at most 256 characters"));
}

// ---- glTF: every offset, stride, length, count; the node graph ----------------------------

namespace {

std::string gltf_error(const json& doc, const std::string& buffer = hardening::triangle_buffer()) {
  static int n = 0;
  const std::string name = "g" + std::to_string(++n);
  const fs::path path = write_gltf(name, doc, buffer);
  try {
    import(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("the minimal glTF of the tests reads as one triangle", "[hardening][gltf]") {
  const auto b = import(write_gltf("valid", triangle_gltf("valid.bin")));
  REQUIRE(b.size() == 1);
  CHECK(b[0].name == "m");
  CHECK(b[0].mesh.triangles.size() == 1);
}

TEST_CASE("glTF accessors are checked against their buffer views without overflow",
          "[hardening][gltf]") {
  json doc = triangle_gltf("g.bin");
  // count 2^62: offset + stride * (count - 1) + size wrapped and the read left the buffer.
  doc["accessors"][1]["count"] = 4611686018427387904ull;
  CHECK_THAT(gltf_error(doc), Contains("/accessors/1/count") && Contains("expected an integer in"));
  doc["accessors"][1]["count"] = 1000000;
  CHECK_THAT(gltf_error(doc), Contains("/accessors/1:") && Contains("runs past the end of "
                                                                    "bufferView 1"));
  // A uint32 index of 4e9.
  std::string bytes = hardening::triangle_buffer();
  const std::uint32_t big = 4000000000u;
  std::memcpy(bytes.data() + 40, &big, 4);
  CHECK_THAT(gltf_error(triangle_gltf("g.bin"), bytes),
             Contains("/meshes/0/primitives/0/indices") && Contains("index 1 is 4000000000"));
  // Negative byteOffset (-36): accepted before, with invalid reads.
  doc = triangle_gltf("g.bin");
  doc["bufferViews"][1]["byteOffset"] = -36;
  CHECK_THAT(gltf_error(doc),
             Contains("/bufferViews/1/byteOffset") && Contains("expected an integer in [0,"));
  doc = triangle_gltf("g.bin");
  doc["accessors"][0]["byteOffset"] = -12;
  CHECK_THAT(gltf_error(doc), Contains("/accessors/0/byteOffset"));
  // byteStride 0, 1, 11, 13 (and one too small for a VEC3 of floats).
  for (int stride : {0, 1, 11, 13, 256}) {
    doc = triangle_gltf("g.bin");
    doc["bufferViews"][0]["byteStride"] = stride;
    INFO(stride);
    CHECK_THAT(gltf_error(doc), Contains("/bufferViews/0/byteStride"));
  }
  doc = triangle_gltf("g.bin");
  doc["bufferViews"][0]["byteStride"] = 8;
  CHECK_THAT(gltf_error(doc), Contains("/accessors/0") && Contains("smaller than its element"));
  // bufferView.byteLength past its buffer; buffer.byteLength past its file.
  doc = triangle_gltf("g.bin");
  doc["bufferViews"][1]["byteLength"] = 13;
  CHECK_THAT(gltf_error(doc), Contains("/bufferViews/1") && Contains("past the end of buffer 0"));
  doc = triangle_gltf("g.bin");
  doc["buffers"][0]["byteLength"] = 49;
  CHECK_THAT(gltf_error(doc), Contains("/buffers/0/byteLength") && Contains("holds 48 bytes"));
  // Wrong types: named, never a raw JSON-library exception.
  doc = triangle_gltf("g.bin");
  doc["accessors"][0]["count"] = "three";
  const std::string e = gltf_error(doc);
  CHECK_THAT(e, Contains("/accessors/0/count"));
  CHECK_THAT(e, !Contains("json.exception"));
  doc = triangle_gltf("g.bin");
  doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7;
  CHECK_THAT(gltf_error(doc),
             Contains("/meshes/0/primitives/0/attributes/POSITION") && Contains("[0, 1]"));
}

TEST_CASE("a bogus sparse accessor is an error, not a file handed to assimp", "[hardening][gltf]") {
  json doc = triangle_gltf("g.bin");
  doc["extensionsRequired"] = json::array({"KHR_draco_mesh_compression"});
  doc["accessors"][0]["sparse"] = {
      {"count", 2},
      {"indices", {{"bufferView", 1}, {"byteOffset", 1000000}, {"componentType", 5125}}},
      {"values", {{"bufferView", 0}}}};
  CHECK_THAT(gltf_error(doc), Contains("/accessors/0/sparse/indices") && Contains("run past"));
  doc["accessors"][0]["sparse"]["indices"]["byteOffset"] = 0;
  doc["accessors"][0]["sparse"]["count"] = 3;
  // Indices 0, 1, 2 and 3 values of 12 bytes in bufferView 0: valid, so it goes to assimp,
  // which reads it.
  CHECK(gltf_error(doc) == "no error");
  doc["accessors"][0]["sparse"]["count"] = 4;
  CHECK_THAT(gltf_error(doc), Contains("/accessors/0/sparse/count"));
}

TEST_CASE("glTF node graphs: trees only, each node once, depth limited", "[hardening][gltf]") {
  // A DAG of 2^30 paths (nodes 2k and 2k+1 both have children 2k+2 and 2k+3): hung before.
  json doc = triangle_gltf("g.bin");
  doc["nodes"] = json::array();
  for (int i = 0; i < 62; ++i) {
    json n = {{"mesh", 0}};
    if (i + 3 < 62) {
      const int base = (i / 2) * 2 + 2;
      n["children"] = json::array({base, base + 1});
    }
    doc["nodes"].push_back(n);
  }
  doc["scenes"] = json::array({{{"nodes", json::array({0, 1})}}});
  CHECK_THAT(gltf_error(doc), Contains("/nodes/1/children/0") && Contains("already a child"));
  // A cycle.
  doc = triangle_gltf("g.bin");
  doc["nodes"] = json::array({{{"mesh", 0}, {"children", {1}}}, {{"children", {0}}}});
  doc.erase("scenes");
  doc.erase("scene");
  CHECK_THAT(gltf_error(doc), Contains("cycle"));
  // An acyclic chain 300 deep was rejected as "a cycle?": it reads, one instance per node.
  const auto chain = [](int depth) {
    json d = triangle_gltf("g.bin");
    d["nodes"] = json::array();
    for (int i = 0; i < depth; ++i) {
      json n = {{"mesh", 0}, {"name", "n" + std::to_string(i)}, {"translation", {1, 0, 0}}};
      if (i + 1 < depth) n["children"] = json::array({i + 1});
      d["nodes"].push_back(n);
    }
    d["meshes"][0].erase("name");
    return d;
  };
  const auto b = import(write_gltf("chain300", chain(300)));
  REQUIRE(b.size() == 300);
  // Node i is translated by i + 1 along x.
  CHECK(b.back().mesh.bounds().min().x() == Approx(300.0));
  CHECK_THAT(gltf_error(chain(1100)), Contains("deeper than 1024 levels"));
}

// ---- non-regular files -------------------------------------------------------------------

TEST_CASE("a FIFO as scene, mesh or buffer file is refused before it is opened",
          "[hardening][files]") {
  const fs::path fifo = scratch() / "fifo";
  fs::remove(fifo);
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THROWS_WITH(uavrhc::load_scene(fifo), Contains("fifo") && Contains("not a regular file"));
  CHECK_THROWS_WITH(uavrhc::read_trajectory_csv(fifo), Contains("not a regular file"));
  MeshSource src;
  src.path = fifo;
  CHECK_THROWS_WITH(uavrhc::import_mesh(src, nullptr), Contains("not a regular file"));
  json doc = triangle_gltf("fifo");
  const fs::path gltf = write("fifo_buffer.gltf", doc.dump());
  CHECK_THROWS_WITH(import(gltf), Contains("/buffers/0/uri") && Contains("not a regular file"));
  CHECK_THROWS_WITH(uavrhc::read_trajectory_csv("/dev/zero"), Contains("not a regular file"));
}

// ---- trajectories ---------------------------------------------------------------------------

TEST_CASE("trajectory CSV: a UTF-8 BOM is read, numbers beyond the ranges are errors",
          "[hardening][trajectory]") {
  const std::string header = "k,t,x,y,z,vx,vy,vz,ax,ay,az\n";
  const fs::path bom = write("bom.csv", "\xEF\xBB\xBF" + header + "0,0,1,2,3,0,0,0,0,0,0\n");
  CHECK(uavrhc::read_trajectory_csv(bom).samples.size() == 1);
  const fs::path fast = write(
      "fast.csv", header + "0,0,0,50,10,1e18,0,0,0,0,0\n" + "1,1,1e18,50,10,1e18,0,0,0,0,0\n");
  CHECK_THROWS_WITH(uavrhc::read_trajectory_csv(fast),
                    Contains("fast.csv: line 2: column 'vx'") && Contains("[-10000, 10000]"));
  const fs::path nan = write("nan.csv", header + "0,0,nan,0,0,0,0,0,0,0,0\n");
  CHECK_THROWS_WITH(uavrhc::read_trajectory_csv(nan),
                    Contains("column 'x'") && Contains("expected a finite number"));
  const fs::path big_k = write("k.csv", header + "1e300,0,0,0,0,0,0,0,0,0,0\n");
  CHECK_THROWS_WITH(uavrhc::read_trajectory_csv(big_k), Contains("column 'k': expected 0"));
}

TEST_CASE("verify reports a trajectory that leaves the map or the speed limit",
          "[hardening][verify]") {
  // A 100 m wall across x = 50; a straight flight through it at 5,000 m/s (inside the CSV
  // ranges): the verdict is a collision, and outside the limits.
  uavrhc::Building wall;
  wall.name = "wall";
  wall.mesh = uavrhc::box_mesh(
      Eigen::AlignedBox3d(Eigen::Vector3d(49, 0, 0), Eigen::Vector3d(51, 100, 100)));
  const uavrhc::CollisionChecker checker({wall});
  uavrhc::Trajectory t;
  t.dt = 1.0;
  for (int k = 0; k < 2; ++k) {
    uavrhc::TrajectorySample s;
    s.k = k;
    s.t = k;
    s.position = Eigen::Vector3d(-2000 + 5000.0 * k, 50, 10);
    s.velocity = Eigen::Vector3d(5000, 0, 0);
    t.samples.push_back(s);
  }
  uavrhc::VerificationOptions vo;
  vo.radius = 0.5;
  const uavrhc::FlightLimits limits{
      Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(100, 100, 50)), 10.0, false};
  const auto verify = [&](const uavrhc::Trajectory& traj) {
    uavrhc::VerificationReport report = checker.verify(traj, vo);
    uavrhc::check_flight_limits(traj, limits, &report);
    return report;
  };
  const uavrhc::VerificationReport r = verify(t);
  CHECK_FALSE(r.collision_free);
  CHECK_FALSE(r.within_limits);
  CHECK_THAT(r.limit_violation, Contains("speed 5000 m/s at step 0"));
  // Within the speed limit but leaving the map at the second sample.
  for (auto& s : t.samples) s.velocity.x() = 10;
  t.samples[0].position = Eigen::Vector3d(95, 50, 10);
  t.samples[1].position = Eigen::Vector3d(105, 50, 10);
  const uavrhc::VerificationReport out = verify(t);
  CHECK(out.collision_free);
  CHECK_FALSE(out.within_limits);
  CHECK_THAT(out.limit_violation, Contains("leaves the map at step 0") && Contains("x 95 .. 105"));
  // 1e18 m/s (the case): beyond what the checker can decide, an error.
  for (auto& s : t.samples) s.velocity.x() = 1e18;
  CHECK_THROWS_WITH(checker.verify(t, vo), Contains("beyond"));
  // The parabola may bulge out of the map by |a| dt^2 / 8 between samples on the floor
  // (the planner's constraints hold at the samples), and no further.
  t.samples[0].position = Eigen::Vector3d(10, 50, 0);
  t.samples[0].velocity = Eigen::Vector3d(0, 0, -1);
  t.samples[0].acceleration = Eigen::Vector3d(0, 0, 2);
  t.samples[1].position = Eigen::Vector3d(10, 50, 0);
  t.samples[1].velocity = Eigen::Vector3d(0, 0, 1);
  CHECK(verify(t).within_limits);     // dips to -0.25 = -|a| dt^2 / 8
  t.samples[1].position.z() = -0.01;  // a sample below the floor
  t.samples[1].velocity.z() = 0.98;
  t.samples[0].acceleration.z() = 1.98;
  t.samples[0].velocity.z() = -1.0;
  const uavrhc::VerificationReport below = verify(t);
  CHECK_FALSE(below.within_limits);
  CHECK_THAT(below.limit_violation, Contains("leaves the map at step"));
}

// ---- cheap checks before planning -------------------------------------------------------

TEST_CASE("start and goal velocities above v_max are named correctly before any planning",
          "[hardening][query]") {
  uavrhc::Scene scene = parse(scene_text({{"start", {{"velocity", {20, 0, 0}}}}}));
  const uavrhc::ObstacleSet boxes = uavrhc::extract_obstacles(scene);
  CHECK_THROWS_WITH(uavrhc::validate_query(scene, boxes),
                    Contains("s.json: /start/velocity") && Contains("above /vehicle/v_max = 10"));
  scene = parse(scene_text({{"goal", {{"velocity", {0, 0, -11}}}}}));
  CHECK_THROWS_WITH(uavrhc::validate_query(scene, boxes),
                    Contains("/goal/velocity") && Contains("above /vehicle/v_max"));
}

TEST_CASE("a goal beyond max_steps is found by the kinematic bound, before any LP",
          "[hardening][query]") {
  // 9e5 m away at v_max 10, dt 1: at least 90,000 steps, against max_steps 200.
  uavrhc::Scene scene =
      parse(scene_text({{"map", {{"min", {-1e6, -1e6, 0}}, {"max", {1e6, 1e6, 50}}}},
                        {"goal", {{"position", {9e5, 10, 5}}}}}));
  const uavrhc::ObstacleSet boxes = uavrhc::extract_obstacles(scene);
  CHECK_THROWS_WITH(uavrhc::validate_query(scene, boxes),
                    Contains("/goal") && Contains("more than /planner/max_steps = 200"));
  CHECK_THROWS_WITH(uavrhc::minimum_steps(scene), Contains("max_steps = 200"));
}

TEST_CASE("the kinematic step bound never exceeds M_min (closed form and the LP scan)",
          "[hardening][query]") {
  // From rest to rest over d on one axis, v_max 10, a_max 5, dt 1: M_min by the LP scan.
  int compared = 0;
  for (double d : {1.0, 7.0, 33.0, 80.0, 150.0}) {
    for (double a_max : {0.5, 5.0}) {
      uavrhc::State from, to;
      to.position = Eigen::Vector3d(d, 0, 0);
      uavrhc::Vehicle v;
      v.v_max = 10;
      v.a_max = a_max;
      const Eigen::AlignedBox3d map(Eigen::Vector3d(-10, -10, -10), Eigen::Vector3d(200, 10, 10));
      const int bound = uavrhc::steps_lower_bound(from, to, v, 1.0, 1000);
      const int m_min = uavrhc::minimum_steps_between(from, to, v, 1.0, map, 1000);
      INFO("d " << d << " a_max " << a_max);
      CHECK(bound <= m_min);
      CHECK(bound >= static_cast<int>(std::ceil(d / 10.0)));
      ++compared;
    }
  }
  CHECK(compared == 10);
}

// ---- interrupted runs, solver failures --------------------------------------------------

TEST_CASE("SIGTERM during a write leaves no temporary file", "[hardening][files]") {
  const fs::path target = scratch() / "big.bin";
  bool saw_temp = false;
  for (int attempt = 0; attempt < 6 && !saw_temp; ++attempt) {
    const std::size_t bytes = std::size_t{32} << (20 + attempt);  // 32 MB, 64 MB, ...
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      uavrhc::remove_temporary_files_on_signal();
      uavrhc::write_file_atomically(target, std::string(bytes, 'x'));
      ::_exit(0);
    }
    const fs::path temp = target.string() + ".tmp" + std::to_string(pid);
    int status = 0;
    for (;;) {
      if (fs::exists(temp)) {
        saw_temp = true;
        ::kill(pid, SIGTERM);
        break;
      }
      if (::waitpid(pid, &status, WNOHANG) == pid) break;  // finished before we saw it
      ::usleep(100);
    }
    if (saw_temp) {
      REQUIRE(::waitpid(pid, &status, 0) == pid);
      CHECK(WIFSIGNALED(status));
      CHECK(WTERMSIG(status) == SIGTERM);
      CHECK_FALSE(fs::exists(temp));
    }
  }
  CHECK(saw_temp);  // the signal did land during a write
}

TEST_CASE("fuzz finding: a PLY header without end_header is an error, not an endless loop",
          "[hardening][mesh][fuzz]") {
  // tests/fuzz/corpus/assimp/regression_ply_no_end_header (assimp_fuzz: assimp 5.2's PLY
  // reader never returned); its first byte picks the format in the harness.
  std::string bytes = uavrhc::read_file(std::string(UAVRHC_SOURCE_DIR) +
                                        "/tests/fuzz/corpus/assimp/regression_ply_no_end_header");
  REQUIRE(bytes.size() > 1);
  const fs::path ply = write("no_end_header.ply", bytes.substr(1));
  CHECK_THROWS_WITH(import(ply), Contains("no_end_header.ply") && Contains("end_header"));
  // The same header with end_header reads as one triangle.
  const std::string good = bytes.substr(1).replace(bytes.find("eUnd_header") - 1, 11, "end_header");
  const auto b = import(write("good.ply", good));
  REQUIRE(b.size() == 1);
  CHECK(b[0].mesh.triangles.size() == 1);
}

TEST_CASE("fuzz finding: a PLY face shorter than its count is an error, not an assimp abort",
          "[hardening][mesh][fuzz]") {
  // tests/data/fuzz_findings/assimp_ply_short_face_abort (assimp_fuzz: assimp 5.2 aborted in
  // its Triangulate step); the first byte picks the format in the harness.
  const std::string bytes = uavrhc::read_file(
      std::string(UAVRHC_SOURCE_DIR) + "/tests/data/fuzz_findings/assimp_ply_short_face_abort");
  REQUIRE(bytes.size() > 1);
  CHECK_THROWS_WITH(import(write("short_face.ply", bytes.substr(1))),
                    Contains("short_face.ply") && Contains("PLY"));
  // The second finding: a misspelt header keyword (assimp aborted the same way).
  const std::string bad = uavrhc::read_file(
      std::string(UAVRHC_SOURCE_DIR) + "/tests/data/fuzz_findings/assimp_ply_bad_header_abort");
  REQUIRE(bad.size() > 1);
  CHECK_THROWS_WITH(import(write("bad_header.ply", bad.substr(1))),
                    Contains("PLY header line 5 \"proper1ty float y\""));
  // A face index past the vertices, too; a well-formed file reads.
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n";
  CHECK_THROWS_WITH(import(write("far_index.ply", header + "3 0 1 7\n")),
                    Contains("index 7 is not below the 3 vertices"));
  CHECK(import(write("ok.ply", header + "3 0 1 2\n")).size() == 1);
}

TEST_CASE(
    "fuzz finding: a face index past the vertices from assimp is an error, not a read "
    "out of bounds",
    "[hardening][mesh][fuzz]") {
  // tests/fuzz/corpus/assimp/regression_ply_face_index_out_of_range (assimp_fuzz under ASan: a
  // heap-buffer-overflow in import_mesh). Its header's second property is garbled, so the
  // ASCII PLY pre-check does not read it, and assimp 5.2 hands on the face "3 0 1 3" of three
  // vertices as it is. Every reader's triangles are now checked against their vertices.
  const std::string bytes =
      uavrhc::read_file(std::string(UAVRHC_SOURCE_DIR) +
                        "/tests/fuzz/corpus/assimp/regression_ply_face_index_out_of_range");
  REQUIRE(bytes.size() > 1);
  const std::string text = bytes.substr(1);
  REQUIRE(text.find("3 0 1 3") != std::string::npos);
  // The PLY header grammar now names the garbled line first; named .bin, the file skips the
  // pre-checks that go by extension, assimp reads it by its content, and the index check holds.
  CHECK_THROWS_WITH(import(write("index_past.ply", text)),
                    Contains("index_past.ply: PLY header line 5"));
  CHECK_THROWS_WITH(import(write("index_past.bin", text)),
                    Contains("index_past.bin") && Contains("uses vertex 3") &&
                        Contains("expected an index in [0, 3)"));
}

TEST_CASE("fuzz finding: a COLLADA array without a count is an error, not an assimp crash",
          "[hardening][mesh][fuzz]") {
  // tests/fuzz/corpus/assimp/regression_dae_array_without_count (assimp_fuzz: assimp 5.2's
  // COLLADA reader dereferenced a null pointer, SEGV); its first byte picks the format.
  std::string bytes =
      uavrhc::read_file(std::string(UAVRHC_SOURCE_DIR) +
                        "/tests/fuzz/corpus/assimp/regression_dae_array_without_count");
  REQUIRE(bytes.size() > 1);
  const std::string text = bytes.substr(1);
  REQUIRE(text.find("cound=\"9\"") != std::string::npos);
  const fs::path dae = write("array_without_count.dae", text);
  CHECK_THROWS_WITH(import(dae), Contains("array_without_count.dae") && Contains("line 5") &&
                                     Contains("without a count attribute"));
  // The same file with its count reads as one triangle.
  std::string good = text;
  good.replace(good.find("cound=\"9\""), 9, "count=\"9\"");
  const auto b = import(write("array_with_count.dae", good));
  REQUIRE(b.size() == 1);
  CHECK(b[0].mesh.triangles.size() == 1);
}

TEST_CASE("fuzz finding: a PLY header assimp half-reads is an error, not an endless loop",
          "[hardening][mesh][fuzz]") {
  // tests/data/fuzz_findings/assimp_ply_half_read_header_loop (assimp_fuzz: assimp 5.2's PLY
  // reader never returned on "format ascii 1.0delemen..."); the first byte picks the format.
  const std::string text =
      hardening::fuzz_mesh_file("tests/data/fuzz_findings/assimp_ply_half_read_header_loop");
  REQUIRE(text.find("format ascii 1.0delemen") != std::string::npos);
  // "end_header1": the header's last line is not "end_header".
  CHECK_THROWS_WITH(import(write("half_read.ply", text)),
                    Contains("half_read.ply") && Contains("end_header"));
  // With that line fixed, the header's grammar names the format line.
  std::string fixed = text;
  fixed.replace(fixed.find("end_header1"), 11, "end_header\n1");
  CHECK_THROWS_WITH(
      import(write("half_read_format.ply", fixed)),
      Contains("half_read_format.ply: PLY header line 2") && Contains("binary_little_endian"));
  // Each line of the grammar: a good header reads, each bad line is named.
  const std::string vertex =
      "element vertex 3\nproperty float x\nproperty float y\n"
      "property float z\n";
  const std::string face = "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string body = "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  CHECK(import(write("grammar_ok.ply", "ply\nformat ascii 1.0\ncomment c\n" + vertex + face + body))
            .size() == 1);
  CHECK_THROWS_WITH(import(write("no_format.ply", "ply\n" + vertex + face + body)),
                    Contains("no format line"));
  CHECK_THROWS_WITH(
      import(write("bad_type.ply", "ply\nformat ascii 1.0\n" + vertex +
                                       "element face 1\nproperty list uchar integer idx\n" + body)),
      Contains("PLY header line 8") && Contains("property list TYPE TYPE NAME"));
  CHECK_THROWS_WITH(
      import(write("huge_count.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999\n" + body)),
      Contains("PLY header line 3") && Contains("up to 2^32"));
  // An element with a huge count and no properties has nothing in the body: the walk skips it
  // (it turned 2^32 empty times before), and the file answers within the reader's limit, read
  // or refused.
  ::setenv("UAVRHC_MESH_READER_TIMEOUT_S", "5", 1);
  const auto started = std::chrono::steady_clock::now();
  try {
    import(write("empty_element.ply", "ply\nformat ascii 1.0\n" + vertex +
                                          "element nothing 4294967296\n" + face + body));
  } catch (const Error& e) {
    CHECK_THAT(e.what(), Contains("empty_element.ply"));
  }
  ::unsetenv("UAVRHC_MESH_READER_TIMEOUT_S");
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() < 30.0);
}

TEST_CASE("a mesh file that crashes or hangs assimp is an error naming the file",
          "[hardening][mesh]") {
  // assimp picks its reader by the file's content as well as its extension: the COLLADA text
  // that made assimp 5.2 dereference a null pointer (regression_dae_array_without_count) named
  // .xml, and the PLY header it loops on named .bin, pass the pre-checks that go by extension
  // and reach assimp itself. assimp runs in the mesh reader process: its crash and its endless
  // loop end that process, and import_mesh reports them.
  const std::string dae =
      hardening::fuzz_mesh_file("tests/fuzz/corpus/assimp/regression_dae_array_without_count");
  const fs::path crash = write("array_without_count.xml", dae);
  // A signal in a Release build; under ASan its report and exit status 1.
  CHECK_THROWS_WITH(
      import(crash),
      Contains("array_without_count.xml: assimp cannot read it: its reader process") &&
          (Contains("killed by signal 11") || Contains("exited with status 1")) &&
          Contains("malformed"));
  // The same file with its count attribute reads.
  std::string good = dae;
  good.replace(good.find("cound=\"9\""), 9, "count=\"9\"");
  CHECK(import(write("array_with_count.xml", good)).size() == 1);

  const fs::path loop =
      write("half_read_header.bin",
            hardening::fuzz_mesh_file("tests/data/fuzz_findings/assimp_ply_half_read_header_loop"));
  ::setenv("UAVRHC_MESH_READER_TIMEOUT_S", "1", 1);
  const auto start = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(import(loop), Contains("half_read_header.bin") &&
                                      Contains("ran past its 1 s limit (killed)") &&
                                      Contains("UAVRHC_MESH_READER_TIMEOUT_S"));
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(waited >= 1.0);
  CHECK(waited < 30.0);  // killed at the limit, not left to loop (this is a bound, not a timing)
  ::setenv("UAVRHC_MESH_READER_TIMEOUT_S", "soon", 1);
  CHECK_THROWS_WITH(import(write("cube.obj", obj_cube())),
                    Contains("UAVRHC_MESH_READER_TIMEOUT_S is \"soon\": expected seconds"));
  ::unsetenv("UAVRHC_MESH_READER_TIMEOUT_S");

  // A reader that cannot start or fails is named too.
  ::setenv("UAVRHC_MESH_READER", "/nonexistent/uavrhc-mesh-reader", 1);
  CHECK_THROWS_WITH(
      import(write("cube.obj", obj_cube())),
      Contains("cube.obj") && Contains("cannot start /nonexistent/uavrhc-mesh-reader"));
  ::setenv("UAVRHC_MESH_READER", "/bin/false", 1);
  CHECK_THROWS_WITH(import(write("cube.obj", obj_cube())), Contains("exited with status 1"));
  ::unsetenv("UAVRHC_MESH_READER");
  CHECK(import(write("cube.obj", obj_cube())).size() == 1);
}
