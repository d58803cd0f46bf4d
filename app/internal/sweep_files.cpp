#include "app/internal/sweep_files.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>
#include <string_view>

#include "app/report.h"
#include "app/sweep.h"
#include "planner/internal/json_field.h"
#include "planner/strategy.h"
#include "world/error.h"
#include "world/internal/json_limits.h"

namespace uavrhc::app {
namespace {

using nlohmann::json;
using uavrhc::internal::JsonField;

constexpr double kMaxSeconds = 1e9;  // any time a run reports, s
constexpr double kMaxCoordinate = 1e7;

json parse_json(const std::string& text, const std::string& file) {
  uavrhc::internal::check_json_depth(text, file);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: not valid JSON: {}", file, e.what()));
  }
}

// `text`, the JSON of `file`, as an object whose fields `read(top)` reads.
template <typename Read>
auto read_object(const std::string& text, const std::string& file, Read&& read) {
  const json root = parse_json(text, file);
  JsonField top(root, &file, "");
  top.object();
  return read(top);
}

// The field `key`: required; null allowed when `nullable` (returns false for null).
bool present(JsonField& object, const std::string& key, bool nullable) {
  const JsonField f = object.at(key);  // "missing (required)"
  if (f.value().is_null()) {
    if (!nullable) f.expected("a value (not null)");
    return false;
  }
  return true;
}

std::string hex_id(const JsonField& f) {
  const std::string s = f.string();
  if (s.size() != 16 || s.find_first_not_of("0123456789abcdef") != std::string::npos) {
    f.expected("16 hex digits");
  }
  return s;
}

double finite(const JsonField& f, double lo, double hi) { return f.number(lo, hi); }

Eigen::Vector3d point(const JsonField& f) {
  if (!f.value().is_array() || f.value().size() != 3) f.expected("[x, y, z]");
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) p[i] = finite(f.element(i), -kMaxCoordinate, kMaxCoordinate);
  return p;
}

PlannedRun read_run(JsonField r) {
  r.object();
  PlannedRun run;
  run.id = hex_id(r.at("id"));
  run.case_id = hex_id(r.at("case"));
  run.scene = r.at("scene").non_empty_string();
  if (present(r, "pair", true)) run.pair = r.at("pair").integer(0, 9999);
  const bool start = present(r, "start", true), goal = present(r, "goal", true);
  if (start != goal) r.fail("start and goal: expected both points or both null");
  if (start) {
    run.start = point(r.at("start"));
    run.goal = point(r.at("goal"));
  }
  JsonField m = r.at("method").object();
  run.strategy = m.at("strategy").non_empty_string();
  std::vector<std::string> known = strategy_names();
  known.push_back("ompl");
  if (std::find(known.begin(), known.end(), run.strategy) == known.end()) {
    m.at("strategy").expected("a strategy of sweep plan");
  }
  if (run.strategy != "ompl" && strategy_info(run.strategy).fixed_horizon) {
    run.horizon = m.at("horizon").integer(1, 1000);
  }
  if (run.strategy == "ompl") {
    const JsonField p = m.at("planner");
    run.planner = p.non_empty_string();
    if (std::none_of(std::begin(kOmplPlanners), std::end(kOmplPlanners),
                     [&](const char* name) { return *run.planner == name; })) {
      p.expected("an OMPL planner");
    }
    run.time_s = m.at("time_s").number(0, 3600, true);
    run.seed = m.at("seed").integer(0, 1LL << 54);
  }
  run.overrides = r.at("overrides").object().value();
  run.repeat = r.at("repeat").integer(0, 999);
  return run;
}

}  // namespace

SweepPlan parse_sweep_plan(const std::string& text, const std::string& file) {
  if (text.size() > kMaxPlanBytes) {
    throw Error(fmt::format("{}: larger than {} bytes", file, kMaxPlanBytes));
  }
  return read_object(text, file, [&](JsonField& top) {
    SweepPlan plan;
    if (top.has("sweep")) plan.sweep = top.at("sweep").string();
    const JsonField runs = top.at("runs");
    if (!runs.value().is_array() || runs.value().empty()) {
      runs.expected("a non-empty list of runs (sweep plan writes at least one)");
    }
    if (runs.value().size() > static_cast<std::size_t>(kMaxSweepRuns)) {
      runs.fail(fmt::format("more than {} runs", kMaxSweepRuns));
    }
    std::set<std::string> ids;
    for (std::size_t i = 0; i < runs.value().size(); ++i) {
      const JsonField r = runs.element(i);
      PlannedRun run = read_run(r);
      if (!ids.insert(run.id).second) {
        JsonField(r.value().at("id"), &file, r.pointer() + "/id")
            .fail("this id is another run's too");
      }
      plan.runs.push_back(std::move(run));
    }
    return plan;
  });
}

RunOutcome parse_run_outcome(const std::string& text, const std::string& file) {
  return read_object(text, file, [](JsonField& top) {
    RunOutcome o;
    const JsonField status = top.at("status");
    o.status = status.non_empty_string();
    const std::set<std::string> known = {"ok", "failed", "bad_input", "timeout", "crashed"};
    if (known.count(o.status) == 0) status.expected("ok, failed, bad_input, timeout or crashed");
    o.exit_status = top.at("exit_status").integer(0, 255);
    o.wall_s = top.at("wall_s").number(0, kMaxSeconds);
    return o;
  });
}

RunSummary parse_run_summary(const std::string& text, const std::string& file) {
  return read_object(text, file, [](JsonField& top) {
    RunSummary s;
    s.reached = top.at("reached").boolean();
    if (present(top, "arrival_step", true)) {
      s.arrival_step = top.at("arrival_step").integer(0, kMaxArrivalStep);
    }
    if (present(top, "cost", true)) {
      s.cost = finite(top.at("cost"), 0, 1e300);
    }
    s.solves = top.at("solves").integer(0, static_cast<long long>(kMaxSweepSolves));
    s.total_solve_s = top.at("total_solve_s").number(0, kMaxSeconds);
    s.mean_solve_s = top.at("mean_solve_s").number(0, kMaxSeconds);
    s.max_solve_s = top.at("max_solve_s").number(0, kMaxSeconds);
    s.dt = top.at("dt").number(0, 3600, true);
    s.reason = top.at("reason").string();
    JsonField v = top.at("verification").object();
    s.collision_free = v.at("collision_free").boolean();
    s.within_limits = v.at("within_limits").boolean();
    if (present(v, "min_clearance_m", true)) {
      s.min_clearance_m = finite(v.at("min_clearance_m"), -kMaxCoordinate, kMaxCoordinate);
    }
    return s;
  });
}

namespace {

constexpr const char* kStepsColumns[] = {
    "k",       "horizon", "obstacles", "binaries", "constraints", "status", "objective",
    "solve_s", "nodes",   "preflight", "fallback", "rounds",      "cpu_s"};

struct StepsLine {
  const std::string& file;
  int number;
  [[noreturn]] void fail(int column, const std::string& what, std::string_view got) const {
    throw Error(fmt::format(
        "{}: line {}: column '{}': expected {}, got '{}'", file, number, kStepsColumns[column],
        what, got.size() > 40 ? std::string(got.substr(0, 37)) + "..." : std::string(got)));
  }
  // Optional '-' and at most 18 digits, nothing else, in [lo, hi].
  std::int64_t integer(int column, std::string_view f, std::int64_t lo, std::int64_t hi) const {
    const std::string what = fmt::format("an integer in [{}, {}]", lo, hi);
    const std::size_t digits = f.size() - (!f.empty() && f[0] == '-');
    if (digits == 0 || digits > 18 ||
        f.find_first_not_of("0123456789", f.size() - digits) != std::string_view::npos) {
      fail(column, what, f);
    }
    const std::int64_t v = std::strtoll(std::string(f).c_str(), nullptr, 10);
    if (v < lo || v > hi) fail(column, what, f);
    return v;
  }
  double real(int column, std::string_view f, double lo, double hi) const {
    const std::string what = fmt::format("a finite number in [{:g}, {:g}]", lo, hi);
    const std::string s(f);
    char* end = nullptr;
    errno = 0;
    const double v = s.empty() ? 0.0 : std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v) ||
        !(v >= lo && v <= hi)) {
      fail(column, what, f);
    }
    return v;
  }
};

}  // namespace

void parse_steps_csv(const std::string& text, const std::string& file,
                     const std::function<void(const SolveRow&)>& each) {
  const std::string_view all(text);
  const std::size_t header_end = std::min(all.find('\n'), all.size());
  const std::string header = steps_csv_header();  // the columns as `uavrhc run` writes them
  if (all.substr(0, header_end) != header) {
    throw Error(fmt::format("{}: line 1: expected the header '{}'", file, header));
  }
  int number = 1;
  for (std::size_t at = header_end + 1; at < all.size();) {
    const std::size_t end = std::min(all.find('\n', at), all.size());
    const std::string_view line = all.substr(at, end - at);
    at = end + 1;
    ++number;
    if (line.empty()) continue;
    std::string_view f[13];
    std::size_t n = 0, from = 0;
    for (std::size_t i = 0; i <= line.size(); ++i) {
      if (i == line.size() || line[i] == ',') {
        if (n < 13) f[n] = line.substr(from, i - from);
        ++n;
        from = i + 1;
      }
    }
    if (n != 13) {
      throw Error(fmt::format("{}: line {}: expected 13 fields, got {}", file, number, n));
    }
    const StepsLine l{file, number};
    constexpr std::int64_t kInt32 = std::numeric_limits<std::int32_t>::max();
    SolveRow row;
    row.k = l.integer(0, f[0], 0, kMaxArrivalStep);
    row.horizon = l.integer(1, f[1], 0, 100000);
    row.obstacles = l.integer(2, f[2], 0, kInt32);
    row.binaries = l.integer(3, f[3], 0, kInt32);
    row.constraints = l.integer(4, f[4], 0, kInt32);
    if (f[5].empty() || f[5].size() > 64 ||
        f[5].find_first_not_of(
            "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_ ") !=
            std::string_view::npos) {
      l.fail(5, "a status (at most 64 letters, digits, '_' or ' ')", f[5]);
    }
    row.status = std::string(f[5]);
    row.objective =
        l.real(6, f[6], -std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
    row.solve_s = l.real(7, f[7], 0, kMaxSeconds);
    row.nodes = l.integer(8, f[8], 0, std::int64_t{1} << 62);
    row.preflight = l.integer(9, f[9], 0, 1);
    row.fallback = l.integer(10, f[10], 0, 1);
    row.rounds = l.integer(11, f[11], 0, 1000000);
    row.cpu_s = l.real(12, f[12], 0, kMaxSeconds);
    each(row);
  }
}

}  // namespace uavrhc::app
