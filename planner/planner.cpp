#include "planner/planner.h"

#include <algorithm>
#include <numeric>

namespace uavrhc {

int RunResult::solves_count() const { return static_cast<int>(solves.size()); }

double RunResult::total_solve_s() const {
  double t = 0.0;
  for (const auto& s : solves) t += s.solve_s;
  return t;
}

double RunResult::mean_solve_s() const {
  return solves.empty() ? 0.0 : total_solve_s() / static_cast<double>(solves.size());
}

double RunResult::max_solve_s() const {
  double t = 0.0;
  for (const auto& s : solves) t = std::max(t, s.solve_s);
  return t;
}

int RunResult::inflight_count() const {
  return static_cast<int>(std::count_if(solves.begin(), solves.end(),
                                        [](const SolveRecord& s) { return !s.preflight; }));
}

double RunResult::inflight_total_s() const {
  double t = 0.0;
  for (const auto& s : solves) {
    if (!s.preflight) t += s.solve_s;
  }
  return t;
}

double RunResult::inflight_mean_s() const {
  const int n = inflight_count();
  return n == 0 ? 0.0 : inflight_total_s() / n;
}

double RunResult::inflight_max_s() const {
  double t = 0.0;
  for (const auto& s : solves) {
    if (!s.preflight) t = std::max(t, s.solve_s);
  }
  return t;
}

double RunResult::total_cpu_s() const {
  double t = 0.0;
  for (const auto& s : solves) t += s.cpu_s;
  return t;
}

long RunResult::total_nodes() const {
  long n = 0;
  for (const auto& s : solves) n += s.nodes;
  return n;
}

double RunResult::max_deviation_m() const {
  double worst = 0.0;
  for (std::size_t k = 0; k < planned.size() && k + 1 < trajectory.samples.size(); ++k) {
    worst = std::max(worst, (trajectory.samples[k + 1].position - planned[k].position).norm());
  }
  return worst;
}

}  // namespace uavrhc
