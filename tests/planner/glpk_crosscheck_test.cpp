#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "planner/internal/horizon_problem.h"
#include "planner/internal/receding_horizon.h"
#include "test_solver.h"
#include "test_support.h"

using namespace uavrhc;

namespace {

// Runs glpsol on an exported model and reads the objective from its report.
double glpsol_objective(const std::filesystem::path& dir, const std::string& args) {
  const std::string cmd = "cd '" + dir.string() + "' && glpsol " + args +
                          " --tmlim 120 -o glpsol_out.txt > glpsol_log.txt 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream in(dir / "glpsol_out.txt");
  std::string line;
  bool optimal = false;
  double objective = 1e300;
  while (std::getline(in, line)) {
    if (line.find("INTEGER OPTIMAL") != std::string::npos) optimal = true;
    if (line.rfind("Objective:", 0) == 0) {
      std::sscanf(line.c_str() + line.find('=') + 1, "%lf", &objective);
    }
  }
  REQUIRE(optimal);
  return objective;
}

}  // namespace

TEST_CASE("CBC's optimum of P(0, N) equals glpsol's on random scenes", "[planner][glpk]") {
  const auto dir = std::filesystem::temp_directory_path() / "uavrhc_glpk_crosscheck";
  std::filesystem::create_directories(dir);
  int compared = 0;
  for (unsigned seed = 100; seed < 110; ++seed) {
    auto [s, o] = test::random_scene(seed);
    for (Avoidance mode : {Avoidance::kSegments, Avoidance::kSamples}) {
      s.planner.avoidance = mode;
      const int n = 4 + static_cast<int>(seed % 5);  // N = 4..8 keeps glpsol fast
      const HorizonProblem p(s, o, s.mission.start, n);
      const MilpSolution r = test::solve(p.model());
      REQUIRE(r.status == SolveStatus::kOptimal);
      const bool use_mps = seed % 2 == 1;
      std::ofstream(dir / "p.lp") << p.model().write_lp();
      std::ofstream(dir / "p.mps") << p.model().write_mps();
      const double g = glpsol_objective(dir, use_mps ? "--mps p.mps" : "--lp p.lp");
      INFO("seed " << seed << " " << to_string(mode) << " N " << n << " binaries " << p.binaries()
                   << (use_mps ? " (MPS)" : " (LP)"));
      CHECK(r.objective == Approx(g).epsilon(1e-6));
      // The planner's path: constraint generation over the merged boxes, split variables.
      const HorizonSolve h = solve_horizon(s, o, s.mission.start, 0, n, {}, SolveContext{});
      REQUIRE(h.record.status == SolveStatus::kOptimal);
      CHECK(h.record.objective == Approx(g).epsilon(1e-6));
      ++compared;
    }
  }
  CHECK(compared == 20);
}
