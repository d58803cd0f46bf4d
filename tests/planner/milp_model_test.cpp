#include "planner/milp_model.h"

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "planner/internal/cbc_solver.h"
#include "planner/planner.h"

using namespace uavrhc;

namespace {

// max 5x + 4y + 3z s.t. 2x + 3y + z <= 5, 4x + y + 2z <= 11, 3x + 4y + 2z <= 8, x,y,z in
// {0,1,2,...}: by enumeration (x <= 2, y <= 1, z <= 5) the optimum is x = 2, z = 1: 13.
MilpModel small_ip() {
  MilpModel m;
  const int x = m.add_column("x", 0, 10, -5, true);
  const int y = m.add_column("y", 0, 10, -4, true);
  const int z = m.add_column("z", 0, 10, -3, true);
  m.add_row("c1", {x, y, z}, {2, 3, 1}, MilpModel::Sense::kLe, 5);
  m.add_row("c2", {x, y, z}, {4, 1, 2}, MilpModel::Sense::kLe, 11);
  m.add_row("c3", {x, y, z}, {3, 4, 2}, MilpModel::Sense::kLe, 8);
  return m;
}

double brute_force_small_ip() {
  double best = 0;
  for (int x = 0; x <= 10; ++x)
    for (int y = 0; y <= 10; ++y)
      for (int z = 0; z <= 10; ++z)
        if (2 * x + 3 * y + z <= 5 && 4 * x + y + 2 * z <= 11 && 3 * x + 4 * y + 2 * z <= 8)
          best = std::min(best, -5.0 * x - 4.0 * y - 3.0 * z);
  return best;
}

}  // namespace

TEST_CASE("CBC solves a small integer program to the brute-force optimum", "[planner][milp]") {
  const MilpModel m = small_ip();
  const MilpSolution s = solve_with_cbc(m, CbcOptions{});
  REQUIRE(s.status == SolveStatus::kOptimal);
  CHECK(s.objective == Approx(brute_force_small_ip()).margin(1e-9));
  CHECK(s.objective == Approx(-13.0));
  CHECK(m.max_violation(s.values) < 1e-9);
}

TEST_CASE("solve statuses are values with the documented names", "[planner][milp]") {
  MilpModel m;
  const int b = m.add_binary("b");
  m.add_row("r", {b}, {1.0}, MilpModel::Sense::kGe, 2.0);
  CHECK(solve_with_cbc(m, CbcOptions{}).status == SolveStatus::kInfeasible);
  CbcOptions zero;
  zero.time_limit_s = 0.0;
  CHECK(solve_with_cbc(small_ip(), zero).status == SolveStatus::kNoSolutionTimeLimit);
  CHECK(to_string(SolveStatus::kOptimal) == "optimal");
  CHECK(to_string(SolveStatus::kFeasibleTimeLimit) == "feasible_time_limit");
  CHECK(to_string(SolveStatus::kInfeasible) == "infeasible");
  CHECK(to_string(SolveStatus::kNoSolutionTimeLimit) == "no_solution_time_limit");
  CHECK(to_string(SolveStatus::kError) == "error");
}

TEST_CASE("LP and MPS exports read back in glpsol with the same optimum", "[planner][milp][glpk]") {
  const MilpModel m = small_ip();
  const auto dir = std::filesystem::temp_directory_path() / "uavrhc_milp_model_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "m.lp") << m.write_lp();
  std::ofstream(dir / "m.mps") << m.write_mps();
  for (const std::string& fmt : {std::string("--lp m.lp"), std::string("--mps m.mps")}) {
    const std::string cmd = "cd " + dir.string() + " && glpsol " + fmt + " -o out.txt > log.txt";
    REQUIRE(std::system(cmd.c_str()) == 0);
    std::ifstream in(dir / "out.txt");
    std::string line;
    double objective = 1e300;
    while (std::getline(in, line)) {
      const auto pos = line.find("Objective:");
      if (pos != std::string::npos) {
        std::sscanf(line.c_str() + line.find('=') + 1, "%lf", &objective);
      }
    }
    INFO(fmt);
    CHECK(objective == Approx(-13.0).epsilon(1e-9));
  }
}
