// Issue 13 end to end: the uavrhc program on hostile inputs; exit status and message.
#include <fmt/format.h>
#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hardening_support.h"
#include "shell.h"
#include "world/file_io.h"

namespace {

using CliResult = uavrhc::test::ShellResult;

CliResult run_cli(const std::string& args) {
  return hardening::run_killed_after_60s(UAVRHC_EXE, args);
}

// One building `box` in a 100 x 100 x 50 map, from (10, 50, 10) to (90, 50, 10).
json box_scene(const json& box) {
  return {{"map", {{"min", {0, 0, 0}}, {"max", {100, 100, 50}}}},
          {"buildings", json::array({box})},
          {"start", {{"position", {10, 50, 10}}}},
          {"goal", {{"position", {90, 50, 10}}}},
          {"planner", {{"time_limit_s", 5}}}};
}

// A 100 m wall across x in [49, 51].
fs::path wall_scene(const json& patch = json::object()) {
  json s = box_scene({{"name", "wall"}, {"box", {{"min", {49, 0, 0}}, {"max", {51, 100, 100}}}}});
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

// ---- Issue 34: the second round (bounds, names, outputs) ----

namespace {

using uavrhc::test::quoted;

// A block in the middle: fixed N = 8 flies round it in 10 steps.
json block_scene() {
  return box_scene({{"name", "block"}, {"box", {{"min", {45, 45, 0}}, {"max", {55, 55, 30}}}}});
}

// Every entry of `dir` but the lock (what a run left behind).
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename() != ".uavrhc.lock") out.push_back(e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("run and compare: horizons bounded by the scene's max_steps, each taken once",
          "[hardening][cli][horizon]") {
  const fs::path scene = write("block.json", block_scene().dump());
  const fs::path out = scratch() / "horizon_never";
  // 2147483647: an internal error (vector max_size); 1e6: bad_alloc after 21 s; 10,000 hung.
  for (const char* n : {"2147483647", "1000000", "10000", "201"}) {
    CAPTURE(n);
    const CliResult r = run_cli("run " + scene.string() + " --strategy fixed --horizon " + n +
                                " --no-render --out " + out.string());
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains(std::string("--horizon: expected an integer in [1, 200]") +
                               " (at most 1000 and at most the scene's planner.max_steps = 200)"));
  }
  // The scene's own max_steps is the bound (1000 at most).
  CliResult r =
      run_cli("run " + scene.string() +
              " --strategy fixed --horizon 60 --max-steps 50 --no-render --out " + out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--horizon: expected an integer in [1, 50]"));
  r = run_cli("run " + scene.string() +
              " --strategy fixed --horizon 1001 --max-steps 5000 --no-render --out " +
              out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--horizon: expected an integer in [1, 1000]"));
  // Duplicates overwrote one fixed_N5 folder but listed three rows.
  r = run_cli("compare " + scene.string() + " --horizons 5,8,5 --no-render --out " + out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--horizons: 5 is listed twice"));
  // 1,000 entries hung.
  std::string many;
  for (int n = 1; n <= 1000; ++n) many += (n > 1 ? "," : "") + std::to_string(n % 200 + 1);
  r = run_cli("compare " + scene.string() + " --horizons " + many + " --no-render --out " +
              out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--horizons: 1000 horizons: expected at most 20"));
  r = run_cli("compare " + scene.string() + " --horizons 5,300 --no-render --out " + out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--horizons: expected an integer in [1, 200]") && Contains("got 300"));
  CHECK(entries(out).empty());
}

TEST_CASE("names that are not UTF-8 are refused before anything is written",
          "[hardening][cli][utf8]") {
  const fs::path scene = write("utf8_block.json", block_scene().dump());
  // A scene file named with Latin-1 bytes, a --title, a folder: each "internal error:
  // [json.exception.type_error.316]", exit 1; `run` left trajectory.csv and steps.csv.
  const fs::path latin = write("caf\xe9_scene.json", block_scene().dump());
  const fs::path out = scratch() / "utf8_out";
  CliResult r = run_cli("run " + quoted(latin.string()) +
                        " --strategy fixed --horizon 8 --no-render --out " + out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("argument 2 of the command line") && Contains("caf\\xE9_scene.json") &&
                        Contains("is not valid UTF-8 (byte 0xE9"));
  r = run_cli("boxes " + quoted(latin.string()) + " --json");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("is not valid UTF-8") && !Contains("json.exception"));
  CHECK(r.out.empty());
  r = run_cli("view " + scene.string() + " --title " + quoted("bad\xff title") + " --out " +
              (out / "v.html").string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--title: its value: 'bad\\xFF title' is not valid UTF-8"));
  r = run_cli("run " + scene.string() + " --strategy fixed --horizon 8 --no-render --out " +
              quoted((scratch() / "out\xc3").string()));
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--out: its value") && Contains("is not valid UTF-8"));
  CHECK_FALSE(fs::exists(out));
  // A name inside a mesh file (an OBJ object in Latin-1) is the same rule: named by the scene
  // file, the building's entry and the mesh.
  std::string cube = "o caf\xe9\n";
  for (int i = 0; i < 8; ++i) {
    cube += fmt::format("v {} {} {}\n", 45 + 10 * (i & 1), 45 + 10 * ((i >> 1) & 1),
                        30 * ((i >> 2) & 1));
  }
  cube += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  write("latin_named.obj", cube);
  json named = block_scene();
  named["buildings"] = json::array({{{"mesh", "latin_named.obj"}, {"split", "node"}}});
  const fs::path named_scene = write("latin_named.json", named.dump());
  r = run_cli("boxes " + named_scene.string() + " --json");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains(named_scene.string() + ": /buildings/0: the name of a building") &&
                        Contains("is not valid UTF-8"));
  CHECK(r.out.empty());
  r = run_cli("run " + named_scene.string() + " --strategy fixed --horizon 8 --no-render --out " +
              out.string());
  CHECK(r.status == 2);
  CHECK_FALSE(fs::exists(out / "trajectory.csv"));
}

TEST_CASE("run: every output is checked before planning, a failed write after it is exit 1",
          "[hardening][cli][outputs]") {
  const fs::path scene = write("outputs_block.json", block_scene().dump());
  const std::string args = " --strategy fixed --horizon 8 --no-render --out ";
  // viewer.html a folder: exit 2 after trajectory.csv, steps.csv and summary.json were written.
  const fs::path taken = scratch() / "viewer_is_a_folder";
  fs::create_directories(taken / "viewer.html");
  CliResult r = run_cli("run " + scene.string() + args + taken.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains((taken / "viewer.html").string() + ": is a folder, where the viewer"));
  CHECK(entries(taken) == std::vector<std::string>{"viewer.html"});
  // The same for compare's strategy folders and tables.
  const fs::path compare_taken = scratch() / "compare_taken";
  write("compare_taken/fixed_N5", "a file where a folder goes");
  r = run_cli("compare " + scene.string() + " --horizons 5,8 --no-render --no-viewer --out " +
              compare_taken.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains((compare_taken / "fixed_N5").string() + ": is not a folder"));
  CHECK(entries(compare_taken) == std::vector<std::string>{"fixed_N5"});
  // A write that fails once results exist (here the viewer's temporary file is a folder:
  // `exec` keeps the shell's pid, which names it): exit 1 naming the file, not bad input.
  const fs::path late = scratch() / "late_failure";
  fs::create_directories(late);
  r = uavrhc::test::shell("mkdir " + late.string() + "/viewer.html.tmp$$ && exec " +
                              std::string(UAVRHC_EXE) + " run " + scene.string() + args +
                              late.string(),
                          scratch());
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("uavrhc: output failed: writing " + (late / "viewer.html").string()));
  CHECK(json::parse(uavrhc::read_file(late / "summary.json"))["reached"] == true);
  // A valid mesh 5e6 m away: the viewer refused its span (exit 2) after the results were
  // written; now its layer has a coarser grid and the run succeeds.
  write("far.obj", "v 5000000 0 0\nv 5000010 0 0\nv 5000000 10 5\nf 1 2 3\n");
  json far = block_scene();
  far["buildings"].push_back({{"mesh", "far.obj"}});
  const fs::path far_scene = write("far_block.json", far.dump());
  const fs::path far_out = scratch() / "far_out";
  r = run_cli("run " + far_scene.string() + args + far_out.string());
  CHECK(r.status == 0);
  CHECK(r.err.empty());
  const std::string html = uavrhc::read_file(far_out / "viewer.html");
  CHECK_THAT(html, Contains("\"quantum\":0.008,"));
}

TEST_CASE("a dangling .uavrhc.lock link is refused, never followed", "[hardening][cli][lock]") {
  const fs::path dir = scratch() / "dangling_lock";
  fs::create_directories(dir);
  const fs::path target = scratch() / "created_by_the_lock";
  fs::create_symlink(target, dir / ".uavrhc.lock");
  const CliResult r =
      run_cli("run " + write("lock_block.json", block_scene().dump()).string() +
              " --strategy fixed --horizon 8 --no-render --no-viewer --out " + dir.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains((dir / ".uavrhc.lock").string() +
                             ": cannot create the lock file: it is a symbolic link"));
  CHECK_FALSE(fs::exists(fs::symlink_status(target)));
  CHECK_FALSE(fs::exists(dir / "trajectory.csv"));
}

TEST_CASE("the viewer has a cap: past it, exit 2 before planning with --no-viewer as the way",
          "[hardening][cli][viewer]") {
  // 200,002 triangles in a binary STL (a strip of slivers on a roof): 97 MB of viewer for 10^6.
  const std::uint32_t n = 200002;
  std::string stl(80, '\0');
  stl.append(reinterpret_cast<const char*>(&n), 4);
  for (std::uint32_t i = 0; i < n; ++i) {
    const float x = 45.0f + 10.0f * static_cast<float>(i) / n, dx = 10.0f / n;
    const float t[12] = {0, 0, 1, x, 45, 30, x + dx, 45, 30, x, 55, 30};
    stl.append(reinterpret_cast<const char*>(t), sizeof t);
    stl.append(2, '\0');
  }
  write("many.stl", stl);
  json many = block_scene();
  many["buildings"].push_back({{"mesh", "many.stl"}});
  const fs::path scene = write("many_block.json", many.dump());
  const fs::path out = scratch() / "capped";
  CliResult r = run_cli("run " + scene.string() +
                        " --strategy fixed --horizon 8 --no-render --quiet --out " + out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("has 200014 triangles (buildings and terrain): more than the "
                             "viewer's 200000") &&
                        Contains("--no-viewer"));
  CHECK(entries(out).empty());
  r = run_cli("run " + scene.string() +
              " --strategy fixed --horizon 8 --no-render --no-viewer --quiet --out " +
              out.string());
  CHECK(r.status == 0);
  CHECK(entries(out) == std::vector<std::string>{"steps.csv", "summary.json", "trajectory.csv"});
}
