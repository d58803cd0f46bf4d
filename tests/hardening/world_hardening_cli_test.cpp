// Issue 34, the world's items end to end: the uavrhc program's exit status and message.
#include <catch2/catch.hpp>
#include <fstream>
#include <string>

#include "hardening_support.h"
#include "shell.h"

namespace {

uavrhc::test::ShellResult run_cli(const std::string& args) {
  return hardening::run_killed_after_60s(UAVRHC_EXE, args);
}

fs::path scene_file(const std::string& name, const json& scene) {
  return write(name + ".json", scene.dump());
}

json base_scene(const json& buildings, const json& patch = json::object()) {
  json s = {{"map", {{"min", {0, 0, 0}}, {"max", {100, 100, 30}}}},
            {"buildings", buildings},
            {"start", {{"position", {10, 50, 10}}}},
            {"goal", {{"position", {90, 50, 10}}}},
            {"planner", {{"time_limit_s", 5}}}};
  s.merge_patch(patch);
  return s;
}

}  // namespace

TEST_CASE("boxes: a footprint cover past its column cap exits 2 naming the field and the cap",
          "[hardening][cli][cover]") {
  // 150 x 150 m at 0.1 m ran past 400 s and 1 GB.
  const json box = {{"name", "big"}, {"box", {{"min", {10, 10, 0}}, {"max", {160, 160, 10}}}}};
  const json s = base_scene(json::array({box}),
                            {{"map", {{"max", {170, 170, 30}}}},
                             {"start", {{"position", {5, 5, 5}}}},
                             {"goal", {{"position", {165, 165, 5}}}},
                             {"obstacles", {{"cover", "footprint"}, {"max_error_m", 0.1}}}});
  const auto r = run_cli("boxes " + scene_file("fine", s).string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("fine.json: /obstacles/max_error_m: building 'big'") &&
                        Contains("more than the cap of 2e+06 columns") &&
                        Contains("at least 0.213 m"));
}

TEST_CASE("boxes: terrain over a +-1e6 m map exits 2 naming the cell field and the cap",
          "[hardening][cli][terrain]") {
  write("ground.obj", "v -1e6 -1e6 1\nv 1e6 -1e6 1\nv -1e6 1e6 1\nf 1 2 3\n");
  const json s = base_scene(json::array({{{"mesh", "ground.obj"}, {"terrain", true}}}),
                            {{"map", {{"min", {-1e6, -1e6, 0}}, {"max", {1e6, 1e6, 50}}}}});
  const auto r = run_cli("boxes " + scene_file("ground", s).string());
  CHECK(r.status == 2);  // "internal error: std::bad_alloc", exit 1, before
  CHECK_THAT(r.err,
             Contains("ground.json: /obstacles/terrain_cell_m") && Contains("(at most 2.5e+07)"));
}

namespace {

// The OBJ cube [40, 60]^2 x [0, 20] without its west wall's upper north triangle.
fs::path holed_cube() {
  return write("holed.obj",
               "v 40 40 0\nv 60 40 0\nv 60 60 0\nv 40 60 0\nv 40 40 20\nv 60 40 20\nv 60 60 20\n"
               "v 40 60 20\nf 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\n"
               "f 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\n");
}

}  // namespace

TEST_CASE("boxes: a NUL in a mesh path exits 2 naming the field", "[hardening][cli][mesh]") {
  holed_cube();
  const json s = base_scene(json::array({{{"mesh", std::string("holed.obj\0.txt", 14)}}}));
  const auto r = run_cli("boxes " + scene_file("nul", s).string());
  CHECK(r.status == 2);  // read holed.obj before
  CHECK_THAT(r.err, Contains("nul.json: /buildings/0/mesh: the mesh path has a NUL character"));
}

namespace {

const std::string kHeader = "k,t,x,y,z,vx,vy,vz,ax,ay,az\n";

}  // namespace

TEST_CASE("verify: into a cube through a missing wall triangle is a collision and says why",
          "[hardening][cli][verify]") {
  holed_cube();
  const fs::path scene =
      scene_file("holed", base_scene(json::array({{{"mesh", "holed.obj"}, {"name", "cube"}}})));
  // East at y = 55, z = 15 from x = 30: through the hole, 10 m into the cube.
  const fs::path into =
      write("into.csv", kHeader + "0,0,30,55,15,10,0,0,0,0,0\n1,1,40,55,15,10,0,0,0,0,0\n" +
                            "2,2,50,55,15,10,0,0,0,0,0\n");
  auto r = run_cli("verify " + scene.string() + " " + into.string());
  CHECK(r.status == 1);  // "collision free; min clearance 2.5 m", exit 0, before
  CHECK_THAT(r.out, Contains("COLLISION: first contact at step 0") &&
                        Contains("(inside the building: under its open surface)") &&
                        Contains("1 open surface (the volume under its triangles)"));
  // Beside it (4.5 m north of the cube): collision free, with the same note.
  const fs::path beside =
      write("beside.csv", kHeader + "0,0,30,65,15,10,0,0,0,0,0\n1,1,40,65,15,10,0,0,0,0,0\n" +
                              "2,2,50,65,15,10,0,0,0,0,0\n");
  r = run_cli("verify " + scene.string() + " " + beside.string());
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Contains("collision free; min clearance 4.500 m") && Contains("near 'cube'"));
}

TEST_CASE("verify: a tangent trajectory reports clearance 0 near the wall",
          "[hardening][cli][verify]") {
  const json wall = {{"name", "wall"}, {"box", {{"min", {49, 0, 0}}, {"max", {51, 100, 100}}}}};
  const fs::path scene = scene_file("wall", base_scene(json::array({wall})));
  const fs::path csv =
      write("tangent.csv", kHeader + "0,0,48.5,10,10,0,5,0,0,0,0\n1,1,48.5,15,10,0,5,0,0,0,0\n" +
                               "2,2,48.5,20,10,0,5,0,0,0,0\n");
  const auto r = run_cli("verify " + scene.string() + " " + csv.string());
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Contains("collision free; min clearance 0.000 m") && Contains("near 'wall'"));
  CHECK_THAT(r.out, !Contains("-0.500") && !Contains("near ''"));
}

TEST_CASE("verify: a trajectory past the row cap exits 2 naming the line and the cap",
          "[hardening][cli][verify]") {
  const json wall = {{"name", "wall"}, {"box", {{"min", {49, 0, 0}}, {"max", {51, 100, 100}}}}};
  const fs::path scene = scene_file("rows", base_scene(json::array({wall})));
  std::string rows = kHeader;
  for (int k = 0; k <= 100000; ++k) {
    rows += std::to_string(k) + "," + std::to_string(k) + ",10,50,10,0,0,0,0,0,0\n";
  }
  const auto r = run_cli("verify " + scene.string() + " " + write("long.csv", rows).string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("long.csv: line 100002: expected at most 100000 rows"));
}

TEST_CASE("run: the summary says how the buildings' solids were read", "[hardening][cli][verify]") {
  holed_cube();
  const fs::path scene =
      scene_file("holed_run", base_scene(json::array({{{"mesh", "holed.obj"}, {"name", "cube"}}})));
  const fs::path out = scratch() / "holed_run_out";
  const auto r = run_cli("run " + scene.string() + " --strategy fixed --horizon 8 --no-render " +
                         "--no-viewer --out " + out.string());
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Contains("verified collision free") &&
                        Contains("1 open surface (the volume under its triangles)"));
  std::ifstream in(out / "summary.json");
  const json summary = json::parse(in);
  CHECK(summary["verification"]["solids"] == json({{"winding", 0}, {"parity", 0}, {"open", 1}}));
}
