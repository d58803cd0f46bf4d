// Issue 13 end to end: the uavrhc program on hostile inputs; exit status and message.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hardening_support.h"
#include "shell.h"
#include "world/file_io.h"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using hardening::scratch;
using hardening::write;
using nlohmann::json;

namespace {

using CliResult = uavrhc::test::ShellResult;

// Runs the program (killed after 60 s so that a regression fails instead of hanging the suite).
CliResult run_cli(const std::string& args) {
  return uavrhc::test::shell("timeout -s KILL 60 " + std::string(UAVRHC_EXE) + " " + args,
                             scratch());
}

// A 100 m wall across x in [49, 51] in a 100 x 100 x 50 map.
fs::path wall_scene(const json& patch = json::object()) {
  json s = {
      {"map", {{"min", {0, 0, 0}}, {"max", {100, 100, 50}}}},
      {"buildings",
       json::array({{{"name", "wall"}, {"box", {{"min", {49, 0, 0}}, {"max", {51, 100, 100}}}}}})},
      {"start", {{"position", {10, 50, 10}}}},
      {"goal", {{"position", {90, 50, 10}}}},
      {"planner", {{"time_limit_s", 5}}}};
  s.merge_patch(patch);
  static int n = 0;
  return write("scene" + std::to_string(++n) + ".json", s.dump());
}

const std::string kHeader = "k,t,x,y,z,vx,vy,vz,ax,ay,az\n";

}  // namespace

TEST_CASE("verify: 1e18 m/s through a wall is bad input, not collision free",
          "[hardening][cli][verify]") {
  const fs::path csv = write(
      "fast.csv", kHeader + "0,0,0,50,10,1e18,0,0,0,0,0\n" + "1,1,1e18,50,10,1e18,0,0,0,0,0\n");
  const CliResult r = run_cli("verify " + wall_scene().string() + " " + csv.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("fast.csv: line 2: column 'vx'") && Contains("[-10000, 10000]"));
  CHECK_THAT(r.out, !Contains("collision free"));
}

TEST_CASE("verify: a trajectory over the speed limit or out of the map exits 1",
          "[hardening][cli][verify]") {
  // 20 m/s (v_max 10) above the wall's top? The wall is 100 m high, the map 50: it goes round
  // the wall's end instead, at y = 105, outside the map; and over the speed limit.
  const fs::path fast =
      write("fast20.csv", kHeader + "0,0,10,50,10,20,0,0,0,0,0\n" + "1,1,30,50,10,20,0,0,0,0,0\n");
  CliResult r = run_cli("verify " + wall_scene().string() + " " + fast.string());
  CHECK(r.status == 1);
  CHECK_THAT(r.out, Contains("OUTSIDE THE LIMITS: speed 20 m/s at step 0"));
  CHECK_THAT(r.out, !Contains("collision free"));
  const fs::path out =
      write("out.csv", kHeader + "0,0,45,99,10,0,5,0,0,0,0\n" + "1,1,45,104,10,0,5,0,0,0,0\n");
  r = run_cli("verify " + wall_scene().string() + " " + out.string());
  CHECK(r.status == 1);
  CHECK_THAT(r.out, Contains("leaves the map at step 0") && Contains("no building contact"));
  // The same flight inside the map: collision free, exit 0 (the check is not vacuous).
  const fs::path in =
      write("in.csv", kHeader + "0,0,45,90,10,0,5,0,0,0,0\n" + "1,1,45,95,10,0,5,0,0,0,0\n");
  r = run_cli("verify " + wall_scene().string() + " " + in.string());
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Contains("collision free"));
}

TEST_CASE("verify: an OBJ cube with a NaN vertex is bad input (it hid the cube)",
          "[hardening][cli][verify]") {
  std::string cube;
  for (int i = 0; i < 8; ++i) {
    cube += "v " + std::to_string(40 + 20 * (i & 1)) + " " +
            std::to_string(40 + 20 * ((i >> 1) & 1)) + " " + std::to_string(30 * ((i >> 2) & 1)) +
            "\n";
  }
  cube += "v nan nan nan\n";
  cube += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\nf 1 2 9\n";
  write("nancube.obj", cube);
  const fs::path scene = wall_scene({{"buildings", json::array({{{"mesh", "nancube.obj"}}})}});
  const fs::path csv =
      write("through.csv", kHeader + "0,0,10,50,10,10,0,0,0,0,0\n" + "1,1,20,50,10,10,0,0,0,0,0\n" +
                               "2,2,30,50,10,10,0,0,0,0,0\n" + "3,3,40,50,10,10,0,0,0,0,0\n" +
                               "4,4,50,50,10,10,0,0,0,0,0\n");
  const CliResult r = run_cli("verify " + scene.string() + " " + csv.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("nancube.obj") && Contains("expected finite numbers"));
}

TEST_CASE("command-line numbers are parsed strictly", "[hardening][cli]") {
  const std::string scene = wall_scene().string();
  const fs::path out = scratch() / "never";
  for (const std::string bad : {"--time-limit nan", "--time-limit 1e9", "--time-limit 5x",
                                "--threads 1000", "--max-steps 0"}) {
    INFO(bad);
    const CliResult r = run_cli("run " + scene + " " + bad + " --no-render --out " + out.string());
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains(bad.substr(0, bad.find(' '))));
  }
  for (const std::string size :
       {"4294968896x1200", "1600x1200junk", "1600x", "x1200", "+1600x1200", "1600x8"}) {
    INFO(size);
    const CliResult r =
        run_cli("render " + scene + " --size " + size + " --out " + (out / "x.png").string());
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains("--size: expected WIDTHxHEIGHT"));
  }
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("run: bad limits and start velocities are named before planning",
          "[hardening][cli][run]") {
  const fs::path out = scratch() / "never";
  // Above v_max: took 80 s and blamed the goal.
  CliResult r = run_cli("run " + wall_scene({{"start", {{"velocity", {12, 0, 0}}}}}).string() +
                        " --strategy fixed --horizon 5 --no-render --out " + out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("/start/velocity") && Contains("above /vehicle/v_max = 10"));
  // v_max 1e-3: the M_min scan ran 590 s.
  r = run_cli("run " + wall_scene({{"vehicle", {{"v_max", 1e-3}}}}).string() +
              " --strategy fixed --horizon 5 --no-render --out " + out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("/vehicle/v_max: expected a number in [0.01, 1000]"));
  // A goal the kinematics cannot reach within max_steps: from rest at a_max 0.01 m/s^2 the
  // 80 m need at least 127 steps (0.005 m^2 per step^2).
  r = run_cli(
      "run " +
      wall_scene({{"vehicle", {{"a_max", 0.01}}}, {"planner", {{"max_steps", 100}}}}).string() +
      " --strategy fixed --horizon 5 --no-render --out " + out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("/goal") && Contains("more than /planner/max_steps = 100"));
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("glTF errors name the file and the field, never the JSON library",
          "[hardening][cli][gltf]") {
  json doc = hardening::triangle_gltf("t.bin");
  doc["nodes"][0]["mesh"] = "zero";
  hardening::write_gltf("typed", doc);
  const fs::path scene = wall_scene({{"buildings", json::array({{{"mesh", "typed.gltf"}}})}});
  const CliResult r = run_cli("boxes " + scene.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("typed.gltf: /nodes/0/mesh: expected an integer"));
  CHECK_THAT(r.err, !Contains("internal error") && !Contains("json.exception"));
}

TEST_CASE("run: a mesh that crashes assimp exits 2 naming the scene and the file",
          "[hardening][cli][mesh]") {
  // The COLLADA text that made assimp 5.2 dereference a null pointer, named .xml (assimp reads
  // it by its content): the crash ends the mesh reader process, not uavrhc.
  write("crashes_assimp.xml",
        hardening::fuzz_mesh_file("tests/fuzz/corpus/assimp/regression_dae_array_without_count"));
  const fs::path scene =
      wall_scene({{"buildings", json::array({{{"mesh", "crashes_assimp.xml"}}})}});
  const fs::path out = scratch() / "crash_run";
  const CliResult r = run_cli("run " + scene.string() + " --no-render --out " + out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains(scene.string() + ": /buildings/0/mesh: ") &&
                        Contains("crashes_assimp.xml: assimp cannot read it"));
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("one run owns its output folder", "[hardening][cli][run]") {
  const fs::path dir = scratch() / "owned";
  const uavrhc::FolderLock held(dir);  // as if another run were writing there
  const CliResult r =
      run_cli("run " + wall_scene().string() +
              " --strategy fixed --horizon 8 --no-render --quiet --out " + dir.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("another uavrhc run is writing into this output folder"));
  CHECK_FALSE(fs::exists(dir / "trajectory.csv"));
  CHECK_FALSE(fs::exists(dir / "summary.json"));
}

TEST_CASE("run: a solver worker killed during a solve is a solver failure, exit 1",
          "[hardening][cli][run][solver]") {
  const std::string scene = std::string(UAVRHC_SCENES_DIR) + "/paper_scene_one.json";
  const std::string args = "run " + scene +
                           " --strategy fixed --horizon 8 --no-render --no-viewer"
                           " --quiet --out ";
  // The control: the same run without the crash reaches the goal (exit 0).
  const CliResult ok = run_cli(args + (scratch() / "worker_ok").string());
  CHECK(ok.status == 0);
  CHECK(ok.err.empty());
  // The worker's test hook: it kills itself (SIGKILL) on its N-th model (every new worker
  // counts again). N = 1: the first solve (the M_min pre-flight) fails.
  ::setenv("UAVRHC_SOLVER_WORKER_TEST_KILL_AT", "1", 1);
  const CliResult first = run_cli(args + (scratch() / "worker_killed_1").string());
  CHECK(first.status == 1);
  CHECK_THAT(first.err, Contains("solver failure") && Contains("killed by signal 9"));
  // N = 4: past the pre-flight (3 solves), a solve in flight fails (the run falls back and
  // may even arrive: still exit 1, and steps.csv shows the error).
  // N = 6: a solve with a MIP start (the shifted plan) fails: not retried cold, reported.
  for (const char* n : {"4", "6"}) {
    CAPTURE(n);
    ::setenv("UAVRHC_SOLVER_WORKER_TEST_KILL_AT", n, 1);
    const std::string folder = std::string("worker_killed_") + n;
    const CliResult later = run_cli(args + (scratch() / folder).string());
    ::unsetenv("UAVRHC_SOLVER_WORKER_TEST_KILL_AT");
    CHECK(later.status == 1);
    CHECK_THAT(later.err, Contains("solver failure") && Contains("status error"));
    const std::string steps = uavrhc::read_file(scratch() / folder / "steps.csv");
    CHECK_THAT(steps, Contains(",error,"));
  }
}
