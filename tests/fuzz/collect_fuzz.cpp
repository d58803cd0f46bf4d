// libFuzzer harness: the files `uavrhc sweep collect` reads back (runs.json, a run's
// outcome.json, summary.json and steps.csv): the first byte picks the reader, the rest is the
// file. Any exception other than uavrhc::Error, or a value outside its documented range after
// a successful read, is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "app/internal/sweep_files.h"
#include "app/sweep.h"
#include "world/error.h"

namespace {

using namespace uavrhc::app;

void require(bool ok) {
  if (!ok) __builtin_trap();
}

void check_plan(const SweepPlan& plan) {
  require(!plan.runs.empty() && plan.runs.size() <= static_cast<std::size_t>(kMaxSweepRuns));
  std::set<std::string> ids;
  for (const PlannedRun& r : plan.runs) {
    require(r.id.size() == 16 && ids.insert(r.id).second && r.case_id.size() == 16);
    require(r.start.has_value() == r.goal.has_value());
    require(r.strategy != "fixed" || (r.horizon && *r.horizon >= 1 && *r.horizon <= 1000));
    require(r.strategy != "ompl" || (r.planner && r.time_s && std::isfinite(*r.time_s) && r.seed));
    require(r.overrides.is_object() && r.repeat >= 0 && r.repeat <= 999);
  }
}

void check_summary(const RunSummary& s) {
  require(!s.arrival_step || (*s.arrival_step >= 0 && *s.arrival_step <= kMaxArrivalStep));
  require(!s.cost || (std::isfinite(*s.cost) && *s.cost >= 0));
  require(std::isfinite(s.total_solve_s) && std::isfinite(s.max_solve_s) && s.dt > 0);
  require(!s.min_clearance_m || std::isfinite(*s.min_clearance_m));
}

void check_row(const SolveRow& r) {
  require(r.k >= 0 && std::isfinite(r.objective) && std::isfinite(r.solve_s) && r.solve_s >= 0);
  require(std::isfinite(r.cpu_s) && r.cpu_s >= 0 && (r.preflight == 0 || r.preflight == 1));
  require(!r.status.empty() && r.status.size() <= 64);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 4) {
      case 0:
        check_plan(parse_sweep_plan(text, "runs.json"));
        break;
      case 1: {
        const RunOutcome o = parse_run_outcome(text, "outcome.json");
        require(o.exit_status >= 0 && o.exit_status <= 255 && std::isfinite(o.wall_s));
        break;
      }
      case 2:
        check_summary(parse_run_summary(text, "summary.json"));
        break;
      default:
        parse_steps_csv(text, "steps.csv", check_row);
    }
  } catch (const uavrhc::Error&) {
  }
  return 0;
}
