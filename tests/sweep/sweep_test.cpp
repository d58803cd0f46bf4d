// Sweeps end to end (issue 14): the real uavrhc program, real snakemake, a real single-node
// Slurm, real CBC and OMPL. Expected values come from the runs' own summary.json files, the
// spec's arithmetic, and independent checks (free points against `uavrhc boxes --json`, the
// OMPL path against `uavrhc verify` and closed-form limits).
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "shell.h"
#include "skip.h"
#include "world/file_io.h"
#include "world/trajectory.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Result = uavrhc::test::ShellResult;
using uavrhc::test::quoted;

const fs::path& scratch() {
  static const fs::path dir = uavrhc::test::make_scratch("uavrhc_sweep_test");
  return dir;
}

Result shell(const std::string& command) { return uavrhc::test::shell(command, scratch()); }

Result uavrhc_cli(const std::string& args) { return shell(std::string(UAVRHC_EXE) + " " + args); }

bool on_path(const std::string& program) {
  return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

std::string scene(const std::string& name) { return std::string(UAVRHC_SCENES_DIR) + "/" + name; }

fs::path write_spec(const std::string& name, const std::string& text) {
  const fs::path f = scratch() / name;
  uavrhc::write_file_atomically(f, text);
  return f;
}

json read_json(const fs::path& f) { return json::parse(uavrhc::read_file(f)); }

// Rows of a query as text (NULL as "NULL"), every column but the excluded ones.
std::vector<std::vector<std::string>> query(const fs::path& db_file, const std::string& sql) {
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open_v2(db_file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  REQUIRE(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK);
  std::vector<std::vector<std::string>> rows;
  while (sqlite3_step(st) == SQLITE_ROW) {
    std::vector<std::string> row;
    for (int i = 0; i < sqlite3_column_count(st); ++i) {
      const unsigned char* t = sqlite3_column_text(st, i);
      row.push_back(t ? reinterpret_cast<const char*>(t) : "NULL");
    }
    rows.push_back(std::move(row));
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return rows;
}

std::string scene_one_spec(const std::string& extra_strategies) {
  return json::parse(R"({
    "name": "scene-one-small",
    "scenes": [")" + scene("paper_scene_one.json") +
                     R"("],
    "pairs": {"count": 3, "seed": 11, "altitude": 5, "min_distance": 0.5},
    "strategies": [{"strategy": "fixed", "horizon": [5, 8, 10]})" +
                     extra_strategies + R"(],
    "overrides": {"planner": {"time_limit_s": 10, "max_steps": 80}},
    "run_timeout_s": 300
  })")
      .dump(2);
}

std::set<std::string> ids_of(const fs::path& dir) {
  std::set<std::string> ids;
  const json plan = read_json(dir / "runs.json");
  for (const auto& r : plan["runs"]) ids.insert(r["id"].get<std::string>());
  return ids;
}

// A plan without what names its folder (the patch files' paths), each run with its patch.
json plan_contents(const fs::path& dir) {
  json plan = read_json(dir / "runs.json");
  for (auto& r : plan["runs"]) {
    r["patch"] = read_json(dir / "patches" / (r["id"].get<std::string>() + ".json"));
    r.erase("args");
  }
  return plan;
}

int outcomes_done(const fs::path& dir) {
  int n = 0;
  if (!fs::exists(dir / "runs")) return 0;
  for (const auto& e : fs::directory_iterator(dir / "runs")) {
    if (fs::exists(e.path() / "outcome.json")) ++n;
  }
  return n;
}

// Processes (not this one) of the sweep in `dir`: those working in it (Snakemake, which `sweep
// run` starts in the folder, and which holds the folder's lock until it ends) and those whose
// command line mentions it (the jobs: run_one.sh's outcome path; the runs: --out).
int processes_mentioning(const fs::path& dir) {
  int n = 0;
  const std::string needle = fs::absolute(dir).string();
  std::error_code ec;
  const std::string real = fs::weakly_canonical(dir, ec).string();  // as /proc/PID/cwd has it
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    if (std::stol(name) == static_cast<long>(getpid())) continue;
    const std::string cwd = fs::read_symlink(e.path() / "cwd", ec).string();
    if (!ec && (cwd == real || cwd.rfind(real + "/", 0) == 0)) {
      ++n;
      continue;
    }
    std::string cmdline;
    try {
      cmdline = uavrhc::read_file(e.path() / "cmdline");
    } catch (...) {
      continue;  // gone meanwhile
    }
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find(needle) != std::string::npos) ++n;
  }
  return n;
}

// `uavrhc sweep run DIR --cores 1` in a process group of its own, its output in `log`;
// returns its pid (the group's id) once `done` runs have an outcome (at most 5 min).
pid_t start_sweep_until(const fs::path& dir, const fs::path& log, int done) {
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    setpgid(0, 0);
    execl("/bin/sh", "sh", "-c",
          (std::string(UAVRHC_EXE) + " sweep run " + dir.string() + " --cores 1 --no-render > " +
           log.string() + " 2>&1")
              .c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (outcomes_done(dir) < done &&
         std::chrono::steady_clock::now() - t0 < std::chrono::minutes(5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return pid;
}

// Waits (at most 2 min) until the process group `pid` and every process of the sweep in
// `dir` are gone; true if they are.
bool all_gone(pid_t pid, const fs::path& dir) {
  int raw = 0;
  waitpid(pid, &raw, 0);
  const auto t0 = std::chrono::steady_clock::now();
  while ((kill(-pid, 0) == 0 || processes_mentioning(dir) > 0) &&
         std::chrono::steady_clock::now() - t0 < std::chrono::minutes(2)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return kill(-pid, 0) != 0 && processes_mentioning(dir) == 0;
}

std::map<std::string, std::string> outcomes_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& id : ids_of(dir)) {
    const fs::path f = dir / "runs" / id / "outcome.json";
    if (fs::exists(f)) out[id] = uavrhc::read_file(f);
  }
  return out;
}

// Every runs row against its run's summary.json; returns the number of rows checked.
int check_rows_against_summaries(const fs::path& dir) {
  const auto rows = query(dir / "results.sqlite",
                          "SELECT id, status, reached, arrival_step, cost, solves, total_solve_s, "
                          "collision_free, within_limits, strategy FROM runs ORDER BY id");
  int checked = 0;
  for (const auto& row : rows) {
    const json s = read_json(dir / "runs" / row[0] / "summary.json");
    INFO("run " << row[0] << " (" << row[9] << ")");
    CHECK((row[1] == "ok" || row[1] == "failed"));
    CHECK(row[2] == (s["reached"].get<bool>() ? "1" : "0"));
    CHECK(row[3] ==
          (s["arrival_step"].is_null() ? "NULL" : std::to_string(s["arrival_step"].get<int>())));
    CHECK(std::stod(row[4]) == Approx(s["cost"].get<double>()).epsilon(1e-12));
    CHECK(std::stoi(row[5]) == s["solves"].get<int>());
    CHECK(std::stod(row[6]) == Approx(s["total_solve_s"].get<double>()).epsilon(1e-12));
    CHECK(row[7] == (s["verification"]["collision_free"].get<bool>() ? "1" : "0"));
    CHECK(row[8] == (s["verification"]["within_limits"].get<bool>() ? "1" : "0"));
    // One solves row per steps.csv line.
    const std::string steps = uavrhc::read_file(dir / "runs" / row[0] / "steps.csv");
    const long lines = std::count(steps.begin(), steps.end(), '\n') - 1;
    const auto n = query(dir / "results.sqlite",
                         "SELECT COUNT(*) FROM solves WHERE run_id = '" + row[0] + "'");
    CHECK(std::stol(n[0][0]) == lines);
    ++checked;
  }
  return checked;
}

bool snakemake_missing() {
  return !on_path("snakemake") &&
         uavrhc::test::skip("snakemake is not installed (Debian: snakemake)");
}

}  // namespace

TEST_CASE("sweep plan reads every spec field", "[sweep][spec]") {
  const fs::path spec = write_spec("all.json", json::parse(R"({
    "name": "all-fields",
    "scenes": [")" + scene("paper_scene_one.json") + R"(", ")" +
                                                           scene("paper_scene_two.json") + R"("],
    "pairs": {"count": 2, "seed": 5, "altitude": 6, "min_distance": 0.4},
    "strategies": [{"strategy": "fixed", "horizon": [5, 8]}, {"strategy": "adaptive"},
                   {"strategy": "ompl", "planner": ["rrtstar", "bitstar"], "time": [0.5, 1], "seed": 3}],
    "overrides": {"planner": {"terminal_cost": ["goal", "cost_to_go"], "time_limit_s": 4},
                  "map": {"min": [[30, -60, 0]]}},
    "repeat": 2,
    "run_timeout_s": 90
  })")
                                                   .dump());
  const fs::path dir = scratch() / "all";
  const Result r = uavrhc_cli("sweep plan " + spec.string() + " --out " + dir.string());
#ifndef UAVRHC_OMPL_EXE
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("/strategies") && Catch::Contains("OMPL"));
  uavrhc::test::note_partial("uavrhc-ompl not built: the ompl strategy is refused");
  return;
#endif
  REQUIRE(r.status == 0);
  const json plan = read_json(dir / "runs.json");
  CHECK(plan["sweep"] == "all-fields");
  CHECK(plan["run_timeout_s"] == 90);
  // scenes x pairs x (2 fixed + adaptive + 2 planners x 2 times) x 2 terminal costs x repeat
  const std::size_t expected = 2 * 2 * (2 + 1 + 4) * 2 * 2;
  REQUIRE(plan["runs"].size() == expected);
  CHECK(plan["runs_total"] == expected);
  std::map<std::string, int> per_strategy;
  std::set<std::string> cases;
  for (const auto& run : plan["runs"]) {
    per_strategy[run["method"]["strategy"].get<std::string>()]++;
    cases.insert(run["case"].get<std::string>());
    const auto& args = run["args"];
    const auto at = std::find(args.begin(), args.end(), "--patch");
    REQUIRE(at != args.end());
    const json patch = read_json((at + 1)->get<std::string>());
    CHECK(patch["planner"]["time_limit_s"] == 4);
    CHECK((patch["planner"]["terminal_cost"] == "goal" ||
           patch["planner"]["terminal_cost"] == "cost_to_go"));
    CHECK(patch["map"]["min"] == json::array({30, -60, 0}));
    CHECK(patch["start"]["position"][2] == 6);
    CHECK(patch["goal"]["velocity"] == json::array({0, 0, 0}));
    if (run["method"]["strategy"] == "ompl") {
      CHECK(run["method"]["seed"].get<int>() == 3 + run["repeat"].get<int>());
    }
  }
  CHECK(per_strategy["fixed"] == 2 * 2 * 2 * 2 * 2);
  CHECK(per_strategy["adaptive"] == 2 * 2 * 2 * 2);
  CHECK(per_strategy["ompl"] == 2 * 2 * 4 * 2 * 2);
  CHECK(cases.size() == 4);  // two scenes x two pairs
}

TEST_CASE("sweep pairs lie in the free space, far enough apart", "[sweep][spec]") {
  const fs::path spec = write_spec("pairs.json", json::parse(R"({
    "scenes": [")" + scene("paper_scene_one.json") + R"("],
    "pairs": {"count": 40, "seed": 2, "altitude": 5, "min_distance": 0.6}
  })")
                                                     .dump());
  const fs::path dir = scratch() / "pairs";
  REQUIRE(
      uavrhc_cli("sweep plan " + spec.string() + " --out " + dir.string() + " --quiet").status ==
      0);
  const Result boxes = uavrhc_cli("boxes " + scene("paper_scene_one.json") + " --json");
  REQUIRE(boxes.status == 0);
  const json b = json::parse(boxes.out);
  REQUIRE(b["boxes"].size() == 6);
  const double diagonal = std::hypot(105.0 - 30.0, 60.0 + 60.0);  // the scene's map, x-y
  const auto runs = read_json(dir / "runs.json")["runs"];
  REQUIRE(runs.size() == 40);
  for (const auto& run : runs) {
    const std::vector<double> s = run["start"], g = run["goal"];
    CHECK(std::hypot(s[0] - g[0], s[1] - g[1]) >= 0.6 * diagonal);
    for (const auto& p : {s, g}) {
      CHECK(p[2] == 5.0);
      CHECK((p[0] >= 30 && p[0] <= 105 && p[1] >= -60 && p[1] <= 60));
      for (const auto& box : b["boxes"]) {
        bool inside = true;
        for (int i = 0; i < 3; ++i) {
          inside = inside && p[i] >= box["inflated"]["min"][i].get<double>() &&
                   p[i] <= box["inflated"]["max"][i].get<double>();
        }
        CHECK_FALSE(inside);
      }
    }
  }
}

TEST_CASE("sweep plan ids are stable across runs, spec reordering and new axis values",
          "[sweep][spec]") {
  const std::string one = scene("paper_scene_one.json"), two = scene("paper_scene_two.json");
  const fs::path a = write_spec("order_a.json", R"({"scenes": [")" + one + R"(", ")" + two + R"("],
    "pairs": {"count": 2, "seed": 9, "altitude": 5},
    "strategies": [{"strategy": "fixed", "horizon": [5, 8]}, {"strategy": "adaptive"}],
    "overrides": {"planner": {"terminal_cost": ["goal", "cost_to_go"], "time_limit_s": 3}}})");
  // The same grid written in another order (scenes, strategies, values, keys).
  const fs::path b = write_spec("order_b.json", R"({
    "overrides": {"planner": {"time_limit_s": 3, "terminal_cost": ["cost_to_go", "goal"]}},
    "strategies": [{"strategy": "adaptive"}, {"horizon": [8, 5], "strategy": "fixed"}],
    "pairs": {"altitude": 5, "seed": 9, "count": 2}, "scenes": [")" +
                                                    two + R"(", ")" + one + R"("]})");
  // More pairs and one more horizon: the old runs keep their ids.
  const fs::path c = write_spec("order_c.json", R"({"scenes": [")" + one + R"(", ")" + two + R"("],
    "pairs": {"count": 3, "seed": 9, "altitude": 5},
    "strategies": [{"strategy": "fixed", "horizon": [5, 8, 10]}, {"strategy": "adaptive"}],
    "overrides": {"planner": {"terminal_cost": ["goal", "cost_to_go"], "time_limit_s": 3}}})");
  for (const auto& [spec, out] : {std::pair{a, "ida1"}, {a, "ida2"}, {b, "idb"}, {c, "idc"}}) {
    REQUIRE(uavrhc_cli("sweep plan " + spec.string() + " --out " + (scratch() / out).string() +
                       " --quiet")
                .status == 0);
  }
  const auto ida = ids_of(scratch() / "ida1");
  CHECK(ida.size() == 2 * 2 * 3 * 2);
  CHECK(plan_contents(scratch() / "ida1") == plan_contents(scratch() / "ida2"));
  CHECK(ids_of(scratch() / "idb") == ida);
  const auto idc = ids_of(scratch() / "idc");
  CHECK(idc.size() == 2 * 3 * 4 * 2);
  CHECK(std::includes(idc.begin(), idc.end(), ida.begin(), ida.end()));
}

TEST_CASE("sweep plan refuses bad specs with exit 2, naming the file and field", "[sweep][spec]") {
  const std::string one = scene("paper_scene_one.json");
  const std::string s = R"("scenes": [")" + one + R"("])";
  const auto [body, pointer, what] = GENERATE_COPY(table<std::string, std::string, std::string>({
      {"{" + s + R"(, "strategys": []})", "/strategys", "unknown field"},
      {R"({"scenes": []})", "/scenes", "non-empty list"},
      {R"({"scenes": ["no/such.json"]})", "/scenes/0", "not found"},
      // Past NAME_MAX: std::filesystem's exception was an internal error (sweep_spec_fuzz).
      {R"({"scenes": [")" + std::string(300, 'x') + R"(.json"]})", "/scenes/0",
       "scene file not found"},
      {"{" + s + R"(, "pairs": {"count": 0}})", "/pairs/count", "integer in [1, 10000]"},
      {"{" + s + R"(, "pairs": {"count": 2, "min_distance": 1.5}})", "/pairs/min_distance",
       "[0, 0.99]"},
      {"{" + s + R"(, "pairs": {"count": 2, "colour": 1}})", "/pairs/colour", "unknown field"},
      {"{" + s + R"(, "strategies": [{"strategy": "fast"}]})", "/strategies/0/strategy", "one of"},
      {"{" + s + R"(, "strategies": [{"strategy": "fixed"}]})", "/strategies/0/horizon", "missing"},
      {"{" + s + R"(, "strategies": [{"strategy": "fixed", "horizon": [5, 0]}]})",
       "/strategies/0/horizon/1", "integer in [1, 1000]"},
      {"{" + s + R"(, "strategies": [{"strategy": "adaptive", "horizon": 5}]})",
       "/strategies/0/horizon", "unknown field"},
      {"{" + s + R"(, "strategies": [{"strategy": "ompl", "planner": "astar"}]})",
       "/strategies/0/planner", "OMPL planner"},
      {"{" + s + R"(, "strategies": [{"strategy": "ompl", "time": -1}]})", "/strategies/0/time",
       "(0, 3600]"},
      {"{" + s + R"(, "overrides": {"planner": {"dt": []}}})", "/overrides/planner/dt",
       "non-empty list"},
      {"{" + s + R"(, "overrides": {"planner": null}})", "/overrides/planner", "null"},
      {"{" + s + R"(, "repeat": 1.5})", "/repeat", "integer"},
      {"{" + s + R"(, "run_timeout_s": 0})", "/run_timeout_s", "(0, 86400]"},
      {"{" + s + R"(, "name": null})", "/name", "null"},
      {"[1, 2]", "/", "an object"},
      {R"({"scenes": [")" + one + R"(", ")" + one + R"("]})", "", "same parameters"},
      {"{" + s + R"(, "strategies": [{"strategy": "fixed", "horizon": [5, 5]}]})", "",
       "same parameters"},
      {"{" + s + R"(, "overrides": {"planner": {"max_steps": [40, 40.0]}}})",
       "/overrides/planner/max_steps/1", "equals an earlier value of this axis"},
      {"{" + s + R"(, "overrides": {"map": {"min": [[0, 0, 0], [0.0, 0, 0]]}}})",
       "/overrides/map/min/1", "equals an earlier value"},
      {"{" + s + R"(, "strategies": [{"strategy": "ompl", "seed": 0}]})", "/strategies/0/seed",
       "integer in [1, 4294967295]"},
      {"{" + s + R"(, "strategies": [{"strategy": "ompl", "seed": 4294967295}], "repeat": 2})",
       "/strategies", "OMPL's largest seed"},
      {"{" + s + ", }", "", "not valid JSON"},
      {std::string(100, '[') + std::string(100, ']'), "", "deeper"},
  }));
  const fs::path spec = write_spec("bad.json", body);
  const Result r =
      uavrhc_cli("sweep plan " + spec.string() + " --out " + (scratch() / "bad").string());
  INFO(body << "\n" << r.err);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains(spec.string() + ": " + pointer) && Catch::Contains(what));
  CHECK_FALSE(fs::exists(scratch() / "bad" / "runs.json"));
  CHECK_FALSE(fs::exists(scratch() / "bad" / "patches"));
}

TEST_CASE("sweep plan refuses a grid past the maximum number of runs", "[sweep][spec]") {
  std::string horizons;
  for (int n = 1; n <= 1000; ++n) horizons += (n > 1 ? "," : "") + std::to_string(n);
  std::string values;
  for (int n = 0; n < 1000; ++n) values += (n ? "," : "") + std::to_string(1 + n * 0.001);
  const fs::path spec = write_spec(
      "huge.json",
      R"({"scenes": [")" + scene("paper_scene_one.json") +
          R"("], "pairs": {"count": 10000}, "strategies": [{"strategy": "fixed", "horizon": [)" +
          horizons + R"(]}], "overrides": {"planner": {"dt": [)" + values + R"(]}}})");
  const Result r =
      uavrhc_cli("sweep plan " + spec.string() + " --out " + (scratch() / "huge").string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("more than 100000 runs"));
  CHECK_FALSE(fs::exists(scratch() / "huge"));
}

TEST_CASE("run --patch applies a JSON merge patch to the scene", "[sweep][patch]") {
  const fs::path patch = scratch() / "patch.json";
  uavrhc::write_file_atomically(patch, R"({"name": "patched", "start": {"position": [65, -60, 5]},
    "planner": {"max_steps": 60}})");
  const fs::path out = scratch() / "patched_run";
  const Result r =
      uavrhc_cli("run " + scene("paper_scene_one.json") + " --strategy fixed --horizon 8 --patch " +
                 patch.string() + " --out " + out.string() + " --no-render --no-viewer --quiet");
  REQUIRE(r.status == 0);
  const json s = read_json(out / "summary.json");
  CHECK(s["scene"] == "patched");
  const uavrhc::Trajectory t = uavrhc::read_trajectory_csv(out / "trajectory.csv");
  CHECK((t.samples.front().position - Eigen::Vector3d(65, -60, 5)).norm() == 0);
  // The goal is the scene file's (not in the patch).
  CHECK((t.samples.back().position - Eigen::Vector3d(98, 50, 10)).lpNorm<Eigen::Infinity>() <=
        0.011);
  CHECK(s["arrival_step"] == t.steps());
  // Errors name the patch file.
  uavrhc::write_file_atomically(patch, R"({"planner": {"max_stepz": 60}})");
  const Result bad = uavrhc_cli("run " + scene("paper_scene_one.json") + " --patch " +
                                patch.string() + " --out " + (scratch() / "bad_patch").string());
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Catch::Contains("/planner/max_stepz") && Catch::Contains(patch.string()));
  uavrhc::write_file_atomically(patch, "[1]");
  const Result not_object =
      uavrhc_cli("run " + scene("paper_scene_one.json") + " --patch " + patch.string());
  CHECK(not_object.status == 2);
  CHECK_THAT(not_object.err, Catch::Contains(patch.string() + ": /: expected an object"));
}

TEST_CASE(
    "a 12-run sweep locally: database rows equal the summaries, a resumed sweep runs only the rest",
    "[sweep][snakemake]") {
  if (snakemake_missing()) return;
  const fs::path spec = write_spec("twelve.json", scene_one_spec(R"(, {"strategy": "adaptive"})"));
  const fs::path dir = scratch() / "twelve";
  REQUIRE(
      uavrhc_cli("sweep plan " + spec.string() + " --out " + dir.string() + " --quiet").status ==
      0);
  REQUIRE(ids_of(dir).size() == 12);

  // Start it with one core, stop it (SIGTERM, as a cluster's time limit would) midway: it
  // ends, and with it every process of the sweep, without collecting. (Snakemake 7.21 on
  // SIGTERM can wait forever for its own lock: `sweep run` hands it SIGINT instead.)
  const fs::path first_log = scratch() / "first.log";
  const pid_t first = start_sweep_until(dir, first_log, 4);
  // Meanwhile the folder is taken: a second sweep run into it is refused.
  const Result meanwhile = uavrhc_cli("sweep run " + dir.string() + " --cores 1 --no-render");
  CHECK(meanwhile.status == 2);
  CHECK_THAT(meanwhile.err,
             Catch::Contains("another uavrhc run is writing into this output folder"));
  kill(-first, SIGTERM);
  REQUIRE(all_gone(first, dir));
  INFO(uavrhc::read_file(first_log));
  CHECK_THAT(uavrhc::read_file(first_log), Catch::Contains("sweep stopped by SIGTERM"));
  CHECK_FALSE(fs::exists(dir / "results.sqlite"));
  const std::map<std::string, std::string> stopped = outcomes_of(dir);
  REQUIRE(stopped.size() >= 4);
  REQUIRE(stopped.size() < 11);

  // Start it again and kill `sweep run` outright (SIGKILL: no handler runs) after one more run:
  // Snakemake is told (SIGINT, its parent-death signal), and nothing of the sweep runs on.
  const fs::path second_log = scratch() / "second.log";
  const pid_t again = start_sweep_until(dir, second_log, static_cast<int>(stopped.size()) + 1);
  kill(-again, SIGKILL);
  REQUIRE(all_gone(again, dir));
  const std::map<std::string, std::string> before = outcomes_of(dir);
  INFO(uavrhc::read_file(second_log));
  for (const auto& [id, text] : stopped) CHECK(before.at(id) == text);
  REQUIRE(before.size() < 12);

  const Result second = uavrhc_cli("sweep run " + dir.string() + " --cores 2 --no-render");
  INFO(second.out << second.err);
  CHECK(second.status == 0);
  // Only the missing runs ran: the finished ones kept their outcome (its wall_s and host are
  // the first run's), and snakemake counted the missing runs plus its `all` target.
  for (const auto& [id, text] : before)
    CHECK(uavrhc::read_file(dir / "runs" / id / "outcome.json") == text);
  const std::string missing = std::to_string(12 - before.size() + 1);
  CHECK_THAT(second.err + second.out, Catch::Contains("of " + missing + " steps (100%) done"));
  REQUIRE(outcomes_done(dir) == 12);
  CHECK(check_rows_against_summaries(dir) == 12);
  CHECK(fs::exists(dir / "results.csv"));
  const std::string csv = uavrhc::read_file(dir / "results.csv");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 13);
  // Cost ratio: 1 for the best run of each case, >= 1 for the others.
  const auto ratios = query(dir / "results.sqlite",
                            "SELECT case_id, MIN(cost_ratio), MAX(cost_ratio) FROM runs "
                            "WHERE cost_ratio IS NOT NULL GROUP BY case_id");
  // The cases with a reached, collision-free run, from the summaries.
  std::set<std::string> reached_cases;
  const json plan = read_json(dir / "runs.json");
  for (const auto& run : plan["runs"]) {
    const json s = read_json(dir / "runs" / run["id"].get<std::string>() / "summary.json");
    if (s["reached"] == true && s["verification"]["collision_free"] == true) {
      reached_cases.insert(run["case"].get<std::string>());
    }
  }
  REQUIRE(!reached_cases.empty());
  CHECK(ratios.size() == reached_cases.size());
  for (const auto& row : ratios) {
    CHECK(reached_cases.count(row[0]) == 1);
    CHECK(std::stod(row[1]) == Approx(1.0));
    CHECK(std::stod(row[2]) >= 1.0);
  }
  // collect alone again: the same database.
  const auto rows = query(dir / "results.sqlite", "SELECT * FROM runs ORDER BY id");
  REQUIRE(uavrhc_cli("sweep collect " + dir.string() + " --quiet").status == 0);
  CHECK(query(dir / "results.sqlite", "SELECT * FROM runs ORDER BY id") == rows);
  for (const char* png : {"reach_rate.png", "cost_ratio.png", "solve_times.png"}) {
    CHECK(fs::file_size(dir / "figures" / png) > 10000);
  }
}

TEST_CASE("the same sweep on a local Slurm cluster gives the same database",
          "[sweep][snakemake][slurm]") {
  if (snakemake_missing()) return;
  if (!on_path("sbatch") || !fs::exists("/usr/sbin/slurmctld") || !fs::exists("/usr/sbin/munged")) {
    uavrhc::test::skip("slurm-wlm or munge is not installed");
    return;
  }
  if (geteuid() != 0) {
    uavrhc::test::skip("the local Slurm (slurmd) needs root");
    return;
  }
  const fs::path spec = write_spec("slurm.json", scene_one_spec(""));
  // The cluster's folder has a name that broke the workflow's shell commands, patterns and
  // --config (issue 34); under --slurm it must also survive Snakemake's job scripts.
  const fs::path local = scratch() / "slurm_local",
                 cluster = scratch() / "slurm cluster;x #{id} k: v";
  for (const fs::path& d : {local, cluster}) {
    REQUIRE(uavrhc_cli("sweep plan " + spec.string() + " --out " + quoted(d.string()) + " --quiet")
                .status == 0);
  }
  REQUIRE(uavrhc_cli("sweep run " + local.string() + " --cores 2 --no-render --quiet").status == 0);

  const std::string slurm_dir = (scratch() / "slurm").string();
  const std::string env = "UAVRHC_SLURM_DIR=" + slurm_dir +
                          " UAVRHC_SLURM_PORT=" + std::to_string(17000 + ::getpid() % 2000) + " ";
  const Result start = shell(env + UAVRHC_SLURM_SCRIPT + " start");
  INFO(start.out << start.err);
  if (start.status != 0) shell(env + UAVRHC_SLURM_SCRIPT + " stop");  // what did start
  REQUIRE(start.status == 0);
  const std::string conf = "SLURM_CONF=" + slurm_dir + "/slurm.conf ";
  const Result run = shell(conf + UAVRHC_EXE + " sweep run " + quoted(cluster.string()) +
                           " --slurm --jobs 4 --no-render --quiet");
  const Result stop = shell(env + UAVRHC_SLURM_SCRIPT + " stop");
  INFO(run.out << run.err << stop.out << stop.err);
  CHECK(stop.status == 0);
  REQUIRE(run.status == 0);
  // The jobs went through Slurm: one log per job.
  int logs = 0;
  for (const auto& e : fs::directory_iterator(cluster / "logs"))
    logs += e.path().filename().string().rfind("slurm-", 0) == 0;
  CHECK(logs == 9);
  const std::string columns =
      "id, case_id, scene, pair, start_x, start_y, start_z, goal_x, goal_y, goal_z, strategy, "
      "horizon, overrides, label, status, exit_status, reached, arrival_step, cost, cost_ratio, "
      "path_length_m, solves, collision_free, within_limits, min_clearance_m, reason";
  const auto a = query(local / "results.sqlite", "SELECT " + columns + " FROM runs ORDER BY id");
  REQUIRE(a.size() == 9);
  CHECK(query(cluster / "results.sqlite", "SELECT " + columns + " FROM runs ORDER BY id") == a);
  const std::string solve_columns =
      "run_id, k, horizon, obstacles, binaries, constraints, status, objective, nodes, preflight, "
      "fallback, rounds";
  const auto sa = query(local / "results.sqlite",
                        "SELECT " + solve_columns + " FROM solves ORDER BY run_id, rowid");
  CHECK(sa.size() > 9);
  CHECK(query(cluster / "results.sqlite",
              "SELECT " + solve_columns + " FROM solves ORDER BY run_id, rowid") == sa);
}

#ifdef UAVRHC_OMPL_EXE
TEST_CASE("the OMPL peer on scene one: a path that uavrhc verify passes, within the limits",
          "[sweep][ompl]") {
  const std::string planner = GENERATE(std::string("rrtstar"), std::string("bitstar"));
  const fs::path out = scratch() / ("ompl_" + planner);
  const Result r =
      shell(std::string(UAVRHC_OMPL_EXE) + " " + scene("paper_scene_one.json") + " --planner " +
            planner + " --time 1 --seed 4 --quiet --out " + out.string());
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  const Result v = uavrhc_cli("verify " + scene("paper_scene_one.json") + " " +
                              (out / "trajectory.csv").string());
  INFO(v.out);
  CHECK(v.status == 0);
  CHECK_THAT(v.out, Catch::Contains("collision free"));
  const uavrhc::Trajectory t = uavrhc::read_trajectory_csv(out / "trajectory.csv");
  const Eigen::Vector3d start(65, -60, 0), goal(98, 50, 10);
  CHECK((t.samples.front().position - start).norm() == 0);
  CHECK((t.samples.back().position - goal).norm() < 1e-9);
  for (const auto& s : t.samples) {
    CHECK(s.velocity.lpNorm<Eigen::Infinity>() <= 10.0 + 1e-9);
    CHECK(s.acceleration.lpNorm<Eigen::Infinity>() <= 5.0 + 1e-9);
  }
  const json s = read_json(out / "summary.json");
  CHECK(s["reached"] == true);
  CHECK(s["arrival_step"] == t.steps());
  // Lower bounds, closed form: the path is no shorter than the straight line, and no flight
  // is faster than rest-to-rest bang-bang on the longest axis (110 m: 2 sqrt(110/5) = 9.4 s
  // would exceed v_max, so 110/10 + 10/5 = 13 s).
  CHECK(s["path_length_m"].get<double>() >= (goal - start).norm() - 1e-9);
  CHECK(t.steps() * t.dt >= 13.0);
  const std::string steps = uavrhc::read_file(out / "steps.csv");
  CHECK(std::count(steps.begin(), steps.end(), '\n') == 2);
}
#endif

// ---- Issue 34: hostile folder names, damaged folders, the OMPL peer's arguments ----

namespace {

// One run on scene one (fixed N = 8, 17 steps): the smallest sweep through the real workflow.
fs::path one_run_spec() {
  return write_spec("one_run.json", json({{"scenes", {scene("paper_scene_one.json")}},
                                          {"strategies", {{{"strategy", "fixed"}, {"horizon", 8}}}},
                                          {"overrides", {{"planner", {{"max_steps", 40}}}}},
                                          {"run_timeout_s", 120}})
                                        .dump());
}

// Files named `name` anywhere under `dir`.
int files_named(const fs::path& dir, const std::string& name) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.path().filename() == name;
  return n;
}

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

}  // namespace

TEST_CASE("sweep run: hostile folder names reach snakemake intact, nothing runs elsewhere",
          "[sweep][snakemake][names]") {
  if (snakemake_missing()) return;
  const fs::path spec = one_run_spec();
  const fs::path parent = scratch() / "hostile";
  fs::create_directories(parent);
  // `a #b` ran the runs of another sweep, `a/` (the rest of --config's YAML was a comment).
  const fs::path other = parent / "a";
  REQUIRE(
      uavrhc_cli("sweep plan " + spec.string() + " --out " + quoted(other.string()) + " --quiet")
          .status == 0);
  const std::vector<std::string> hostile = {
      "sw;touch INJECTED;x", "with space", "a #b", "{id}", "k: v", "it's", "a$(touch INJECTED)"};
  for (const std::string& name : hostile) {
    CAPTURE(name);
    const fs::path dir = parent / name;
    REQUIRE(
        uavrhc_cli("sweep plan " + spec.string() + " --out " + quoted(dir.string()) + " --quiet")
            .status == 0);
    const Result r =
        uavrhc_cli("sweep run " + quoted(dir.string()) + " --cores 1 --no-render --quiet");
    INFO(r.out << r.err);
    CHECK(r.status == 0);
    const std::string id = *ids_of(dir).begin();
    CHECK(read_json(dir / "runs" / id / "outcome.json")["status"] == "ok");
    CHECK(query(dir / "results.sqlite", "SELECT status, reached FROM runs") ==
          std::vector<std::vector<std::string>>{{"ok", "1"}});
  }
  // No command ran but the runs' own: no INJECTED file, no outcome in `a/`, and nothing written
  // beside the sweep folders (a space wrote a run's folder into the parent).
  CHECK(files_named(scratch(), "INJECTED") == 0);
  CHECK(outcomes_done(other) == 0);
  std::set<std::string> expected(hostile.begin(), hostile.end());
  expected.insert("a");
  CHECK(names_in(parent) == expected);
}

TEST_CASE("sweep plan and run refuse folder names the workflow cannot carry, before it starts",
          "[sweep][names]") {
  const fs::path spec = one_run_spec();
  // A control character breaks Snakemake's logs and its job scripts: refused by plan (and run).
  Result r = uavrhc_cli("sweep plan " + spec.string() + " --out " +
                        quoted((scratch() / "tab\there").string()));
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("--out: '") && Catch::Contains("tab\\x09here") &&
                        Catch::Contains("control character 0x09"));
  CHECK_FALSE(fs::exists(scratch() / "tab\there"));
  // Under a cluster Snakemake 7.21 writes the folder into its job scripts with Python's repr():
  // ' turns it into a double-quoted word ($ and ` expand), and \ or a character outside ASCII
  // come out as escapes the shell does not read back.
  for (const std::string name : {"it's", "a$(touch INJECTED)", "back\\slash", "caf\xc3\xa9"}) {
    CAPTURE(name);
    const fs::path dir = scratch() / "cluster" / name;
    REQUIRE(
        uavrhc_cli("sweep plan " + spec.string() + " --out " + quoted(dir.string()) + " --quiet")
            .status == 0);
    r = uavrhc_cli("sweep run " + quoted(dir.string()) + " --slurm --no-render --quiet");
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains("sweep run: DIR: '") &&
                          Catch::Contains("under --slurm expected printable ASCII without"));
    CHECK_FALSE(fs::exists(dir / ".snakemake"));
    CHECK_FALSE(fs::exists(dir / ".uavrhc.lock"));
  }
  CHECK(files_named(scratch(), "INJECTED") == 0);
}

TEST_CASE("sweep collect: a damaged folder is exit 2 naming the file and field, nothing written",
          "[sweep][collect]") {
  // One run planned, run with the plan's own command and given the outcome run_one.sh writes
  // (no snakemake needed).
  const fs::path base = scratch() / "collect_base";
  REQUIRE(
      uavrhc_cli("sweep plan " + one_run_spec().string() + " --out " + base.string() + " --quiet")
          .status == 0);
  const json planned = read_json(base / "runs.json")["runs"][0];
  const std::string id = planned["id"];
  std::string command = quoted(planned["program"]);
  for (const auto& a : planned["args"]) command += " " + quoted(a.get<std::string>());
  REQUIRE(shell(command + " --out " + (base / "runs" / id).string()).status == 0);
  uavrhc::write_file_atomically(base / "runs" / id / "outcome.json",
                                R"({"status": "ok", "exit_status": 0, "wall_s": 0.5})");
  REQUIRE(uavrhc_cli("sweep collect " + base.string() + " --quiet").status == 0);  // the control
  for (const char* f : {"results.sqlite", "results.csv", "summary.md"}) fs::remove(base / f);
  fs::remove_all(base / "figures");

  const std::string run = "runs/" + id + "/";
  using Edit = std::function<void(const fs::path&)>;
  const auto edit_json = [](const std::string& file, std::function<void(json&)> change) {
    return [file, change](const fs::path& dir) {
      json j = read_json(dir / file);
      change(j);
      uavrhc::write_file_atomically(dir / file, j.dump());
    };
  };
  const auto edit_text = [](const std::string& file, std::string from, std::string to) {
    return [file, from, to](const fs::path& dir) {
      std::string t = uavrhc::read_file(dir / file);
      const std::size_t at = t.find(from);
      REQUIRE(at != std::string::npos);
      uavrhc::write_file_atomically(dir / file, t.replace(at, from.size(), to));
    };
  };
  // {edit, file, what the message says after "<dir>/<file>: "}
  const std::vector<std::tuple<Edit, std::string, std::string>> cases = {
      {edit_json("runs.json", [](json& j) { j["runs"][0]["method"] = "fixed"; }), "runs.json",
       "/runs/0/method: expected an object"},
      {edit_json("runs.json", [](json& j) { j["runs"][0]["method"].erase("horizon"); }),
       "runs.json", "/runs/0/method/horizon: missing (required)"},
      {edit_json("runs.json",
                 [](json& j) { j["runs"][0]["start"] = j["runs"][0]["goal"] = json::array(); }),
       "runs.json", "/runs/0/start: expected [x, y, z]"},
      {edit_json("runs.json", [](json& j) { j["sweep"] = 5; }), "runs.json",
       "/sweep: expected a string"},
      {edit_json("runs.json", [](json& j) { j["runs"] = json::array(); }), "runs.json",
       "/runs: expected a non-empty list of runs"},
      {edit_json("runs.json", [](json& j) { j["runs"].push_back(j["runs"][0]); }), "runs.json",
       "/runs/1/id: this id is another run's too"},
      {edit_json("runs.json", [](json& j) { j["runs"][0]["repeat"] = -1; }), "runs.json",
       "/runs/0/repeat: expected an integer in [0, 999]"},
      {[](const fs::path& dir) { fs::create_directories(dir / "results.sqlite"); },
       "results.sqlite", "is a folder"},
      {edit_json(run + "outcome.json", [](json& j) { j["status"] = "done"; }), run + "outcome.json",
       "/status: expected ok, failed, bad_input, timeout or crashed"},
      {edit_json(run + "summary.json", [](json& j) { j["arrival_step"] = 1e300; }),
       run + "summary.json", "/arrival_step: expected an integer in [0, 10000000]"},
      {edit_json(run + "summary.json", [](json& j) { j["reached"] = "yes"; }), run + "summary.json",
       "/reached: expected true or false"},
      {edit_json(run + "summary.json", [](json& j) { j["verification"].erase("within_limits"); }),
       run + "summary.json", "/verification/within_limits: missing (required)"},
      {edit_json(run + "summary.json", [](json& j) { j["cost"] = -1; }), run + "summary.json",
       "/cost: expected a number in [0, 1e+300]"},
      {edit_text(run + "steps.csv", ",optimal,", ",optimal,nan,"), run + "steps.csv",
       "line 2: expected 13 fields, got 14"},
      {[run](const fs::path& dir) {
         std::string t = uavrhc::read_file(dir / (run + "steps.csv"));
         const std::size_t row = t.find('\n') + 1;  // solve_s is the 8th field
         std::size_t at = row;
         for (int i = 0; i < 7; ++i) at = t.find(',', at) + 1;
         uavrhc::write_file_atomically(dir / (run + "steps.csv"),
                                       t.replace(at, t.find(',', at) - at, "nan"));
       },
       run + "steps.csv",
       "line 2: column 'solve_s': expected a finite number in [0, 1e+09], got "
       "'nan'"},
      {edit_text(run + "trajectory.csv", "k,t,x", "k,t,q"), run + "trajectory.csv", ""},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& [edit, file, message] = cases[i];
    CAPTURE(i, file, message);
    const fs::path dir = scratch() / ("collect_damaged_" + std::to_string(i));
    fs::copy(base, dir, fs::copy_options::recursive);
    edit(dir);
    const Result r = uavrhc_cli("sweep collect " + dir.string());
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains("uavrhc: error: " + (dir / file).string() + ": " + message));
    CHECK_THAT(r.err, !Catch::Contains("internal error"));
    CHECK_FALSE(fs::exists(dir / "results.csv"));
    CHECK_FALSE(fs::exists(dir / "summary.md"));
    CHECK_FALSE(fs::exists(dir / "figures"));
    CHECK(std::none_of(fs::directory_iterator(dir), fs::directory_iterator(), [](const auto& e) {
      return e.path().filename().string().rfind("results.sqlite.tmp", 0) == 0;
    }));
    if (file != "results.sqlite") CHECK_FALSE(fs::exists(dir / "results.sqlite"));
  }
}

TEST_CASE("sweep collect draws no figure of more than 40 methods, and says so",
          "[sweep][collect]") {
  // 41 methods (fixed N = 1..41), each given one real run's files: 100,000 labels took 4.3 GB and
  // 190 s to end in a chart without room.
  const fs::path spec =
      write_spec("methods41.json",
                 json({{"scenes", {scene("paper_scene_one.json")}},
                       {"strategies", {{{"strategy", "fixed"}, {"horizon", json::array()}}}}})
                     .dump());
  json doc = read_json(spec);
  for (int n = 1; n <= 41; ++n) doc["strategies"][0]["horizon"].push_back(n);
  uavrhc::write_file_atomically(spec, doc.dump());
  const fs::path dir = scratch() / "methods41", one = scratch() / "methods41_run";
  REQUIRE(
      uavrhc_cli("sweep plan " + spec.string() + " --out " + dir.string() + " --quiet").status ==
      0);
  REQUIRE(uavrhc_cli("run " + scene("paper_scene_one.json") +
                     " --strategy fixed --horizon 8 --no-render --no-viewer --quiet --out " +
                     one.string())
              .status == 0);
  uavrhc::write_file_atomically(one / "outcome.json",
                                R"({"status": "ok", "exit_status": 0, "wall_s": 0.5})");
  for (const std::string& id : ids_of(dir)) {
    for (const char* f : {"outcome.json", "summary.json", "steps.csv", "trajectory.csv"}) {
      fs::create_directories(dir / "runs" / id);
      fs::copy_file(one / f, dir / "runs" / id / f);
    }
  }
  const Result r = uavrhc_cli("sweep collect " + dir.string() + " --quiet");
  CHECK(r.status == 0);
  CHECK_THAT(r.err, Catch::Contains("figures not drawn: 41 methods, a figure shows at most 40"));
  CHECK_FALSE(fs::exists(dir / "figures"));
  const std::string md = uavrhc::read_file(dir / "summary.md");
  CHECK(std::count(md.begin(), md.end(), '\n') == 2 + 2 + 41);  // header, table head, rows
}

#ifdef UAVRHC_OMPL_EXE
TEST_CASE("uavrhc-ompl checks its arguments strictly, and an internal error is exit 1",
          "[sweep][ompl]") {
  const std::string ompl = std::string(UAVRHC_OMPL_EXE) + " " + scene("paper_scene_one.json");
  const fs::path out = scratch() / "ompl_never";
  // --time nan timed out at once and wrote files; --seed -1 and 2^64 passed silently.
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--time nan", "--time: expected a number in [0.001, 3600], got 'nan'"},
           {"--time inf", "--time: expected a number in [0.001, 3600]"},
           {"--time 1e-9", "--time: expected a number in [0.001, 3600]"},
           {"--seed -1", "--seed: expected an integer in [1, 4294967295] (digits only), got '-1'"},
           {"--seed 18446744073709551616", "--seed: expected an integer in [1, 4294967295]"},
           {"--seed 4294967296", "--seed: expected an integer in [1, 4294967295]"},
           {"--seed 0", "--seed: expected an integer in [1, 4294967295]"},
           {"--seed 0x10", "--seed: expected an integer in [1, 4294967295]"},
       }) {
    CAPTURE(args);
    const Result r = shell(ompl + " " + args + " --out " + out.string());
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains(message));
  }
  CHECK_FALSE(fs::exists(out));
  // Leading zeros are decimal (CLI11 reads "010" as octal 8 by itself).
  const fs::path ten = scratch() / "ompl_seed_ten";
  shell(ompl + " --seed 010 --time 0.05 --quiet --out " + ten.string());
  CHECK(read_json(ten / "summary.json")["seed"] == 10);
  // An exception that is not uavrhc's diagnosis of the input is exit 1, "internal error", as in
  // uavrhc (it was 2, "bad input"). Here std::filesystem's own on a file name past NAME_MAX,
  // which the scene loader lets through (planner/scene_file.cpp; the same in `uavrhc run`).
  const Result r = shell(std::string(UAVRHC_OMPL_EXE) + " " + std::string(300, 'x') +
                         ".json --out " + (scratch() / "ompl_internal").string());
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Catch::Contains("uavrhc-ompl: internal error: filesystem error"));
}
#endif
