#include "app/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "app/internal/verification_json.h"
#include "planner/strategy.h"

namespace uavrhc::app {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

SolveFigures figures(const RunResult& r) {
  SolveFigures f;
  f.solves = r.solves_count();
  f.total_s = r.total_solve_s();
  f.preflight_s = r.preflight_solve_s;
  f.cpu_s = r.total_cpu_s();
  // A run flown without in-flight solves (full: its one solve is the flight plan) reports
  // that solve as its per-solve figure.
  const bool any_in_flight = r.inflight_count() > 0;
  f.mean_s = any_in_flight ? r.inflight_mean_s() : r.mean_solve_s();
  f.max_s = any_in_flight ? r.inflight_max_s() : r.max_solve_s();
  f.nodes = r.total_nodes();
  std::vector<double> per_solve;
  double binaries = 0.0;
  for (const SolveRecord& s : r.solves) {
    if (!any_in_flight || !s.preflight) per_solve.push_back(s.solve_s);
    f.max_binaries = std::max(f.max_binaries, s.binaries);
    binaries += s.binaries;
    if (s.fallback) ++f.fallbacks;
    if (s.status == SolveStatus::kFeasibleTimeLimit ||
        s.status == SolveStatus::kNoSolutionTimeLimit) {
      ++f.at_limit;
    }
  }
  f.median_s = median(per_solve);
  if (f.solves > 0) f.mean_binaries = binaries / f.solves;
  return f;
}

namespace {

using ordered_json = nlohmann::ordered_json;

// Rounds for readable JSON and tables without changing what a reader can compare (1e-9).
double clean(double x) { return std::abs(x) < 1e-12 ? 0.0 : x; }

// {"/planner/time_limit_s": {"value": 0.4, "reason": "..."}, ...}: what the run chose.
ordered_json chosen_json(const std::vector<ChosenValue>& chosen) {
  ordered_json j = ordered_json::object();
  for (const ChosenValue& c : chosen) {
    ordered_json value;
    std::visit([&value](const auto& v) { value = v; }, c.value);
    j[c.field] = {{"value", value}, {"reason", c.reason}};
  }
  return j;
}

std::string value_text(const ChosenValue::Value& value) {
  return std::visit(
      [](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::string>) {
          return v;
        } else if constexpr (std::is_same_v<T, int>) {
          return std::to_string(v);
        } else {
          return fmt::format("{:g}", v);
        }
      },
      value);
}

}  // namespace

std::string chosen_lines(const std::vector<ChosenValue>& chosen) {
  std::string out;
  for (const ChosenValue& c : chosen) {
    out += fmt::format("  chosen: {} = {} ({})\n", c.field, value_text(c.value), c.reason);
  }
  return out;
}

std::string strategy_label(const RunResult& r) {
  return uavrhc::strategy_label(strategy_info(r.strategy), r.horizon);
}

ordered_json run_json(const RunResult& r) {
  const SolveFigures f = figures(r);
  ordered_json j;
  j["strategy"] = r.strategy;
  j["horizon"] = r.horizon ? ordered_json(*r.horizon) : ordered_json(nullptr);
  j["reached"] = r.reached;
  j["arrival_step"] = r.arrival_step ? ordered_json(*r.arrival_step) : ordered_json(nullptr);
  j["cost"] = clean(r.cost);
  j["solves"] = f.solves;
  j["total_solve_s"] = f.total_s;
  j["mean_solve_s"] = f.mean_s;
  j["median_solve_s"] = f.median_s;
  j["max_solve_s"] = f.max_s;
  j["preflight_solve_s"] = f.preflight_s;
  j["total_cpu_s"] = f.cpu_s;
  j["nodes"] = f.nodes;
  j["max_binaries"] = f.max_binaries;
  j["mean_binaries"] = f.mean_binaries;
  j["fallbacks"] = f.fallbacks;
  j["solves_at_limit"] = f.at_limit;
  j["m_min"] = r.m_min;
  j["m_star"] = r.m_star ? ordered_json(*r.m_star) : ordered_json(nullptr);
  j["n0"] = r.n0 ? ordered_json(*r.n0) : ordered_json(nullptr);
  j["m_star_source"] =
      r.m_star_source.empty() ? ordered_json(nullptr) : ordered_json(r.m_star_source);
  j["terminal_cost"] = to_string(r.settings.terminal_cost.value_or(TerminalCost::kGoal));
  if (r.graph_built) {
    ordered_json g;
    g["cell_m"] = r.graph_cell_m;
    g["nodes"] = r.graph_nodes;
    g["waypoints"] = r.graph_waypoints;
    g["build_s"] = r.graph_build_s;
    j["cost_to_go_graph"] = g;
  } else {
    j["cost_to_go_graph"] = nullptr;
  }
  j["reason"] = r.reason;
  j["preset"] = to_string(r.settings.preset);
  j["chosen"] = chosen_json(r.chosen);
  return j;
}

std::string summary_json(const Scene& scene, const StrategyOutcome& outcome) {
  ordered_json j;
  j["scene"] = scene.world.name;
  j["scene_file"] = scene.world.file.string();
  j.update(run_json(outcome.result));
  j["dt"] = scene.planner.dt;
  j["avoidance"] = to_string(scene.planner.avoidance);
  j["formulation"] = to_string(scene.planner.formulation);
  j["limit_norm"] = to_string(scene.mission.vehicle.limit_norm);
  j["verification"] = verification_json(outcome.verification);
  if (scene.disturbance.active()) {
    // What the flight met (issue 32): its verification above judged the dense flown path.
    const RunResult& r = outcome.result;
    const Disturbance& d = scene.disturbance;
    const auto vec = [](const Eigen::Vector3d& v) { return ordered_json{v.x(), v.y(), v.z()}; };
    j["disturbance"] = {{"seed", d.seed},
                        {"robust", scene.planner.robust},
                        {"wind_m_s", vec(d.wind)},
                        {"gust_sigma_m_s", vec(d.gust_sigma)},
                        {"accel_scale", vec(d.accel_scale)},
                        {"step_s", d.step_s},
                        {"max_deviation_m", clean(r.max_deviation_m())},
                        {"flown_samples", r.flown_dense.size()}};
  }
  return j.dump(2) + "\n";
}

namespace {

// A solve's fields in steps.csv's column order, each with its format there: the one list
// behind steps.csv's header, its rows and solve_json().
template <typename Field>
void solve_fields(const SolveRecord& s, Field&& field) {
  field("k", s.k, "{}");
  field("horizon", s.horizon, "{}");
  field("obstacles", s.obstacles, "{}");
  field("binaries", s.binaries, "{}");
  field("constraints", s.constraints, "{}");
  field("status", to_string(s.status), "{}");
  field("objective", clean(s.objective), "{:.10g}");
  field("solve_s", s.solve_s, "{:.6f}");
  field("nodes", s.nodes, "{}");
  field("preflight", s.preflight, "{:d}");  // 1 or 0
  field("fallback", s.fallback, "{:d}");
  field("rounds", s.rounds, "{}");
  field("cpu_s", s.cpu_s, "{:.6f}");
}

}  // namespace

std::string steps_csv_header() {
  std::string header;
  solve_fields(SolveRecord{}, [&header](const char* name, const auto&, const char*) {
    header += header.empty() ? name : std::string(",") + name;
  });
  return header;
}

std::string steps_csv(const RunResult& r) {
  std::string out = steps_csv_header() + "\n";
  for (const SolveRecord& s : r.solves) {
    const char* separator = "";
    solve_fields(s, [&](const char*, const auto& value, const char* format) {
      out += separator + fmt::format(fmt::runtime(format), value);
      separator = ",";
    });
    out += "\n";
  }
  return out;
}

ordered_json solve_json(const SolveRecord& s) {
  ordered_json j;
  solve_fields(s, [&j](const char* name, const auto& value, const char*) { j[name] = value; });
  return j;
}

std::string table_csv(const std::vector<StrategyOutcome>& outcomes) {
  std::string out =
      "strategy,horizon,solves,total_solve_s,mean_solve_s,max_solve_s,arrival_step,cost,reached,"
      "preflight_solve_s,m_star,nodes,max_binaries,collision_free,min_clearance_m\n";
  for (const StrategyOutcome& o : outcomes) {
    const RunResult& r = o.result;
    const SolveFigures f = figures(r);
    const bool fixed_like = strategy_info(r.strategy).fixed_horizon;
    out += fmt::format(
        "{},{},{},{:.6f},{:.6f},{:.6f},{},{:.6f},{},{:.6f},{},{},{},{},{:.4f}\n", r.strategy,
        fixed_like && r.horizon ? std::to_string(*r.horizon) : "", f.solves, f.total_s, f.mean_s,
        f.max_s, r.arrival_step ? std::to_string(*r.arrival_step) : "", clean(r.cost),
        r.reached ? "true" : "false", f.preflight_s, r.m_star ? std::to_string(*r.m_star) : "",
        f.nodes, f.max_binaries, o.verification.collision_free ? "true" : "false",
        o.verification.min_clearance_m);
  }
  return out;
}

std::string table_markdown(const Scene& scene, const std::vector<StrategyOutcome>& outcomes) {
  std::string out = fmt::format(
      "# {}: strategies compared (the form of the paper's Table 2)\n\n"
      "dt = {} s, weights a = {}, b = {}, c = {}, avoidance `{}`, formulation `{}`, limit norm "
      "`{}`. Times are CBC wall-clock seconds on this machine; mean and max are over the "
      "in-flight solves (the adaptive strategy's pre-flight M* solve is its own column and "
      "counts in the total).\n\n",
      scene.world.name, scene.planner.dt, scene.planner.weights.a, scene.planner.weights.b,
      scene.planner.weights.c, to_string(scene.planner.avoidance),
      to_string(scene.planner.formulation), to_string(scene.mission.vehicle.limit_norm));
  out +=
      "| strategy | N | solves | total time s | mean time s | max time s | pre-flight s | M | "
      "cost | reached | collision free | min clearance m |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const StrategyOutcome& o : outcomes) {
    const RunResult& r = o.result;
    const SolveFigures f = figures(r);
    out += fmt::format(
        "| {} | {} | {} | {:.3f} | {:.4f} | {:.4f} | {} | {} | {:.2f} | {} | {} | {:.3f} |\n",
        strategy_label(r), r.horizon ? std::to_string(*r.horizon) : "-", f.solves, f.total_s,
        f.mean_s, f.max_s, f.preflight_s > 0 ? fmt::format("{:.3f}", f.preflight_s) : "-",
        r.arrival_step ? std::to_string(*r.arrival_step) : "-", r.cost, r.reached ? "yes" : "no",
        o.verification.collision_free ? "yes" : "NO", o.verification.min_clearance_m);
  }
  std::string notes;
  for (const StrategyOutcome& o : outcomes) {
    if (!o.result.reason.empty()) {
      notes += fmt::format("- {}: {}\n", strategy_label(o.result), o.result.reason);
    }
  }
  if (!notes.empty()) out += "\nNotes:\n\n" + notes;
  return out;
}

std::string human_summary(const Scene& scene, const StrategyOutcome& o) {
  const RunResult& r = o.result;
  const SolveFigures f = figures(r);
  std::string out = fmt::format("{}: {} — ", scene.world.name, strategy_label(r));
  if (r.reached) {
    out += fmt::format("reached the goal at step M = {} (t = {:g} s), cost {:.2f}\n",
                       *r.arrival_step, *r.arrival_step * scene.planner.dt, r.cost);
  } else {
    out += fmt::format("NOT reached: {} (cost so far {:.2f})\n", r.reason, r.cost);
  }
  out += fmt::format("  {} MILP solves, total {:.3f} s, in-flight mean {:.4f} s, max {:.4f} s",
                     f.solves, f.total_s, f.mean_s, f.max_s);
  if (f.preflight_s > 0) out += fmt::format(", pre-flight {:.3f} s", f.preflight_s);
  if (r.m_star) out += fmt::format("; M_min = {}, M* = {}", r.m_min, *r.m_star);
  out += "\n";
  out += chosen_lines(r.chosen);
  const VerificationReport& v = o.verification;
  if (v.collision_free) {
    out += fmt::format(
        "  verified collision free against {} buildings; min clearance {:.3f} m "
        "(step {}, near '{}')\n",
        scene.world.buildings.size(), v.min_clearance_m, v.min_clearance_k,
        v.min_clearance_obstacle);
  } else {
    const Contact& c = v.contacts.front();
    out += fmt::format("  COLLISION: {} contact(s); first at step {} (t = {:.3f} s) with '{}'\n",
                       v.contacts.size(), c.k, c.t, c.obstacle);
  }
  if (!v.within_limits) out += "  OUTSIDE THE LIMITS: " + v.limit_violation + "\n";
  if (!r.flown_dense.empty()) {
    out += fmt::format(
        "  disturbed (seed {}{}): flown up to {:.3f} m off its plans, judged along the flown "
        "path at {:g} s\n",
        scene.disturbance.seed, scene.planner.robust ? ", robust" : "", r.max_deviation_m(),
        scene.disturbance.step_s);
  }
  if (const std::string note = solids_note(v); !note.empty()) out += "  " + note + "\n";
  return out;
}

}  // namespace uavrhc::app
