// End-to-end: runs the real uavrhc program on real scenes, with the real solver.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "planner/scene.h"
#include "planner/scene_limits.h"
#include "shell.h"
#include "world/file_io.h"
#include "world/trajectory.h"

namespace fs = std::filesystem;

namespace {

using CliResult = uavrhc::test::ShellResult;

const fs::path& scratch() {
  static const fs::path dir = uavrhc::test::make_scratch("uavrhc_cli_test");
  return dir;
}

CliResult run_cli(const std::string& args) {
  return uavrhc::test::shell(std::string(UAVRHC_EXE) + " " + args, scratch());
}

std::string scene(const std::string& name) { return std::string(UAVRHC_SCENES_DIR) + "/" + name; }

// The paper's cost (PAPER.md section 5), recomputed here from the CSV: a * sum_{k=1..M}
// ||x_k - x_f||_1 + b * sum_{k=0..M-1} ||u_k||_1.
double cost_from_csv(const uavrhc::Trajectory& t, const Eigen::Vector3d& goal, double a, double b) {
  double cost = 0.0;
  for (std::size_t k = 0; k < t.samples.size(); ++k) {
    const auto& s = t.samples[k];
    if (k >= 1) cost += a * ((s.position - goal).lpNorm<1>() + s.velocity.lpNorm<1>());
    if (k + 1 < t.samples.size()) cost += b * s.acceleration.lpNorm<1>();
  }
  return cost;
}

}  // namespace

TEST_CASE("boxes --json prints the planner's boxes", "[app][cli]") {
  const CliResult r = run_cli("boxes " + scene("paper_scene_one.json") + " --json");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["boxes"].size() == 6);
  // segments avoidance: radius 0.5 + a_max dt^2 / 8 = 0.625.
  CHECK(j["inflation_m"].get<double>() == Approx(1.125));
  for (const auto& b : j["boxes"]) {
    for (int i = 0; i < 3; ++i) {
      const double raw_lo = b["raw"]["min"][i], inf_lo = b["inflated"]["min"][i];
      CHECK(raw_lo - inf_lo == Approx(1.125));
    }
    // Boxes standing on the floor reach below it so the vehicle cannot pass under them.
    CHECK(b["raw"]["min"][2].get<double>() < 0.0);
  }
  const CliResult table = run_cli("boxes " + scene("paper_scene_one.json"));
  REQUIRE(table.status == 0);
  CHECK_THAT(table.out, Catch::Contains("| buildings | triangles | boxes"));
}

TEST_CASE("bad input exits 2 with the file and the field, and writes nothing",
          "[app][cli][errors]") {
  const fs::path bad = scratch() / "bad.json";
  uavrhc::write_file_atomically(bad, R"({"map": {"min": [0,0,0], "max": [10,10,10]},
    "vehicle": {"v_max": "ten"}, "start": {"position": [1,1,1]}, "goal": {"position": [9,9,9]}})");
  const fs::path out = scratch() / "bad_out";
  const CliResult r = run_cli("run " + bad.string() + " --out " + out.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains(bad.string() +
                                    ": /vehicle/v_max: expected a number in [0.01, 1000], got "
                                    "\"ten\""));
  CHECK(!fs::exists(out));

  CHECK(run_cli("run " + scene("paper_scene_one.json") + " --strategy fixed --horizon 0 --out " +
                out.string())
            .status == 2);
  CHECK(!fs::exists(out));
  CHECK(run_cli("run no_such_scene.json").status == 2);
  const CliResult unknown =
      run_cli("run " + scene("paper_scene_one.json") + " --strategy adaptiv --out " + out.string());
  CHECK(unknown.status == 2);
  CHECK_THAT(unknown.err, Catch::Contains("unknown strategy 'adaptiv': expected one of full, "
                                          "fixed, adaptive, fuel, realtime"));
  CHECK(!fs::exists(out));
  CHECK(run_cli("frobnicate").status == 2);
  CHECK(run_cli("compare " + scene("paper_scene_one.json") + " --horizons 5,x").status == 2);
}

TEST_CASE("the options that override scene fields take the scene table's ranges",
          "[app][cli][errors]") {
  // {option, the field it overrides}: past either end of the field's range is a usage error
  // naming the range, and the help shows it.
  const std::vector<std::pair<std::string, uavrhc::FieldRange<double>>> number_options = {
      {"--time-limit", uavrhc::scene_limits::kTimeLimit}};
  const std::vector<std::pair<std::string, uavrhc::FieldRange<int>>> integer_options = {
      {"--max-steps", uavrhc::scene_limits::kMaxSteps},
      {"--n-ref", uavrhc::scene_limits::kNRef},
      {"--threads", uavrhc::scene_limits::kThreads}};
  std::vector<std::tuple<std::string, double, double>> options;
  for (const auto& [flag, f] : number_options) options.emplace_back(flag, f.lo, f.hi);
  for (const auto& [flag, f] : integer_options) options.emplace_back(flag, f.lo, f.hi);
  const CliResult run_help = run_cli("run --help"), compare_help = run_cli("compare --help");
  const fs::path out = scratch() / "override_out";
  for (const auto& [flag, lo, hi] : options) {
    std::ostringstream range;
    range << "[" << lo << ", " << hi << "]";  // %g, as the messages print them
    INFO(flag << " " << range.str());
    CHECK_THAT(run_help.out, Catch::Contains(flag) && Catch::Contains(":in " + range.str()));
    CHECK_THAT(compare_help.out, Catch::Contains(flag) && Catch::Contains(":in " + range.str()));
    for (const double bad : {lo - 1, hi + 1}) {
      std::ostringstream value;
      value << bad;
      const CliResult r = run_cli("run " + scene("paper_scene_one.json") + " " + flag + " " +
                                  value.str() + " --out " + out.string());
      CHECK(r.status == 2);
      CHECK_THAT(r.err, Catch::Contains(flag + ": expected a number in " + range.str()));
    }
  }
  CHECK(!fs::exists(out));
}

TEST_CASE("run writes trajectory.csv, steps.csv and summary.json as docs/outputs.md specifies",
          "[app][cli][run]") {
  const fs::path out = scratch() / "run_fixed8";
  const CliResult r = run_cli("run " + scene("paper_scene_one.json") +
                              " --strategy fixed --horizon 8 --no-render --out " + out.string());
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  const auto traj = uavrhc::read_trajectory_csv(out / "trajectory.csv");
  std::ifstream steps(out / "steps.csv");
  std::string header;
  std::getline(steps, header);
  CHECK(header.rfind("k,horizon,obstacles,binaries,constraints,status,objective,solve_s,nodes",
                     0) == 0);
  const auto summary = nlohmann::json::parse(uavrhc::read_file(out / "summary.json"));
  for (const char* key :
       {"scene", "strategy", "horizon", "reached", "arrival_step", "cost", "solves",
        "total_solve_s", "mean_solve_s", "max_solve_s", "m_star", "verification"}) {
    INFO(key);
    CHECK(summary.contains(key));
  }
  CHECK(summary["strategy"] == "fixed");
  CHECK(summary["horizon"] == 8);
  CHECK(summary["reached"] == true);
  CHECK(summary["arrival_step"].get<int>() == traj.steps());
  CHECK(summary["verification"]["collision_free"] == true);
  CHECK(summary["verification"]["min_clearance_m"].get<double>() >= 0.0);
  CHECK(summary["verification"]["violations"].empty());
  // The cost in summary.json is the executed trajectory's cost, recomputed independently here.
  CHECK(summary["cost"].get<double>() ==
        Approx(cost_from_csv(traj, {98, 50, 10}, 1.0, 0.01)).epsilon(1e-9));
  // The last state is the goal (within the default tolerances).
  CHECK((traj.samples.back().position - Eigen::Vector3d(98, 50, 10)).cwiseAbs().maxCoeff() <=
        0.01 + 1e-9);

  SECTION("verify accepts the written trajectory and rejects a corrupted one") {
    const CliResult ok = run_cli("verify " + scene("paper_scene_one.json") + " " +
                                 (out / "trajectory.csv").string());
    CHECK(ok.status == 0);
    CHECK_THAT(ok.out, Catch::Contains("collision free"));
    std::string text = uavrhc::read_file(out / "trajectory.csv");
    text.replace(text.find("\n1,"), 3, "\n7,");
    const fs::path broken = scratch() / "broken.csv";
    uavrhc::write_file_atomically(broken, text);
    const CliResult bad =
        run_cli("verify " + scene("paper_scene_one.json") + " " + broken.string());
    CHECK(bad.status == 2);
    CHECK_THAT(bad.err, Catch::Contains("line 3"));
  }
}

TEST_CASE("verify exits 1 on a trajectory through a building and names it", "[app][cli][verify]") {
  // Straight through the scene's first building, north-bound at constant velocity, at half its
  // height: a collision whatever the layout.
  const uavrhc::Scene sc = uavrhc::load_scene(scene("paper_scene_one.json"));
  const Eigen::AlignedBox3d box = sc.world.buildings.at(0).mesh.bounds();
  const Eigen::Vector3d c = box.center();
  const double half = box.sizes().y() / 2 + 6.0;
  uavrhc::Trajectory t;
  t.dt = 1.0;
  for (int k = 0; k <= 4; ++k) {
    uavrhc::TrajectorySample s;
    s.k = k;
    s.t = k;
    s.position = {c.x(), c.y() - half + k * half / 2, c.z()};
    s.velocity = {0, half / 2, 0};
    t.samples.push_back(s);
  }
  const fs::path file = scratch() / "through_b1.csv";
  uavrhc::write_trajectory_csv(file, t);
  const CliResult r = run_cli("verify " + scene("paper_scene_one.json") + " " + file.string());
  CHECK(r.status == 1);
  CHECK_THAT(r.out, Catch::Contains("COLLISION") && Catch::Contains(sc.world.buildings[0].name));
}

TEST_CASE("an unreachable goal ends as not reached with exit 1", "[app][cli][run]") {
  // The goal sits in a closed courtyard: four walls from the floor to the ceiling.
  const fs::path file = scratch() / "walled.json";
  uavrhc::write_file_atomically(file, R"({
    "map": {"min": [0, 0, 0], "max": [60, 60, 20]},
    "buildings": [
      {"name": "s", "box": {"min": [30, 28, 0], "max": [50, 30, 20]}},
      {"name": "n", "box": {"min": [30, 50, 0], "max": [50, 52, 20]}},
      {"name": "w", "box": {"min": [28, 28, 0], "max": [30, 52, 20]}},
      {"name": "e", "box": {"min": [50, 28, 0], "max": [52, 52, 20]}}],
    "start": {"position": [5, 5, 5]},
    "goal": {"position": [40, 40, 5]},
    "planner": {"max_steps": 30, "time_limit_s": 5}
  })");
  const fs::path out = scratch() / "walled_out";
  const CliResult r = run_cli("run " + file.string() +
                              " --strategy fixed --horizon 5 --no-render --out " + out.string());
  INFO(r.out << r.err);
  CHECK(r.status == 1);
  const auto summary = nlohmann::json::parse(uavrhc::read_file(out / "summary.json"));
  CHECK(summary["reached"] == false);
  CHECK(summary["arrival_step"].is_null());
  CHECK(!summary["reason"].get<std::string>().empty());
}

TEST_CASE("compare writes table.csv with the contract's columns", "[app][cli][compare]") {
  const fs::path out = scratch() / "compare";
  const CliResult r = run_cli("compare " + scene("paper_scene_one.json") +
                              " --horizons 8,14 --no-render --quiet --out " + out.string());
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  std::ifstream table(out / "table.csv");
  std::string header, line;
  std::getline(table, header);
  CHECK(header.rfind("strategy,horizon,solves,total_solve_s,mean_solve_s,max_solve_s,arrival_step,"
                     "cost,reached",
                     0) == 0);
  std::vector<std::string> strategies;
  while (std::getline(table, line)) strategies.push_back(line.substr(0, line.find(',')));
  CHECK(strategies ==
        std::vector<std::string>{"fixed", "fixed", "fuel", "realtime", "adaptive", "full"});
  for (const char* folder : {"fixed_N8", "fixed_N14", "fuel", "realtime", "adaptive", "full"}) {
    INFO(folder);
    CHECK(fs::exists(out / folder / "summary.json"));
  }
  CHECK(fs::exists(out / "table.md"));
}

TEST_CASE("render writes a PNG of the requested size, and a bad size is a usage error",
          "[app][cli][render]") {
  const fs::path out = scratch() / "render_fixed";
  REQUIRE(run_cli("run " + scene("paper_scene_one.json") +
                  " --strategy fixed --horizon 10 --no-render --quiet --out " + out.string())
              .status == 0);
  const fs::path png = scratch() / "top.png";
  const CliResult r =
      run_cli("render " + scene("paper_scene_one.json") + " " + (out / "trajectory.csv").string() +
              " --view top --size 640x480 --out " + png.string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  // PNG signature, then the IHDR chunk's width and height (big-endian).
  const std::string bytes = uavrhc::read_file(png);
  REQUIRE(bytes.size() > 24);
  CHECK(bytes.substr(1, 3) == "PNG");
  auto be32 = [&bytes](std::size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) |
           (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) |
           static_cast<unsigned char>(bytes[at + 3]);
  };
  CHECK(be32(16) == 640u);
  CHECK(be32(20) == 480u);
  const CliResult bad = run_cli("render " + scene("paper_scene_one.json") + " --size big --out " +
                                (scratch() / "never.png").string());
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Catch::Contains("--size: expected WIDTHxHEIGHT"));
  CHECK(!fs::exists(scratch() / "never.png"));
}

TEST_CASE("run exits 1 when its verified trajectory is not collision free", "[app][cli][run]") {
  // With `samples` avoidance only the samples are kept out of the boxes; on scene one the
  // chords cut a building corner, and the verification in the same run must say so.
  const fs::path out = scratch() / "run_samples";
  const CliResult r = run_cli(
      "run " + scene("paper_scene_one.json") +
      " --strategy fixed --horizon 14 --avoidance samples --no-render --out " + out.string());
  INFO(r.out << r.err);
  CHECK(r.status == 1);
  CHECK_THAT(r.out, Catch::Contains("COLLISION"));
  const auto summary = nlohmann::json::parse(uavrhc::read_file(out / "summary.json"));
  CHECK(summary["reached"] == true);
  CHECK(summary["avoidance"] == "samples");
  CHECK(summary["verification"]["collision_free"] == false);
  REQUIRE(!summary["verification"]["violations"].empty());
  CHECK(summary["verification"]["min_clearance_m"].get<double>() < 0.0);
  const auto& v = summary["verification"]["violations"][0];
  CHECK(!v["obstacle"].get<std::string>().empty());
  CHECK(v["k"].get<int>() >= 0);
}
