#include "bench/city_section.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/report.h"
#include "bench/street_pairs.h"
#include "planner/city_generator.h"
#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "world/collision_check.h"
#include "world/enum_names.h"
#include "world/obstacle_boxes.h"

namespace uavrhc::bench {

namespace {

using nlohmann::json;

struct CityCase {
  std::string name;
  Scene scene;
  ObstacleSet obstacles;
};

struct Config {
  std::string label;
  StrategySpec spec;
  TerminalCost cost;
};

// Whether `cfg` is in the comma-separated `wanted` ("8", "8:cost_to_go", "adaptive:goal").
bool wanted(const Config& cfg, const std::string& wanted) {
  const std::string strategy =
      cfg.spec.name == "fixed" ? std::to_string(cfg.spec.horizon) : cfg.spec.name;
  if (wanted.empty()) return cfg.spec.name != "full";
  std::size_t from = 0;
  while (from <= wanted.size()) {
    const std::size_t comma = std::min(wanted.find(',', from), wanted.size());
    const std::string item = wanted.substr(from, comma - from);
    const std::size_t colon = item.find(':');
    const std::string s = item.substr(0, colon);
    const std::string cost = colon == std::string::npos ? "" : item.substr(colon + 1);
    if (s == strategy && (cost.empty() || cost == to_string(cfg.cost))) return true;
    from = comma + 1;
  }
  return false;
}

}  // namespace

// One "key=value" of apply_settings().
static void apply_setting(const std::string& key, const std::string& value, Scene& scene) {
  PlannerSettings& ps = scene.planner;
  if (key == "candidates") {
    ps.cost_to_go.candidates = std::stoi(value);
  } else if (key == "metric") {
    const auto metric = value_named(CostToGoSettings::kMetricNames, value);
    if (!metric) {
      throw std::runtime_error("--city-set metric: expected " +
                               quoted_names(CostToGoSettings::kMetricNames));
    }
    ps.cost_to_go.metric = *metric;
  } else if (key == "time_limit") {
    ps.time_limit_s = std::stod(value);
  } else if (key == "preflight") {
    ps.preflight_time_limit_s = std::stod(value);
  } else if (key == "rest") {
    ps.terminal_rest = value == "1";
  } else if (key == "n_max") {
    ps.adaptive.n_max = std::stoi(value);
  } else if (key == "gap") {
    ps.relative_gap = std::stod(value);
    if (!(ps.relative_gap >= 0.0 && ps.relative_gap <= 1.0))
      throw std::runtime_error("--city-set gap: expected a number in [0, 1], got " + value);
  } else if (key == "cover") {
    const auto cover = value_named(kCoverModeNames, value);
    if (!cover)
      throw std::runtime_error("--city-set cover: expected " + quoted_names(kCoverModeNames));
    scene.world.obstacles.cover = *cover;  // read before the obstacles are extracted
  } else if (key == "max_error") {
    scene.world.obstacles.max_error_m = std::stod(value);
    // The range the scene field obstacles.max_error_m accepts.
    if (!(scene.world.obstacles.max_error_m >= 0.1 && scene.world.obstacles.max_error_m <= 100))
      throw std::runtime_error("--city-set max_error: expected a number in [0.1, 100], got " +
                               value);
  } else if (key == "orientation") {
    const auto o = value_named(kBoxOrientationNames, value);
    if (!o) {
      throw std::runtime_error("--city-set orientation: expected " +
                               quoted_names(kBoxOrientationNames));
    }
    scene.world.obstacles.orientation = *o;  // read before the obstacles are extracted
  } else if (key == "generation_margin") {
    ps.generation_margin_m = std::stod(value);
    // The range the scene field planner.generation_margin_m accepts.
    if (!(*ps.generation_margin_m >= 0.0 && *ps.generation_margin_m <= 1000.0))
      throw std::runtime_error(
          "--city-set generation_margin: expected a number in [0, 1000], got " + value);
  } else {
    throw std::runtime_error("--city-set: unknown key " + key);
  }
}

// For measuring a setting across every city side by side.
void apply_settings(const std::string& settings, Scene& scene) {
  std::size_t from = 0;
  while (from < settings.size()) {
    const std::size_t comma = std::min(settings.find(',', from), settings.size());
    const std::string item = settings.substr(from, comma - from);
    from = comma + 1;
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos)
      throw std::runtime_error("--city-set: expected key=value, got " + item);
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    try {
      apply_setting(key, value, scene);
    } catch (const std::logic_error&) {  // std::stod / std::stoi: not a number
      throw std::runtime_error("--city-set " + key + ": expected a number, got " + value);
    }
  }
}

namespace {

// A configuration's row of the city table: sums and extremes over its flights.
struct ConfigRow {
  int reached = 0, clear = 0, fallbacks = 0, infeasible = 0;
  double kin_sum = 0.0, kin_max = 0.0;
  int kin_n = 0;
  double ratio_sum = 0.0, ratio_max = 0.0, m_min_sum = 0.0, inflight_max = 0.0, preflight_max = 0.0;
  std::vector<double> inflight, inflight_cpu, binaries, rows;
  double inflight_cpu_max = 0.0;
  int rounds_max = 0;
};

// The real tiles at street level (settings applied before their boxes are extracted) and the
// generated street-grid cities; `only`: one of them by name.
std::vector<CityCase> city_cases(const std::filesystem::path& root, const std::string& only,
                                 const std::string& settings) {
  std::vector<CityCase> cases;
  for (const char* tile : {"denhaag", "delft", "fuerth"}) {
    if (!only.empty() && only != tile) continue;
    const auto file = root / "scenes/cities" / (std::string(tile) + "_street.json");
    try {
      CityCase c{tile, load_scene(file), {}};
      apply_settings(settings, c.scene);  // cover=: the tile's boxes
      c.obstacles = extract_obstacles(c.scene);
      cases.push_back(std::move(c));
    } catch (const std::exception& e) {
      std::printf("\n(%s skipped: %s)\n", tile, e.what());
    }
  }
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    if (!only.empty() && only != fmt::format("grid{}", seed)) continue;
    StreetCityOptions o;
    o.seed = seed;
    CityCase c{fmt::format("grid{}", seed), generate_street_city(o), {}};
    c.obstacles = extract_obstacles(c.scene);
    cases.push_back(std::move(c));
  }
  return cases;
}

const std::vector<Config>& city_configs() {
  static const std::vector<Config> kConfigs = {
      {"N = 5", StrategySpec{"fixed", 5}, TerminalCost::kGoal},
      {"N = 5", StrategySpec{"fixed", 5}, TerminalCost::kCostToGo},
      {"N = 8", StrategySpec{"fixed", 8}, TerminalCost::kGoal},
      {"N = 8", StrategySpec{"fixed", 8}, TerminalCost::kCostToGo},
      {"N = 12", StrategySpec{"fixed", 12}, TerminalCost::kGoal},
      {"N = 12", StrategySpec{"fixed", 12}, TerminalCost::kCostToGo},
      {"adaptive", StrategySpec{"adaptive"}, TerminalCost::kGoal},
      {"adaptive", StrategySpec{"adaptive"}, TerminalCost::kCostToGo},
      // Only on request (--configs full): the long-horizon optimum M*, to tell the reference's
      // shortfall from the receding horizon's.
      {"full", StrategySpec{"full"}, TerminalCost::kGoal},
  };
  return kConfigs;
}

void print_city_header(int pairs, const std::string& settings) {
  std::printf(
      "\n### City scale at street level (issue 10)\n\n%d seeded start/goal pairs per city at "
      "the "
      "scene's start altitude, at least 60 %% of the map's diagonal apart; M_ref: a grid's "
      "(0.5-2 "
      "m "
      "cells) shortest path (inf-norm) flown rest to rest at the limits (a lower bound: it "
      "ignores "
      "turns). M_kin: the fewest steps of the planner's own discrete model from rest to rest: "
      "a breadth-first search over a (position, velocity) lattice with per-axis controls in "
      "{-a_max, 0, a_max} (vertical speed <= a_max dt), every step's chord clear of the "
      "inflated "
      "boxes by the planner's segment rule (turns included; the planner can beat it only by "
      "controls off the "
      "lattice). In-flight times are CBC wall clock (per-solve limit: the scene's, 1 s, unless "
      "--city-set says otherwise: %s); pre-flight includes the "
      "graph build. Every flight is verified against the real triangles. CPU: the CBC "
      "process's "
      "CPU seconds (the machine may be loaded; wall minus CPU is model building, the hand-over "
      "to "
      "the solver worker and waiting for a core). Rounds, binaries and rows: of the in-flight "
      "solves "
      "(max, median, median).\n\n",
      pairs, settings.empty() ? "no" : settings.c_str());
  std::printf(
      "| city | boxes | strategy | terminal | reached | collision free | M / M_ref mean | M / "
      "M_ref max | M / M_kin mean | M / M_kin max | M_min mean | in-flight max s | in-flight "
      "median s | pre-flight max s | "
      "fallbacks | in-flight infeasible | in-flight CPU max s | in-flight CPU median s | "
      "rounds "
      "max | binaries median | rows median "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
      "---|---|---|---|---|---|---|---|\n");
}

// One flight of `cfg` between the pair's points: its record, its figures added to `row`.
json fly_city_pair(const CityCase& c, const Config& cfg, const StreetPair& p,
                   const CollisionChecker& checker, const std::string& settings, ConfigRow& row) {
  Scene s = c.scene;
  s.mission.start.position = p.start;
  s.mission.goal.position = p.goal;
  s.planner.terminal_cost = cfg.cost;
  apply_settings(settings, s);
  const RunResult r = run_strategy(cfg.spec, s, c.obstacles);
  VerificationOptions vo;
  vo.radius = s.mission.vehicle.radius;
  vo.compute_clearance = false;
  const bool free = checker.verify(r.trajectory, vo).collision_free;
  row.clear += free;
  row.m_min_sum += r.m_min;
  if (r.reached && r.arrival_step) {
    ++row.reached;
    const double ratio = *r.arrival_step / p.m_ref;
    row.ratio_sum += ratio;
    row.ratio_max = std::max(row.ratio_max, ratio);
    if (p.m_kin) {
      const double kr = *r.arrival_step / static_cast<double>(*p.m_kin);
      row.kin_sum += kr;
      row.kin_max = std::max(row.kin_max, kr);
      ++row.kin_n;
    }
  }
  for (const SolveRecord& rec : r.solves) {
    if (rec.preflight) continue;
    row.inflight.push_back(rec.solve_s);
    row.inflight_max = std::max(row.inflight_max, rec.solve_s);
    row.inflight_cpu.push_back(rec.cpu_s);
    row.inflight_cpu_max = std::max(row.inflight_cpu_max, rec.cpu_s);
    row.binaries.push_back(rec.binaries);
    row.rows.push_back(rec.constraints);
    row.rounds_max = std::max(row.rounds_max, rec.rounds);
    row.fallbacks += rec.fallback;
  }
  if (std::any_of(r.solves.begin(), r.solves.end(), [](const SolveRecord& rec) {
        return !rec.preflight && rec.status == SolveStatus::kInfeasible;
      })) {
    ++row.infeasible;
  }
  row.preflight_max = std::max(row.preflight_max, r.preflight_solve_s + r.graph_build_s);
  json j = app::run_json(r);
  j["city"] = c.name;
  j["config"] = cfg.label;
  j.update(pair_json(p));
  j["collision_free"] = free;
  json steps = json::array();
  for (const SolveRecord& rec : r.solves) steps.push_back(json(app::solve_json(rec)));
  j["steps"] = steps;
  return j;
}

void print_city_row(const CityCase& c, const Config& cfg, const ConfigRow& row, int n) {
  std::printf(
      "| %s | %zu | %s | %s | %d/%d | %d/%d | %s | %s | %s | %s | %.1f | %.3f | %.3f | "
      "%.3f | "
      "%d | %d "
      "| %.3f | %.3f | %d | %.0f | %.0f |\n",
      c.name.c_str(), c.obstacles.boxes.size(), cfg.label.c_str(), to_string(cfg.cost).c_str(),
      row.reached, n, row.clear, n,
      row.reached ? fmt::format("{:.3f}", row.ratio_sum / row.reached).c_str() : "-",
      row.reached ? fmt::format("{:.3f}", row.ratio_max).c_str() : "-",
      row.kin_n ? fmt::format("{:.3f}", row.kin_sum / row.kin_n).c_str() : "-",
      row.kin_n ? fmt::format("{:.3f}", row.kin_max).c_str() : "-", n ? row.m_min_sum / n : 0.0,
      row.inflight_max, app::median(row.inflight), row.preflight_max, row.fallbacks, row.infeasible,
      row.inflight_cpu_max, app::median(row.inflight_cpu), row.rounds_max,
      app::median(row.binaries), app::median(row.rows));
  std::fflush(stdout);
}

}  // namespace

json city_section(const std::filesystem::path& root, int pairs, const std::string& only,
                  const std::string& configs, const std::string& settings) {
  const std::vector<CityCase> cases = city_cases(root, only, settings);
  print_city_header(pairs, settings);
  json out = json::array();
  for (const CityCase& c : cases) {
    const CollisionChecker checker(c.scene.world.buildings);
    std::string note;
    const std::vector<StreetPair> chosen = draw_street_pairs(c.scene, {&c.obstacles}, pairs, &note);
    if (!note.empty()) std::printf("| %s: %s |\n", c.name.c_str(), note.c_str());
    for (const Config& cfg : city_configs()) {
      if (!wanted(cfg, configs)) continue;
      ConfigRow row;
      for (const StreetPair& p : chosen) {
        out.push_back(fly_city_pair(c, cfg, p, checker, settings, row));
      }
      print_city_row(c, cfg, row, static_cast<int>(chosen.size()));
    }
  }
  return out;
}

}  // namespace uavrhc::bench
