#include "bench/solver_section.h"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "planner/internal/cbc_in_process.h"
#include "planner/internal/cbc_solver.h"
#include "planner/internal/cbc_worker_solver.h"
#include "planner/internal/milp_wire.h"
#include "planner/milp_solver.h"
#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "world/internal/fd_io.h"
#include "world/obstacle_boxes.h"

namespace uavrhc::bench {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The solve as it was before issue 12: a fork of this process per solve, the result through a
// pipe, a kill at the limit + 20 % + 0.5 s (planner/deadline.cpp, deleted).
class ForkPerSolve : public MilpSolver {
 public:
  MilpSolution solve(const MilpModel& model, const SolveOptions& given) override {
    const auto start = Clock::now();
    // The hints as CBC's arguments, as the worker and the in-process solver turn them.
    const SolveOptions options = internal::cbc_request(given);
    int fds[2];
    if (::pipe(fds) != 0) return {};
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(fds[0]);
      const std::string out =
          internal::encode_solution(internal::solve_cbc_in_process(model, options));
      if (!internal::write_all(fds[1], out)) ::_exit(3);
      ::_exit(0);
    }
    ::close(fds[1]);
    const double hard_s = std::min(options.time_limit_s * 1.2 + 0.5, 1e9);
    const auto hard =
        start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(hard_s));
    std::string out;
    char buffer[1 << 16];
    std::size_t n = 0;
    internal::ReadSome got;
    while ((got = internal::read_some_by(fds[0], buffer, sizeof buffer, n, hard)) ==
           internal::ReadSome::kData) {
      out.append(buffer, n);
    }
    ::close(fds[0]);
    const bool timed_out = got == internal::ReadSome::kDeadline;
    if (timed_out) ::kill(pid, SIGKILL);
    internal::waitpid_retrying(pid, nullptr, 0);
    MilpSolution s;
    if (timed_out) {
      s.status = SolveStatus::kNoSolutionTimeLimit;
    } else {
      s = internal::decode_solution(out);
    }
    s.solve_s = since(start);
    return s;
  }
  std::string describe() const override { return "cbc (fork per solve)"; }
};

// Records every call's wall time and the solver's CPU seconds.
class Recording : public MilpSolver {
 public:
  explicit Recording(std::unique_ptr<MilpSolver> inner) : inner_(std::move(inner)) {}
  MilpSolution solve(const MilpModel& model, const SolveOptions& options) override {
    const auto start = Clock::now();
    MilpSolution s = inner_->solve(model, options);
    wall.push_back(since(start));
    cpu.push_back(s.cpu_s);
    return s;
  }
  std::string describe() const override { return inner_->describe(); }
  const MilpSolver& inner() const { return *inner_; }
  std::vector<double> wall, cpu;

 private:
  std::unique_ptr<MilpSolver> inner_;
};

// CPU seconds spent anywhere on our behalf: this thread, reaped children (the forks), the
// running worker (its /proc schedstat, nanoseconds).
double cpu_everywhere(const MilpSolver& solver) {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  double s = static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  rusage r{};
  ::getrusage(RUSAGE_CHILDREN, &r);
  s += static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
       1e-6 * static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
  if (const auto* w = dynamic_cast<const internal::CbcWorkerSolver*>(&solver);
      w != nullptr && w->worker_pid() > 0) {
    if (FILE* f =
            std::fopen(("/proc/" + std::to_string(w->worker_pid()) + "/schedstat").c_str(), "r")) {
      unsigned long long ns = 0;
      if (std::fscanf(f, "%llu", &ns) == 1) s += 1e-9 * static_cast<double>(ns);
      std::fclose(f);
    }
  }
  return s;
}

struct Mode {
  std::string name;
  std::function<std::unique_ptr<MilpSolver>()> make;
};

std::vector<Mode> modes() {
  CbcSolverConfig in_process;
  in_process.isolation = CbcIsolation::kInProcess;
  return {{"fork per solve (before)", [] { return std::make_unique<ForkPerSolve>(); }},
          {"worker (default)", [] { return make_cbc_solver(); }},
          {"in process", [in_process] { return make_cbc_solver(in_process); }}};
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

MilpModel trivial() {
  MilpModel m;
  const int b = m.add_binary("b", -1.0);
  m.add_row("r", {b}, {1.0}, MilpModel::Sense::kLe, 1.0);
  return m;
}

// As tests/hardening/solver_worker_test.cpp: 4000 items, 200 dense rows.
MilpModel hard_knapsack() {
  MilpModel m;
  std::uint32_t s = 12345;
  const auto next = [&s] {
    s = s * 1664525u + 1013904223u;
    return static_cast<double>(1 + (s >> 8) % 1000);
  };
  for (int j = 0; j < 4000; ++j) m.add_binary("x" + std::to_string(j), -next());
  for (int i = 0; i < 200; ++i) {
    std::vector<int> cols(4000);
    std::vector<double> w(4000);
    double total = 0;
    for (int j = 0; j < 4000; ++j) {
      cols[static_cast<std::size_t>(j)] = j;
      w[static_cast<std::size_t>(j)] = next();
      total += w[static_cast<std::size_t>(j)];
    }
    m.add_row("w" + std::to_string(i), cols, w, MilpModel::Sense::kLe, std::floor(total / 4));
  }
  return m;
}

std::string ms(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", s * 1e3);
  return b;
}

// Scene one's `full` (two solves: the M* search's, then the plan's) as `uavrhc run --strategy
// full` flies it, in a worker of its own, and as `compare` flies it, in a worker that has
// solved the fixed horizons and the other strategies first (issue 31: "find where the cold
// 0.1 s goes"). The worker's CPU seconds tell a cold process from a loaded machine.
json cold_start_block(const Scene& scene, const ObstacleSet& boxes) {
  std::printf(
      "\nCold start: paper scene one, `full` (the M* search's solve, then the plan's), each "
      "case in a new worker:\n\n");
  std::printf(
      "| case | pre-flight solve (s) | plan solve (s) | total (s) | CBC CPU (s) |\n"
      "|---|---|---|---|---|\n");
  json rows = json::array();
  const auto fly = [&](const std::string& name, Recording& rec) {
    RunOptions options;
    options.solver = &rec;
    rec.cpu.clear();
    const RunResult r = run_strategy({"full"}, scene, boxes, options);
    double cpu = 0;
    for (double c : rec.cpu) cpu += c;
    std::printf("| %s | %.3f | %.3f | %.3f | %.3f |\n", name.c_str(), r.preflight_solve_s,
                r.max_solve_s(), r.total_solve_s(), cpu);
    rows.push_back({{"case", name},
                    {"preflight_s", r.preflight_solve_s},
                    {"plan_s", r.max_solve_s()},
                    {"total_s", r.total_solve_s()},
                    {"cpu_s", cpu}});
  };
  {
    Recording alone(make_cbc_solver());
    fly("alone (as `run`)", alone);
    fly("alone, again in the same worker", alone);
  }
  {
    Recording after(make_cbc_solver());
    RunOptions options;
    options.solver = &after;
    for (int n : {5, 8, 10, 14, 19}) run_strategy({"fixed", n}, scene, boxes, options);
    for (const char* name : {"fuel", "realtime", "adaptive"}) {
      run_strategy({name}, scene, boxes, options);
    }
    fly("after the other strategies (as in `compare`)", after);
  }
  CbcSolverConfig in_process;
  in_process.isolation = CbcIsolation::kInProcess;
  Recording here(make_cbc_solver(in_process));
  fly("in process", here);
  return rows;
}

// A trivial model solved `repeats` times by each mode: the overhead beyond CBC's own time.
json trivial_overhead(const std::vector<Mode>& all, int repeats) {
  std::printf("\n### Solver: per-solve overhead beyond CBC's own time (issue 12)\n\n");
  std::printf("A trivial model (one binary, one row), %d solves each, after one warm-up:\n\n",
              repeats);
  std::printf(
      "| mode | median wall (ms) | p90 wall (ms) | median wall - CPU (ms) | CPU outside CBC per "
      "solve (ms) |\n|---|---|---|---|---|\n");
  json jt = json::array();
  const MilpModel t = trivial();
  for (const Mode& mode : all) {
    Recording rec(mode.make());
    rec.solve(t, SolveOptions{});  // the worker starts here
    rec.wall.clear();
    rec.cpu.clear();
    const double cpu0 = cpu_everywhere(rec.inner());
    for (int i = 0; i < repeats; ++i) rec.solve(t, SolveOptions{});
    double solver_cpu = 0;
    for (double c : rec.cpu) solver_cpu += c;
    const double outside = (cpu_everywhere(rec.inner()) - cpu0 - solver_cpu) / repeats;
    std::vector<double> over(rec.wall.size());
    for (std::size_t i = 0; i < over.size(); ++i) over[i] = rec.wall[i] - rec.cpu[i];
    std::printf("| %s | %s | %s | %s | %s |\n", mode.name.c_str(),
                ms(quantile(rec.wall, 0.5)).c_str(), ms(quantile(rec.wall, 0.9)).c_str(),
                ms(quantile(over, 0.5)).c_str(), ms(outside).c_str());
    jt.push_back({{"mode", mode.name},
                  {"cpu_outside_cbc_per_solve_s", outside},
                  {"median_wall_s", quantile(rec.wall, 0.5)},
                  {"p90_wall_s", quantile(rec.wall, 0.9)},
                  {"median_wall_minus_cpu_s", quantile(over, 0.5)}});
  }
  return jt;
}

// Paper scene one's receding run (fixed N = 8) with each mode, every MILP solve recorded.
json receding_overhead(const std::vector<Mode>& all, const std::filesystem::path& root) {
  const Scene scene = load_scene(root / "scenes/paper_scene_one.json");
  const ObstacleSet boxes = extract_obstacles(scene);
  std::printf("\nA real receding run (paper scene one, fixed N = 8), every MILP solve:\n\n");
  std::printf(
      "| mode | solves | sum wall (s) | sum CPU (s) | median wall - CPU (ms) | "
      "mean wall - CPU (ms) | first solve wall - CPU (ms) | mean wall - CPU after the first (ms) | "
      "same trajectory |\n|---|---|---|---|---|---|---|---|---|\n");
  json jr = json::array();
  std::vector<double> reference;
  for (const Mode& mode : all) {
    Recording recording(mode.make());
    Recording* r = &recording;
    RunOptions options;
    options.solver = r;
    const RunResult run = run_strategy({"fixed", 8}, scene, boxes, options);
    std::vector<double> xs;
    for (const auto& s : run.trajectory.samples) {
      for (int a = 0; a < 3; ++a) xs.push_back(s.position[a]);
    }
    if (reference.empty()) reference = xs;
    std::vector<double> over(r->wall.size());
    double wall = 0, cpu = 0, sum_over = 0;
    for (std::size_t i = 0; i < over.size(); ++i) {
      over[i] = r->wall[i] - r->cpu[i];
      wall += r->wall[i];
      cpu += r->cpu[i];
      sum_over += over[i];
    }
    const double mean_over = over.empty() ? 0.0 : sum_over / static_cast<double>(over.size());
    // The first solve of a run starts the worker (posix_spawn, CBC's libraries loaded): a cost
    // paid once per process, shown apart from the per-solve overhead.
    const double first_over = over.empty() ? 0.0 : over.front();
    const double rest_over =
        over.size() < 2 ? 0.0 : (sum_over - first_over) / static_cast<double>(over.size() - 1);
    std::printf("| %s | %zu | %.3f | %.3f | %s | %s | %s | %s | %s |\n", mode.name.c_str(),
                over.size(), wall, cpu, ms(quantile(over, 0.5)).c_str(), ms(mean_over).c_str(),
                ms(first_over).c_str(), ms(rest_over).c_str(), xs == reference ? "yes" : "NO");
    jr.push_back({{"mode", mode.name},
                  {"solves", over.size()},
                  {"sum_wall_s", wall},
                  {"sum_cpu_s", cpu},
                  {"median_wall_minus_cpu_s", quantile(over, 0.5)},
                  {"mean_wall_minus_cpu_s", mean_over},
                  {"first_wall_minus_cpu_s", first_over},
                  {"mean_wall_minus_cpu_after_first_s", rest_over},
                  {"same_trajectory", xs == reference}});
  }
  return jr;
}

// A hard root (a dense knapsack) with a 1 s limit: when each mode returns, with what.
json hard_root(const std::vector<Mode>& all) {
  std::printf(
      "\nA hard root (dense knapsack, 4000 binaries x 200 rows, `-preprocess off`, a "
      "complete MIP start), limit 1 s:\n\n");
  std::printf("| mode | returned after (s) | status | incumbent |\n|---|---|---|---|\n");
  json jh = json::array();
  const MilpModel hard = hard_knapsack();
  SolveOptions ho;
  ho.time_limit_s = 1.0;
  ho.solver_arguments = {"-preprocess", "off"};
  for (const auto& c : hard.columns()) ho.mip_start.emplace_back(c.name, 0.0);
  for (const Mode& mode : all) {
    const auto solver = mode.make();
    const auto start = Clock::now();
    const MilpSolution s = solver->solve(hard, ho);
    const double wall = since(start);
    std::printf("| %s | %.3f | %s | %s |\n", mode.name.c_str(), wall, to_string(s.status).c_str(),
                s.has_solution() ? std::to_string(s.objective).c_str() : "none");
    jh.push_back({{"mode", mode.name},
                  {"returned_s", wall},
                  {"status", to_string(s.status)},
                  {"objective", s.has_solution() ? json(s.objective) : json(nullptr)}});
  }
  return jh;
}

}  // namespace

json solver_section(const std::filesystem::path& root, bool quick) {
  const std::vector<Mode> all = modes();
  json out;
  out["trivial"] = trivial_overhead(all, quick ? 50 : 200);
  out["receding"] = receding_overhead(all, root);
  out["hard_root"] = hard_root(all);
  const Scene scene = load_scene(root / "scenes/paper_scene_one.json");
  out["cold_start"] = cold_start_block(scene, extract_obstacles(scene));
  return out;
}

}  // namespace uavrhc::bench
