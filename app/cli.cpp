// uavrhc: the command-line program (cli_main: app/cli.h). Thin: parse, call the modules, write
// the outputs.
// Exit status: 0 success; 1 the run failed (goal not reached, collision found, the solver
// failed, an internal error); 2 bad input or usage (an Error naming the file and field).
#include "app/cli.h"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli_checks.h"
#include "app/figures.h"
#include "app/names.h"
#include "app/preflight.h"
#include "app/report.h"
#include "app/sweep.h"
#include "app/viewer_output.h"
#include "planner/milp_solver.h"
#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/scene_limits.h"
#include "planner/strategy.h"
#include "render/scene_view.h"
#include "world/collision_check.h"
#include "world/cover_measure.h"
#include "world/error.h"
#include "world/file_io.h"
#include "world/obstacle_boxes.h"
#include "world/trajectory.h"

namespace fs = std::filesystem;
using namespace uavrhc;

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

// An enum's names from its table, for CLI11's IsMember check and the help text.
template <typename Enum, std::size_t N>
std::vector<std::string> names_of(const EnumName<Enum> (&table)[N]) {
  std::vector<std::string> out;
  for (const auto& entry : table) out.emplace_back(entry.second);
  return out;
}

template <typename Enum, std::size_t N>
void add_enum_option(CLI::App* cmd, const std::string& flag, std::optional<std::string>& value,
                     const EnumName<Enum> (&table)[N]) {
  const std::vector<std::string> names = names_of(table);
  std::string help;
  for (const std::string& n : names) help += (help.empty() ? "" : " | ") + n;
  cmd->add_option(flag, value, help)->check(CLI::IsMember(names));
}

// Planner settings that the command line may override (unset: the scene file's value).
struct Overrides {
  std::optional<double> time_limit_s;
  std::optional<std::string> avoidance;
  std::optional<std::string> formulation;
  std::optional<int> max_steps;
  std::optional<int> n_ref;
  std::optional<int> threads;
  std::optional<std::string> limit_norm;
  std::optional<std::string> terminal_cost;
  // The disturbance (issue 32): the scene's, with these fields replaced.
  std::optional<std::vector<double>> wind;
  std::optional<double> gust_sigma;
  std::optional<int> disturbance_seed;
  bool robust = false;

  void add_to(CLI::App* cmd) {
    // The scene fields' ranges (CLI::Range and NonNegativeNumber let NaN through).
    const auto range = [](const auto& field) { return app::number_in(field.lo, field.hi); };
    add_enum_option(cmd, "--terminal-cost", terminal_cost, kTerminalCostNames);
    cmd->add_option("--time-limit", time_limit_s, "CBC time limit per solve, s (0: no search)")
        ->check(range(scene_limits::kTimeLimit));
    add_enum_option(cmd, "--avoidance", avoidance, kAvoidanceNames);
    add_enum_option(cmd, "--formulation", formulation, kFormulationNames);
    add_enum_option(cmd, "--limit-norm", limit_norm, kLimitNormNames);
    cmd->add_option("--max-steps", max_steps, "steps before a run ends as not reached")
        ->check(range(scene_limits::kMaxSteps));
    cmd->add_option("--n-ref", n_ref, "N_ref of the adaptive strategy (overrides Table 1)")
        ->check(range(scene_limits::kNRef));
    cmd->add_option("--threads", threads, "CBC threads")->check(range(scene_limits::kThreads));
    cmd->add_option("--wind", wind, "the disturbance's mean wind X Y Z, m/s (each in [-100, 100])")
        ->expected(3)
        ->check(app::number_in(-100, 100));
    cmd->add_option("--gust-sigma", gust_sigma,
                    "Dryden gust intensity on x and y, m/s (half on z); 0: none")
        ->check(app::number_in(0, 50));
    cmd->add_option("--disturbance-seed", disturbance_seed, "the gusts' and the noise's seed")
        ->check(range(scene_limits::kDisturbanceSeed));
    cmd->add_flag("--robust", robust, "tighten the plans against the disturbance's bound");
  }
  void apply(Scene* scene) const {
    if (time_limit_s) scene->planner.time_limit_s = *time_limit_s;
    // The values passed IsMember on the same tables: value_named() finds them.
    if (avoidance) scene->planner.avoidance = *value_named(kAvoidanceNames, *avoidance);
    if (formulation) scene->planner.formulation = *value_named(kFormulationNames, *formulation);
    if (limit_norm) scene->mission.vehicle.limit_norm = *value_named(kLimitNormNames, *limit_norm);
    if (max_steps) scene->planner.max_steps = *max_steps;
    if (n_ref) scene->planner.adaptive.n_ref = *n_ref;
    if (threads) scene->planner.threads = *threads;
    if (terminal_cost)
      scene->planner.terminal_cost = *value_named(kTerminalCostNames, *terminal_cost);
    Disturbance& d = scene->disturbance;
    if (wind) d.wind = Eigen::Vector3d((*wind)[0], (*wind)[1], (*wind)[2]);
    if (gust_sigma) d.gust_sigma = Eigen::Vector3d(*gust_sigma, *gust_sigma, 0.5 * *gust_sigma);
    if (disturbance_seed) d.seed = static_cast<std::uint64_t>(*disturbance_seed);
    if (robust) scene->planner.robust = true;
  }
};

// "full | fixed | adaptive | fuel | realtime": the registry's names.
std::string strategy_list() {
  std::string out;
  for (const std::string& name : strategy_names()) out += (out.empty() ? "" : " | ") + name;
  return out;
}

fs::path default_out(const fs::path& scene_file, const std::string& suffix) {
  return fs::path("output") / (scene_file.stem().string() + suffix);
}

// The vehicle's sphere against the buildings, then the map and the speed limit.
VerificationReport verify_flight(const CollisionChecker& checker, const Scene& scene,
                                 const Trajectory& trajectory) {
  VerificationOptions vo;
  vo.radius = scene.mission.vehicle.radius;
  VerificationReport report = checker.verify(trajectory, vo);
  check_flight_limits(trajectory,
                      {scene.world.map, scene.mission.vehicle.v_max,
                       scene.mission.vehicle.limit_norm == LimitNorm::kPoly},
                      &report);
  return report;
}

// Plans one strategy and verifies what the planner returned against the real triangles.
app::StrategyOutcome plan_and_verify(const Scene& scene, const ObstacleSet& obstacles,
                                     const CollisionChecker& checker, const Strategy& strategy,
                                     const RunOptions& options, std::string folder) {
  app::StrategyOutcome o;
  o.folder = std::move(folder);
  o.result = strategy.run(scene, obstacles, options);
  // A disturbed flight is judged along its dense flown path (its fine steps), not the samples'
  // parabolas: between two steps it flew what the wind made of the command.
  o.verification = verify_flight(
      checker, scene,
      o.result.flown_dense.empty() ? o.result.trajectory : dense_trajectory(o.result.flown_dense));
  return o;
}

void write_outcome(const Scene& scene, const app::StrategyOutcome& o, const fs::path& dir) {
  // Formatted before the first file is written: a run's files appear together or not at all.
  const std::string steps = app::steps_csv(o.result), summary = app::summary_json(scene, o);
  app::output_stage("writing the outcome into " + dir.string(), [&] {
    write_trajectory_csv(dir / "trajectory.csv", o.result.trajectory);
    // The dense flown path of a disturbed flight: what `uavrhc verify` judges of it.
    if (!o.result.flown_dense.empty()) {
      write_trajectory_csv(dir / "flown.csv", dense_trajectory(o.result.flown_dense));
    }
    write_file_atomically(dir / "steps.csv", steps);
    write_file_atomically(dir / "summary.json", summary);
  });
}

// A solve that ended with the solver's error status (a crashed or failed solver): the run
// failed, whatever the fallback plans reached (exit 1, never "bad input").
int solver_failures(const app::StrategyOutcome& o) {
  return static_cast<int>(
      std::count_if(o.result.solves.begin(), o.result.solves.end(),
                    [](const SolveRecord& s) { return s.status == SolveStatus::kError; }));
}

int outcome_status(const app::StrategyOutcome& o) {
  if (const int failed = solver_failures(o); failed > 0) {
    std::cerr << "uavrhc: solver failure: " << failed << " solve(s) ended with status error"
              << (o.folder.empty() ? "" : " (" + o.folder + ")") << "\n";
    return kExitFailed;
  }
  return o.result.reached && o.verification.collision_free && o.verification.within_limits
             ? kExitOk
             : kExitFailed;
}

// The figures (unless --no-render), then viewer.html (unless --no-viewer): an output stage each.
void write_figures_and_viewer(const fs::path& dir, bool no_render, bool no_viewer,
                              const std::function<void()>& figures,
                              const std::function<void()>& viewer) {
  if (!no_render) app::output_stage("writing the figures into " + dir.string(), figures);
  if (!no_viewer) app::output_stage("writing " + (dir / "viewer.html").string(), viewer);
}

int cmd_run(const fs::path& scene_file, const Overrides& overrides, const std::string& strategy,
            int horizon, std::optional<fs::path> out, bool no_render, bool quiet, bool verbose,
            std::optional<fs::path> export_dir, bool no_viewer,
            const std::optional<fs::path>& patch_file) {
  const std::unique_ptr<Strategy> planner = make_strategy({strategy, horizon});
  // The solver's worker starts while the scene loads (the first solve does not wait for it).
  const std::unique_ptr<MilpSolver> solver = make_cbc_solver();
  solver->prepare();
  Scene scene = patch_file ? app::load_named_scene(scene_file, *patch_file)
                           : app::load_named_scene(scene_file);
  overrides.apply(&scene);
  if (horizon != 0) app::require_horizon("--horizon", horizon, scene);
  const ObstacleSet obstacles = extract_obstacles(scene);
  validate_query(scene, obstacles);
  RunOptions options;
  options.solver = solver.get();
  options.verbose = verbose;
  options.export_model_dir = export_dir;
  const CollisionChecker checker(scene.world.buildings);
  const fs::path dir = out.value_or(default_out(scene_file, "_" + strategy));
  const FolderLock lock(dir);  // one run owns the folder
  app::require_run_outputs(scene, obstacles, dir, no_render, no_viewer);
  const app::StrategyOutcome o = plan_and_verify(scene, obstacles, checker, *planner, options, "");
  write_outcome(scene, o, dir);
  write_figures_and_viewer(
      dir, no_render, no_viewer, [&] { app::write_run_figures(scene, obstacles, o, dir); },
      [&] { app::write_run_viewer(scene, obstacles, o, dir); });
  if (!quiet) {
    std::cout << app::human_summary(scene, o) << "  outputs in " << dir.string() << "\n";
  }
  return outcome_status(o);
}

std::vector<int> parse_horizons(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      const int n = std::stoi(item, &used);
      if (used != item.size() || n < 1) throw std::invalid_argument(item);
      out.push_back(n);
    } catch (const std::exception&) {
      throw Error(
          fmt::format("--horizons: expected a comma-separated list of positive integers "
                      "such as 5,8,10,14,19, got '{}'",
                      text));
    }
  }
  if (out.empty()) throw Error("--horizons: expected at least one horizon");
  return out;
}

// One strategy of compare, and its folder.
using CompareJob = std::pair<std::unique_ptr<Strategy>, std::string>;

// The fixed horizons, then the registry's compare strategies in their order, each in its own
// folder.
std::vector<CompareJob> compare_jobs(const std::vector<int>& horizons) {
  std::vector<CompareJob> jobs;
  std::vector<const StrategyInfo*> ordered;
  for (const StrategyInfo& info : strategy_registry()) {
    if (!info.fixed_horizon) continue;
    for (int n : horizons) {
      jobs.emplace_back(make_strategy({info.name, n}), fmt::format("{}_N{}", info.name, n));
    }
  }
  for (const StrategyInfo& info : strategy_registry()) {
    if (info.compare_order > 0) ordered.push_back(&info);
  }
  std::stable_sort(ordered.begin(), ordered.end(),
                   [](const StrategyInfo* a, const StrategyInfo* b) {
                     return a->compare_order < b->compare_order;
                   });
  for (const StrategyInfo* info : ordered) {
    jobs.emplace_back(make_strategy({info->name}), info->name);
  }
  return jobs;
}

int cmd_compare(const fs::path& scene_file, const Overrides& overrides,
                const std::string& horizons_text, std::optional<fs::path> out, bool no_render,
                bool quiet, bool verbose, bool no_viewer) {
  const std::vector<int> horizons = parse_horizons(horizons_text);
  // One solver for every strategy (its worker started while the scene loads).
  const std::unique_ptr<MilpSolver> solver = make_cbc_solver();
  solver->prepare();
  Scene scene = app::load_named_scene(scene_file);
  overrides.apply(&scene);
  app::require_horizons("--horizons", horizons, scene);
  const ObstacleSet obstacles = extract_obstacles(scene);
  validate_query(scene, obstacles);
  const CollisionChecker checker(scene.world.buildings);
  const fs::path dir = out.value_or(default_out(scene_file, ""));
  const FolderLock lock(dir);  // one run owns the folder and its strategy folders

  const std::vector<CompareJob> jobs = compare_jobs(horizons);
  std::vector<std::string> folders;
  for (const auto& job : jobs) folders.push_back(job.second);
  app::require_compare_outputs(scene, obstacles, dir, folders, horizons, no_render, no_viewer);
  RunOptions options;
  options.solver = solver.get();
  options.verbose = verbose;
  std::vector<app::StrategyOutcome> outcomes;
  // Every strategy is planned before the first file is written (an error while planning one
  // is then bad input with nothing written).
  for (const auto& [strategy, folder] : jobs) {
    app::StrategyOutcome o = plan_and_verify(scene, obstacles, checker, *strategy, options, folder);
    if (!quiet) {
      std::cerr << fmt::format("  {:<18} {}\n", app::strategy_label(o.result),
                               o.result.reached ? fmt::format("M = {}, cost {:.2f}",
                                                              *o.result.arrival_step, o.result.cost)
                                                : "not reached: " + o.result.reason);
    }
    outcomes.push_back(std::move(o));
  }
  for (const app::StrategyOutcome& o : outcomes) write_outcome(scene, o, dir / o.folder);
  const std::string table = app::table_markdown(scene, outcomes);
  app::output_stage("writing the tables into " + dir.string(), [&] {
    write_file_atomically(dir / "table.csv", app::table_csv(outcomes));
    write_file_atomically(dir / "table.md", table);
  });
  write_figures_and_viewer(
      dir, no_render, no_viewer,
      [&] { app::write_compare_figures(scene, obstacles, outcomes, dir); },
      [&] { app::write_compare_viewer(scene, obstacles, outcomes, dir); });
  if (!quiet) std::cout << table << "\noutputs in " << dir.string() << "\n";
  // compare succeeds when every planned trajectory is collision free; strategies that do not
  // reach the goal (small N) are a finding of the comparison, not a failure.
  for (const auto& o : outcomes) {
    if (!o.verification.collision_free) return kExitFailed;
  }
  return kExitOk;
}

int cmd_verify(const fs::path& scene_file, const fs::path& trajectory_file, bool boxes_too) {
  const Scene scene = app::load_named_scene(scene_file);
  const Trajectory trajectory = read_trajectory_csv(trajectory_file);
  const CollisionChecker checker(scene.world.buildings);
  const VerificationReport report = verify_flight(checker, scene, trajectory);
  VerificationOptions vo;
  vo.radius = scene.mission.vehicle.radius;
  std::cout << fmt::format(
      "{}: {} steps against {} buildings (radius {} m): ", trajectory_file.string(),
      trajectory.steps(), scene.world.buildings.size(), vo.radius);
  if (!report.within_limits) {
    // Never "collision free": the vehicle cannot fly it (it leaves the map or the speed limit).
    std::cout << fmt::format(
        "OUTSIDE THE LIMITS: {}; {}\n", report.limit_violation,
        report.collision_free ? "no building contact" : "and it collides with a building");
  } else if (report.collision_free) {
    std::cout << fmt::format(
        "collision free; min clearance {:.3f} m at step {} (t = {:.3f} s) "
        "near '{}'\n",
        report.min_clearance_m, report.min_clearance_k, report.min_clearance_t,
        report.min_clearance_obstacle);
  } else {
    const Contact& c = report.contacts.front();
    std::cout << fmt::format(
        "COLLISION: first contact at step {} (t = {:.3f} s) with '{}' at "
        "({:.3f}, {:.3f}, {:.3f}), depth {:.3f} m{}; {} contact(s)\n",
        c.k, c.t, c.obstacle, c.point.x(), c.point.y(), c.point.z(), c.depth,
        !c.inside                            ? ""
        : c.rule == SolidRule::kUnderSurface ? " (inside the building: under its open surface)"
                                             : " (inside the building)",
        report.contacts.size());
  }
  if (const std::string note = solids_note(report); !note.empty()) {
    std::cout << "  " << note << "\n";
  }
  if (boxes_too) {
    const ObstacleSet obstacles = extract_obstacles(scene);
    const VerificationReport box_report = raw_box_checker(obstacles.boxes).verify(trajectory, vo);
    std::cout << fmt::format("  against the planner's {} raw boxes: {}\n", obstacles.boxes.size(),
                             box_report.collision_free ? "collision free" : "COLLISION");
  }
  return report.collision_free && report.within_limits ? kExitOk : kExitFailed;
}

std::string bounds_text(const Eigen::AlignedBox3d& b) {
  if (b.isEmpty()) return "none";
  return fmt::format(
      "min [{:.2f}, {:.2f}, {:.2f}] max [{:.2f}, {:.2f}, {:.2f}] ({:.1f} x {:.1f} x "
      "{:.1f} m)",
      b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z(), b.sizes().x(),
      b.sizes().y(), b.sizes().z());
}

// `boxes --json`: the boxes exactly as the planner uses them, and what their making found.
void print_boxes_json(const Scene& scene, const ObstacleSet& set,
                      const std::optional<AltitudeCoverage>& at) {
  const MeshDefects& d = set.defects;
  nlohmann::ordered_json j;
  j["scene"] = scene.world.name;
  j["inflation_m"] = set.inflation;
  j["avoidance"] = to_string(scene.planner.avoidance);
  // min and max in the box's frame (the world's when yaw_deg is 0).
  auto box = [](const TurnedBox& t) {
    const Eigen::AlignedBox3d& b = t.local();
    return nlohmann::ordered_json{{"min", {b.min().x(), b.min().y(), b.min().z()}},
                                  {"max", {b.max().x(), b.max().y(), b.max().z()}}};
  };
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const ObstacleBox& b : set.boxes) {
    list.push_back({{"building", b.building},
                    {"building_index", b.building_index},
                    {"yaw_deg", b.raw.yaw() * 180.0 / 3.14159265358979323846},
                    {"raw", box(b.raw)},
                    {"inflated", box(b.inflated)}});
  }
  j["boxes"] = list;
  j["dropped_outside_map"] = set.dropped_outside_map;
  j["removed_contained"] = set.removed_contained;
  j["cover"] = to_string(scene.world.obstacles.cover);
  j["orientation"] = to_string(scene.world.obstacles.orientation);
  if (!set.building_bounds.isEmpty()) j["building_bounds"] = box(TurnedBox(set.building_bounds));
  if (!set.terrain_bounds.isEmpty()) j["terrain_bounds"] = box(TurnedBox(set.terrain_bounds));
  j["terrain_boxes"] = set.terrain_boxes;
  j["defects"] = {
      {"duplicate_vertices", d.duplicate_vertices}, {"collapsed_triangles", d.collapsed_triangles},
      {"boundary_edges", d.boundary_edges},         {"nonmanifold_edges", d.nonmanifold_edges},
      {"inconsistent_edges", d.inconsistent_edges}, {"solids_winding", set.solids_winding},
      {"solids_parity", set.solids_parity},         {"solids_open", set.solids_open}};
  if (at) {
    j["at_z"] = {{"z", at->z},
                 {"cell_m", at->cell_m},
                 {"solid_m2", at->solid_m2},
                 {"enclosed_m2", at->enclosed_m2},
                 {"free_air_m2", at->free_air_m2},
                 {"blocked_m2", at->blocked_m2},
                 {"blocked_fraction", at->blocked_fraction()},
                 {"uncovered_m2", at->uncovered_m2},
                 {"uncovered_fraction", at->uncovered_fraction()}};
  }
  std::cout << j.dump(2) << "\n";
}

// `boxes`: the boxes' table, then what their making chose and found.
void print_boxes_table(const Scene& scene, const ObstacleSet& set,
                       const std::optional<AltitudeCoverage>& at) {
  const MeshDefects& d = set.defects;
  const ImportStats& s = scene.world.import_stats;
  int triangles = 0;
  double excess = 0.0, boxes_volume = 0.0;
  for (const auto& b : set.buildings) {
    triangles += b.triangles;
    excess += b.excess_volume;
    boxes_volume += b.boxes_volume;
  }
  std::cout << fmt::format("{} ({})\n", scene.world.name, scene.world.file.string());
  std::cout << fmt::format(
      "| buildings | triangles | boxes | dropped outside map | contained removed "
      "| skipped points | skipped lines | skipped zero-area | excess volume m^3 "
      "| excess % |\n|---|---|---|---|---|---|---|---|---|---|\n");
  std::cout << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {:.0f} | {:.1f} |\n",
                           scene.world.buildings.size(), triangles, set.boxes.size(),
                           set.dropped_outside_map, set.removed_contained, s.point_primitives,
                           s.line_primitives, s.degenerate_triangles, excess,
                           boxes_volume > 0 ? 100.0 * excess / boxes_volume : 0.0);
  std::cout << fmt::format(
      "boxes inflated by {:.3f} m per side (radius {} + margin {}{}); `--json` "
      "prints them\n",
      set.inflation, scene.mission.vehicle.radius, scene.planner.margin,
      scene.planner.avoidance == Avoidance::kSegments
          ? fmt::format(" + a_max dt^2/8 = {:.3f}",
                        scene.mission.vehicle.a_max * scene.planner.dt * scene.planner.dt / 8)
          : "");
  int turned = 0;
  for (const ObstacleBox& b : set.boxes) turned += !b.raw.axis_aligned();
  std::cout << fmt::format(
      "cover: {}; orientation {}{}\n",
      scene.world.obstacles.cover == CoverMode::kFootprint
          ? fmt::format("footprint, max error {} m", scene.world.obstacles.max_error_m)
          : fmt::format("bbox, up to {} box(es) per building",
                        scene.world.obstacles.boxes_per_building),
      to_string(scene.world.obstacles.orientation),
      turned > 0 ? fmt::format(" ({} boxes turned to their walls)", turned) : "");
  std::cout << app::chosen_lines(scene.chosen);
  std::cout << fmt::format("buildings' bounds before clipping: {}\n",
                           bounds_text(set.building_bounds));
  if (!set.terrain_bounds.isEmpty()) {
    std::cout << fmt::format("terrain bounds: {}; {} height-field columns ({} m cells)\n",
                             bounds_text(set.terrain_bounds), set.terrain_boxes,
                             scene.world.obstacles.terrain_cell_m);
  }
  std::cout << fmt::format("map: {}\n", bounds_text(scene.world.map));
  std::cout << fmt::format(
      "mesh defects: {} duplicate vertices (welded), {} collapsed triangles (skipped), {} "
      "boundary edges, {} non-manifold edges, {} inconsistently wound edges; solids: {} by "
      "winding number, {} by parity, {} open (volume under their surfaces)\n",
      d.duplicate_vertices, d.collapsed_triangles, d.boundary_edges, d.nonmanifold_edges,
      d.inconsistent_edges, set.solids_winding, set.solids_parity, set.solids_open);
  if (at) {
    std::cout << fmt::format(
        "at z = {} m over the map ({} m raster): real solid {:.0f} m^2, enclosed air {:.0f} "
        "m^2 (no vehicle outside reaches it), free air {:.0f} m^2; "
        "raw boxes block {:.0f} m^2 of free air ({:.2f} %); real solid in no box {:.1f} m^2 "
        "({:.3f} %)\n",
        at->z, at->cell_m, at->solid_m2, at->enclosed_m2, at->free_air_m2, at->blocked_m2,
        100.0 * at->blocked_fraction(), at->uncovered_m2, 100.0 * at->uncovered_fraction());
  }
}

// The raster cell of `boxes --at-z`, m.
constexpr double kAtZCell = 0.1;

int cmd_boxes(const fs::path& scene_file, bool as_json, std::optional<double> at_z) {
  const Scene scene = app::load_named_scene(scene_file);
  const ObstacleSet set = extract_obstacles(scene);
  std::optional<AltitudeCoverage> at;
  if (at_z) {
    if (!std::isfinite(*at_z)) throw Error("--at-z: expected a finite altitude in metres");
    const Eigen::Vector3d size = scene.world.map.sizes();
    if (raster_cells(scene.world.map, kAtZCell) > kMaxRasterCells) {
      throw Error(fmt::format(
          "{}: /map: {:.0f} x {:.0f} m is too large for --at-z's {} m raster ({:.3g} cells, at "
          "most {:.3g}); measure a smaller map",
          scene_file.string(), size.x(), size.y(), kAtZCell,
          raster_cells(scene.world.map, kAtZCell), kMaxRasterCells));
    }
    std::vector<TurnedBox> raw;
    for (const ObstacleBox& b : set.boxes) raw.push_back(b.raw);
    at = measure_at_z(scene.world.buildings, raw, scene.world.map, *at_z, kAtZCell);
  }
  if (as_json) {
    print_boxes_json(scene, set, at);
  } else {
    print_boxes_table(scene, set, at);
  }
  return kExitOk;
}

// WIDTHxHEIGHT, digits only, each in [16, 16384] (sscanf wrapped 4294968896 to 1600 and
// accepted trailing junk).
bool parse_size(const std::string& text, int* width, int* height) {
  const std::size_t x = text.find('x');
  if (x == std::string::npos) return false;
  const auto number = [](const std::string& digits, int* out) {
    if (digits.empty() || digits.size() > 5) return false;
    for (char c : digits) {
      if (c < '0' || c > '9') return false;
    }
    *out = std::stoi(digits);
    return *out >= 16 && *out <= 16384;
  };
  return number(text.substr(0, x), width) && number(text.substr(x + 1), height);
}

// The trajectories to draw, each labelled by its folder (without one, by its file's name).
std::vector<std::pair<Trajectory, std::string>> labelled_trajectories(
    const std::vector<fs::path>& files) {
  std::vector<std::pair<Trajectory, std::string>> paths;
  for (const fs::path& t : files) {
    std::string label = t.parent_path().filename().string();
    if (label.empty()) label = t.stem().string();
    paths.emplace_back(read_trajectory_csv(t), label);
  }
  return paths;
}

int cmd_render(const fs::path& scene_file, const std::vector<fs::path>& trajectories,
               const std::string& view, const std::string& size, std::optional<fs::path> out,
               bool show_boxes, bool opaque, std::optional<std::string> title) {
  const Scene scene = app::load_named_scene(scene_file);
  int width = 0, height = 0;
  if (!parse_size(size, &width, &height)) {
    throw Error(
        fmt::format("--size: expected WIDTHxHEIGHT with each in [16, 16384] such as "
                    "1600x1200, got '{}'",
                    size));
  }
  const std::vector<std::pair<Trajectory, std::string>> paths = labelled_trajectories(trajectories);
  const fs::path file = out.value_or(default_out(scene_file, "") / fmt::format("{}.png", view));
  app::write_render(
      scene, show_boxes ? std::optional<ObstacleSet>(extract_obstacles(scene)) : std::nullopt,
      paths, view, width, height, !opaque, title.value_or(scene.world.name), file);
  std::cout << file.string() << "\n";
  return kExitOk;
}

int cmd_view(const fs::path& scene_file, const std::vector<fs::path>& trajectories,
             std::optional<fs::path> out, bool opaque, std::optional<std::string> title) {
  const Scene scene = app::load_named_scene(scene_file);
  const std::vector<std::pair<Trajectory, std::string>> paths = labelled_trajectories(trajectories);
  const fs::path file = out.value_or(default_out(scene_file, "") / "viewer.html");
  app::require_file_target(file, "the viewer (--out)");
  app::write_view(scene, extract_obstacles(scene), paths, !opaque, title.value_or(scene.world.name),
                  file);
  std::cout << file.string() << "\n";
  return kExitOk;
}

std::optional<fs::path> opt_path(const std::optional<std::string>& s) {
  return s ? std::optional<fs::path>(*s) : std::nullopt;
}

std::vector<fs::path> paths_of(const std::vector<std::string>& files) {
  return std::vector<fs::path>(files.begin(), files.end());
}

// The positional SCENE of a subcommand that reads a scene.
void add_scene(CLI::App* cmd, std::string* scene_file) {
  cmd->add_option("SCENE", *scene_file, "scene file (JSON)")->required();
}

// Each subcommand's options: add_to() sets them up on its command, run() runs it.

// What run and compare write, and what they print.
struct OutputArgs {
  std::optional<std::string> out;
  bool no_render = false, no_viewer = false, quiet = false, verbose = false;

  void add_to(CLI::App* cmd, const std::string& out_help) {
    cmd->add_option("--out", out, out_help);
    cmd->add_flag("--no-render", no_render, "do not write the PNG figures");
    cmd->add_flag("--no-viewer", no_viewer, "do not write viewer.html");
    cmd->add_flag("--quiet", quiet, "print nothing on success");
    cmd->add_flag("--verbose", verbose, "show CBC's log");
  }
};

struct RunArgs {
  std::string scene_file, strategy = "adaptive";
  int horizon = 0;
  OutputArgs outputs;
  std::optional<std::string> export_dir, patch;
  Overrides overrides;

  void add_to(CLI::App* cmd) {
    add_scene(cmd, &scene_file);
    cmd->add_option("--strategy", strategy, "one of: " + strategy_list());
    cmd->add_option("--horizon", horizon, "N for --strategy fixed");
    outputs.add_to(cmd, "output folder (default output/<scene>_<strategy>)");
    cmd->add_option("--export-model", export_dir, "write every horizon MILP as .lp and .mps here");
    cmd->add_option("--patch", patch, "JSON merge patch (RFC 7386) applied to the scene first");
    overrides.add_to(cmd);
  }
  int run() const {
    return cmd_run(scene_file, overrides, strategy, horizon, opt_path(outputs.out),
                   outputs.no_render, outputs.quiet, outputs.verbose, opt_path(export_dir),
                   outputs.no_viewer, opt_path(patch));
  }
};

struct CompareArgs {
  std::string scene_file, horizons = "5,8,10,14,19";
  OutputArgs outputs;
  Overrides overrides;

  void add_to(CLI::App* cmd) {
    add_scene(cmd, &scene_file);
    cmd->add_option("--horizons", horizons, "fixed horizons, comma-separated");
    outputs.add_to(cmd, "output folder (default output/<scene>)");
    overrides.add_to(cmd);
  }
  int run() const {
    return cmd_compare(scene_file, overrides, horizons, opt_path(outputs.out), outputs.no_render,
                       outputs.quiet, outputs.verbose, outputs.no_viewer);
  }
};

struct VerifyArgs {
  std::string scene_file, trajectory_file;
  bool boxes_too = false;

  void add_to(CLI::App* cmd) {
    add_scene(cmd, &scene_file);
    cmd->add_option("TRAJECTORY", trajectory_file, "trajectory CSV (k,t,x,y,z,vx,vy,vz,ax,ay,az)")
        ->required();
    cmd->add_flag("--boxes", boxes_too, "also check against the planner's raw boxes");
  }
  int run() const { return cmd_verify(scene_file, trajectory_file, boxes_too); }
};

struct RenderArgs {
  std::string scene_file, view = "iso", size = "1600x1200";
  std::vector<std::string> trajectory_files;
  std::optional<std::string> out, title;
  bool show_boxes = false, opaque = false;

  void add_to(CLI::App* cmd) {
    add_scene(cmd, &scene_file);
    cmd->add_option("TRAJECTORY", trajectory_files, "trajectory CSV files");
    cmd->add_option("--view", view, "iso | top | front | side")
        ->check(CLI::IsMember(names_of(kViewNames)));
    cmd->add_option("--size", size, "WIDTHxHEIGHT");
    cmd->add_option("--out", out, "PNG file (default output/<scene>/<view>.png)");
    cmd->add_flag("--boxes", show_boxes, "draw the planner's boxes as wireframes");
    cmd->add_flag("--opaque", opaque, "opaque buildings (default translucent)");
    cmd->add_option("--title", title, "figure title (default the scene name)");
  }
  int run() const {
    return cmd_render(scene_file, paths_of(trajectory_files), view, size, opt_path(out), show_boxes,
                      opaque, title);
  }
};

struct ViewArgs {
  std::string scene_file;
  std::vector<std::string> trajectory_files;
  std::optional<std::string> out, title;
  bool opaque = false;

  void add_to(CLI::App* cmd) {
    add_scene(cmd, &scene_file);
    cmd->add_option("TRAJECTORY", trajectory_files, "trajectory CSV files");
    cmd->add_option("--out", out, "HTML file (default output/<scene>/viewer.html)");
    cmd->add_flag("--opaque", opaque, "opaque buildings at start (default translucent)");
    cmd->add_option("--title", title, "page title (default the scene name)");
  }
  int run() const {
    return cmd_view(scene_file, paths_of(trajectory_files), opt_path(out), opaque, title);
  }
};

struct BoxesArgs {
  std::string scene_file;
  bool as_json = false;
  std::optional<double> at_z;

  void add_to(CLI::App* cmd) {
    add_scene(cmd, &scene_file);
    cmd->add_flag("--json", as_json, "print the boxes as JSON, exactly as the planner uses them");
    cmd->add_option("--at-z", at_z,
                    "measure the free air the raw boxes block at this altitude against the real "
                    "triangles");
  }
  int run() const { return cmd_boxes(scene_file, as_json, at_z); }
};

// ---- sweep (issue 14): plan, collect, run, the subcommands of `sweep` ----

struct SweepPlanArgs {
  std::string spec, dir;
  bool quiet = false;

  void add_to(CLI::App* cmd) {
    cmd->add_option("SPEC", spec, "sweep spec (JSON)")->required();
    cmd->add_option("--out", dir, "sweep folder")->required();
    cmd->add_flag("--quiet", quiet, "print nothing on success");
  }
  int run() const {
    return app::sweep_plan(spec, dir, fs::read_symlink("/proc/self/exe").parent_path(), quiet);
  }
};

struct SweepCollectArgs {
  std::string dir;
  bool no_render = false, quiet = false;

  void add_to(CLI::App* cmd) {
    cmd->add_option("DIR", dir, "sweep folder")->required();
    cmd->add_flag("--no-render", no_render, "do not write the PNG figures");
    cmd->add_flag("--quiet", quiet, "print nothing on success");
  }
  int run() const { return app::sweep_collect(dir, no_render, quiet); }
};

struct SweepRunArgs {
  std::string dir, snakefile = UAVRHC_SWEEP_SNAKEFILE;
  std::optional<std::string> slurm;
  int cores = 1, jobs = 8;
  bool no_render = false, quiet = false;

  void add_to(CLI::App* cmd) {
    cmd->add_option("DIR", dir, "sweep folder (planned)")->required();
    cmd->add_option("--cores", cores, "local cores")->check(CLI::Range(1, 1024));
    cmd->add_option("--slurm", slurm, "submit each run with sbatch (value: extra sbatch arguments)")
        ->expected(0, 1);
    cmd->add_option("--jobs", jobs, "Slurm jobs in flight")->check(CLI::Range(1, 100000));
    cmd->add_option("--snakefile", snakefile, "the workflow");
    cmd->add_flag("--no-render", no_render, "do not write the PNG figures");
    cmd->add_flag("--quiet", quiet, "print nothing on success");
  }
  int run() const { return app::sweep_run(dir, cores, slurm, jobs, snakefile, no_render, quiet); }
};

// A subcommand on the command line, whatever its options.
class AnySubcommand {
 public:
  virtual ~AnySubcommand() = default;
  virtual bool parsed() const = 0;
  virtual int run() const = 0;
};

// The subcommand `name` of `parent` with the options `Args`. Neither copied nor moved: CLI11
// writes into the options through pointers to them.
template <typename Args>
class Subcommand final : public AnySubcommand {
 public:
  Subcommand(CLI::App* parent, const std::string& name, const std::string& description)
      : cmd_(parent->add_subcommand(name, description)) {
    args_.add_to(cmd_);
  }
  Subcommand(const Subcommand&) = delete;
  Subcommand& operator=(const Subcommand&) = delete;

  bool parsed() const override { return cmd_->parsed(); }
  int run() const override { return args_.run(); }

 private:
  CLI::App* cmd_;
  Args args_;
};

// Runs the subcommand; its error is an exit status: 2 bad input, 1 a failure of the run.
int exit_status_of(const std::function<int()>& run) {
  try {
    return run();
  } catch (const SolverFailure& e) {
    std::cerr << "uavrhc: solver failure: " << e.what() << "\n";
    return kExitFailed;
  } catch (const app::OutputFailure& e) {
    // After planning: the results exist, a file of them could not be written.
    std::cerr << "uavrhc: output failed: " << e.what() << "\n";
    return kExitFailed;
  } catch (const Error& e) {
    std::cerr << "uavrhc: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    // Not a diagnosis of the input: an internal failure (a bug, memory, the file system).
    std::cerr << "uavrhc: internal error: " << e.what() << "\n";
    return kExitFailed;
  }
}

}  // namespace

int uavrhc::app::cli_main(int argc, char** argv) {
  remove_temporary_files_on_signal();
  CLI::App cli{"uavrhc: UAV path planning by receding-horizon MILP (Zhang et al., CCDC 2017)"};
  cli.require_subcommand(1);
  cli.set_version_flag("--version", "uavrhc 0.1.0");
  // In the help's order.
  Subcommand<RunArgs> run(&cli, "run", "plan one strategy, verify it, write its outputs");
  Subcommand<CompareArgs> compare(
      &cli, "compare", "fixed horizons, fuel, real-time, adaptive and full side by side (Table 2)");
  Subcommand<VerifyArgs> verify(&cli, "verify", "check a trajectory against the real buildings");
  Subcommand<RenderArgs> render(&cli, "render", "draw the scene and trajectories as a PNG");
  Subcommand<ViewArgs> view(&cli, "view", "write an interactive 3-D viewer (one HTML file)");
  Subcommand<BoxesArgs> boxes(&cli, "boxes", "the planner's obstacle boxes");
  CLI::App* sweep = cli.add_subcommand("sweep", "grids of runs: plan, run (Snakemake), collect");
  sweep->require_subcommand(1);
  Subcommand<SweepPlanArgs> sweep_plan(sweep, "plan", "expand SPEC into DIR/runs.json");
  Subcommand<SweepCollectArgs> sweep_collect(sweep, "collect",
                                             "merge DIR's runs into results.sqlite, .csv, figures");
  Subcommand<SweepRunArgs> sweep_run(sweep, "run", "snakemake DIR's runs, then collect");

  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    cli.exit(e);
    return kExitBadInput;
  }

  const AnySubcommand* const subcommands[] = {&run,   &compare,    &verify,        &render,   &view,
                                              &boxes, &sweep_plan, &sweep_collect, &sweep_run};
  return exit_status_of([&] {
    app::require_utf8_arguments(argc, argv);  // names are UTF-8 (app/names.h)
    for (const AnySubcommand* s : subcommands) {
      if (s->parsed()) return s->run();
    }
    return kExitBadInput;
  });
}
