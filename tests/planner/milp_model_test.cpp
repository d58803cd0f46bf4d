#include "planner/milp_model.h"

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "planner/planner.h"
#include "small_ip.h"
#include "test_solver.h"

using namespace uavrhc;
using uavrhc::test::small_ip;
using uavrhc::test::small_ip_optimum;

TEST_CASE("CBC solves a small integer program to the brute-force optimum", "[planner][milp]") {
  const MilpModel m = small_ip();
  const MilpSolution s = test::solve(m);
  REQUIRE(s.status == SolveStatus::kOptimal);
  CHECK(s.objective == Approx(small_ip_optimum()).margin(1e-9));
  CHECK(s.objective == Approx(-13.0));
  CHECK(m.max_violation(s.values) < 1e-9);
}

TEST_CASE("solve statuses are values with the documented names", "[planner][milp]") {
  MilpModel m;
  const int b = m.add_binary("b");
  m.add_row("r", {b}, {1.0}, MilpModel::Sense::kGe, 2.0);
  CHECK(test::solve(m).status == SolveStatus::kInfeasible);
  CHECK(test::solve(small_ip(), test::planner_options(0.0)).status ==
        SolveStatus::kNoSolutionTimeLimit);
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
