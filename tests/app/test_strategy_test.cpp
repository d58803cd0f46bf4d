// A strategy defined only in a test file and registered through the table runs through
// `uavrhc run`, `compare` and the sweep (Snakemake) with no change to the app (issue 31).
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "shell.h"
#include "world/file_io.h"

namespace fs = std::filesystem;
using uavrhc::test::quoted;
using uavrhc::test::shell;

namespace {

const fs::path kProgram = UAVRHC_TEST_STRATEGY_EXE;  // tests/app/with_test_strategy/uavrhc
const fs::path kScenes = UAVRHC_SCENES_DIR;

}  // namespace

TEST_CASE("a registered test strategy runs through run, compare and the sweep",
          "[app][strategy][sweep]") {
  const fs::path dir = uavrhc::test::make_scratch("uavrhc_test_strategy");
  const std::string scene = (kScenes / "paper_scene_one.json").string();
  const auto run = shell(quoted(kProgram.string()) + " run " + quoted(scene) +
                             " --strategy seven --terminal-cost cost_to_go --no-render --no-viewer "
                             "--out " +
                             quoted((dir / "run").string()),
                         dir);
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  CHECK(run.out.find("Seven (N = 7)") != std::string::npos);
  const auto summary = nlohmann::json::parse(uavrhc::read_file(dir / "run" / "summary.json"));
  CHECK(summary["strategy"] == "seven");
  CHECK(summary["horizon"] == 7);
  CHECK(summary["reached"] == true);
  CHECK(summary["verification"]["collision_free"] == true);
  // Every solve of its flight at N = 7.
  const std::string steps = uavrhc::read_file(dir / "run" / "steps.csv");
  int rows = 0;
  for (std::size_t at = steps.find('\n'); at + 1 < steps.size(); at = steps.find('\n', at + 1)) {
    const std::size_t comma = steps.find(',', at + 1);
    CHECK(steps.substr(comma + 1, 2) == "7,");
    ++rows;
  }
  CHECK(rows > 5);
  // compare flies it after the others (its compare_order) with its label in the table.
  const auto compare = shell(quoted(kProgram.string()) + " compare " + quoted(scene) +
                                 " --horizons 8 --terminal-cost cost_to_go --no-render --no-viewer "
                                 "--quiet --out " +
                                 quoted((dir / "compare").string()),
                             dir);
  REQUIRE(compare.status == 0);
  CHECK(fs::exists(dir / "compare" / "seven" / "trajectory.csv"));
  CHECK(uavrhc::read_file(dir / "compare" / "table.md").find("| Seven (N = 7) | 7 |") !=
        std::string::npos);
  // A sweep planned by this program runs it (Snakemake calls the program that planned it).
  const fs::path spec = dir / "spec.json";
  uavrhc::write_file_atomically(spec, R"({"scenes": [")" + scene + R"("],
    "pairs": {"count": 2, "seed": 3, "min_distance": 0.5},
    "strategies": [{"strategy": "seven"}, {"strategy": "fixed", "horizon": 7}],
    "overrides": {"planner": {"terminal_cost": "cost_to_go"}}})");
  const fs::path sweep = dir / "sweep";
  const auto plan = shell(quoted(kProgram.string()) + " sweep plan " + quoted(spec.string()) +
                              " --out " + quoted(sweep.string()) + " --quiet",
                          dir);
  INFO(plan.err);
  REQUIRE(plan.status == 0);
  const auto swept = shell(quoted(kProgram.string()) + " sweep run " + quoted(sweep.string()) +
                               " --cores 1 --no-render --quiet",
                           dir);
  INFO(swept.err);
  REQUIRE(swept.status == 0);
  // results.csv: a row per run; its columns by the header's names (no field holds a comma but
  // the overrides, which are quoted: split on the first columns only).
  std::istringstream csv(uavrhc::read_file(sweep / "results.csv"));
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> header;
  for (std::istringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  std::map<std::string, std::map<std::string, std::string>> cost_by_pair;  // pair -> strategy
  while (std::getline(csv, line)) {
    // The overrides field is the only quoted one: take it out before splitting.
    const std::size_t q0 = line.find('"'), q1 = line.rfind('"');
    if (q0 != std::string::npos) line.erase(q0, q1 - q0 + 1);
    std::vector<std::string> f;
    for (std::istringstream r(line); std::getline(r, line, ',');) f.push_back(line);
    cost_by_pair[f[column("pair")]][f[column("strategy")]] = f[column("cost")];
  }
  REQUIRE(cost_by_pair.size() == 2);
  for (const auto& [pair, costs] : cost_by_pair) {
    INFO("pair " << pair);
    REQUIRE(costs.count("seven") == 1);
    REQUIRE(costs.count("fixed") == 1);
    // Algorithm 1 at N = 7 either way: the same flight.
    CHECK(costs.at("seven") == costs.at("fixed"));
  }
}
