#include "bench/defaults_section.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "app/report.h"
#include "bench/street_pairs.h"
#include "planner/city_generator.h"
#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "render/chart.h"
#include "render/image.h"
#include "world/collision_check.h"
#include "world/file_io.h"

namespace uavrhc::bench {

namespace {

using nlohmann::json;

struct Method {
  std::string label;
  StrategySpec spec;
};

const std::vector<Method>& methods() {
  static const std::vector<Method> kMethods = {{"fixed8", {"fixed", 8}},
                                               {"adaptive", {"adaptive"}},
                                               {"fuel", {"fuel"}},
                                               {"realtime", {"realtime"}}};
  return kMethods;
}

bool listed(const std::string& list, const std::string& name) {
  if (list.empty()) return true;
  std::size_t from = 0;
  while (from <= list.size()) {
    const std::size_t comma = std::min(list.find(',', from), list.size());
    if (list.substr(from, comma - from) == name) return true;
    from = comma + 1;
  }
  return false;
}

// One tile with one cover: the scene as its file gives it (every planner setting at its
// default), the cover set by a merge patch so that the reader chooses nothing for it.
struct Tile {
  std::string name;
  std::string cover;  // "bbox", "footprint", or "boxes" (box buildings: their own cover)
  Scene scene;
  ObstacleSet obstacles;
};

Tile file_tile(const std::string& name, const std::filesystem::path& file,
               const std::string& cover) {
  const std::string patch = json{{"obstacles", {{"cover", cover}}}}.dump();
  Tile t{name,
         cover,
         parse_scene(apply_merge_patch(read_file(file), patch, "defaults bench"), file),
         {}};
  t.obstacles = extract_obstacles(t.scene);
  return t;
}

// The spread of each chosen field over a row's flights: distinct texts with counts, or the
// numeric range.
struct Spread {
  std::map<std::string, int> texts;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool numeric = false;
  void add(const ChosenValue::Value& v) {
    if (std::holds_alternative<std::string>(v)) {
      ++texts[std::get<std::string>(v)];
      return;
    }
    const double x = std::holds_alternative<int>(v) ? std::get<int>(v) : std::get<double>(v);
    numeric = true;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  std::string text() const {
    if (numeric) return lo == hi ? fmt::format("{:.3g}", lo) : fmt::format("{:.3g}-{:.3g}", lo, hi);
    std::string out;
    for (const auto& [t, n] : texts) out += (out.empty() ? "" : ", ") + fmt::format("{} x{}", t, n);
    return out;
  }
};

// A row of the table: one tile, cover and method over its pairs.
struct Row {
  std::string tile, cover, method;
  int flights = 0, reached = 0, collision_free = 0, limited = 0, solves = 0, fallbacks = 0;
  std::vector<double> kin, ref, inflight, horizons;
  double inflight_max = 0.0, preflight_max = 0.0;
  std::map<std::string, Spread> chosen;

  double mean(const std::vector<double>& v) const {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    double s = 0.0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  }
  double most(const std::vector<double>& v) const {
    return v.empty() ? std::numeric_limits<double>::quiet_NaN()
                     : *std::max_element(v.begin(), v.end());
  }
};

std::string ratio_text(double x) { return std::isnan(x) ? "-" : fmt::format("{:.3f}", x); }

json fly_pair(const Tile& t, const Method& m, const StreetPair& pair,
              const CollisionChecker& checker, Row& row) {
  Scene s = t.scene;
  s.mission.start.position = pair.start;
  s.mission.goal.position = pair.goal;
  const RunResult r = run_strategy(m.spec, s, t.obstacles);
  VerificationOptions vo;
  vo.radius = s.mission.vehicle.radius;
  vo.compute_clearance = false;
  const bool clear = checker.verify(r.trajectory, vo).collision_free;
  ++row.flights;
  row.collision_free += clear;
  const double preflight = r.preflight_solve_s + r.graph_build_s;
  row.preflight_max = std::max(row.preflight_max, preflight);
  if (r.reached && r.arrival_step) {
    ++row.reached;
    if (pair.m_kin) row.kin.push_back(*r.arrival_step / static_cast<double>(*pair.m_kin));
    if (pair.m_ref > 0.0) row.ref.push_back(*r.arrival_step / pair.m_ref);
  }
  json steps = json::array();
  for (const SolveRecord& rec : r.solves) {
    steps.push_back(json(app::solve_json(rec)));
    if (rec.preflight) continue;
    ++row.solves;
    row.inflight.push_back(rec.solve_s);
    row.inflight_max = std::max(row.inflight_max, rec.solve_s);
    row.horizons.push_back(rec.horizon);
    row.limited += rec.status != SolveStatus::kOptimal;
    row.fallbacks += rec.fallback;
  }
  for (const ChosenValue& c : r.chosen) row.chosen[c.field].add(c.value);
  json j = app::run_json(r);
  j["tile"] = t.name;
  j["cover"] = t.cover;
  j["method"] = m.label;
  j.update(pair_json(pair));
  j["collision_free"] = clear;
  j["steps"] = steps;
  return j;
}

void print_rows(const std::vector<Row>& rows) {
  std::printf(
      "| tile | cover | strategy | reached | collision free | M / M_kin mean | M / M_kin max | "
      "M / M_ref mean | in-flight max s | in-flight median s | pre-flight max s | solves at "
      "their limit | fallbacks | N min / median / max |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::printf(
        "| %s | %s | %s | %d/%d | %d/%d | %s | %s | %s | %.3f | %.3f | %.3f | %d of %d | %d | "
        "%s |\n",
        r.tile.c_str(), r.cover.c_str(), r.method.c_str(), r.reached, r.flights, r.collision_free,
        r.flights, ratio_text(r.mean(r.kin)).c_str(), ratio_text(r.most(r.kin)).c_str(),
        ratio_text(r.mean(r.ref)).c_str(), r.inflight_max, app::median(r.inflight), r.preflight_max,
        r.limited, r.solves, r.fallbacks,
        r.horizons.empty() ? "-"
                           : fmt::format("{:.0f} / {:.0f} / {:.0f}",
                                         *std::min_element(r.horizons.begin(), r.horizons.end()),
                                         app::median(r.horizons),
                                         *std::max_element(r.horizons.begin(), r.horizons.end()))
                                 .c_str());
  }
  std::printf(
      "\nThe values the planner chose (over each row's flights):\n\n"
      "| tile | cover | strategy | chosen |\n|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::string text;
    for (const auto& [field, spread] : r.chosen) {
      text += (text.empty() ? "" : "; ") + field + " " + spread.text();
    }
    std::printf("| %s | %s | %s | %s |\n", r.tile.c_str(), r.cover.c_str(), r.method.c_str(),
                text.c_str());
  }
}

// One figure: categories are the (tile, cover) pairs, one bar per method.
void figure(const std::vector<Row>& rows, const std::string& title, const std::string& y_label,
            int decimals, double (*value)(const Row&), const std::filesystem::path& file) {
  GroupedBarChartData data;
  data.title = title;
  data.x_label = "tile (cover)";
  data.y_label = y_label;
  data.decimals = decimals;
  std::vector<std::string> cases;
  for (const Row& r : rows) {
    const std::string c = r.tile + " (" + r.cover + ")";
    if (std::find(cases.begin(), cases.end(), c) == cases.end()) cases.push_back(c);
  }
  data.categories = cases;
  for (const Method& m : methods()) {
    BarSeries series{m.label,
                     std::vector<double>(cases.size(), std::numeric_limits<double>::quiet_NaN())};
    bool any = false;
    for (const Row& r : rows) {
      if (r.method != m.label) continue;
      const auto at = std::find(cases.begin(), cases.end(), r.tile + " (" + r.cover + ")");
      series.values[static_cast<std::size_t>(at - cases.begin())] = value(r);
      any = true;
    }
    if (any) data.series.push_back(series);
  }
  if (data.series.empty() || data.categories.empty()) return;
  write_png(file, render_grouped_bar_chart(data, 1800, 900));
}

void figures(const std::vector<Row>& rows, const std::filesystem::path& out) {
  std::filesystem::create_directories(out);
  figure(
      rows, "Reach with every setting at its default", "reached %", 0,
      [](const Row& r) { return r.flights ? 100.0 * r.reached / r.flights : 0.0; },
      out / "defaults_reach.png");
  figure(
      rows, "Arrival against M_kin (the planner's model on a lattice)", "mean M / M_kin", 3,
      [](const Row& r) { return r.mean(r.kin); }, out / "defaults_arrival_kin.png");
  figure(
      rows, "Arrival against M_ref (a grid's path at the limits)", "mean M / M_ref", 3,
      [](const Row& r) { return r.mean(r.ref); }, out / "defaults_arrival_ref.png");
  figure(
      rows, "Longest in-flight solve", "s", 3, [](const Row& r) { return r.inflight_max; },
      out / "defaults_inflight_max.png");
  figure(
      rows, "Median in-flight solve", "s", 3, [](const Row& r) { return app::median(r.inflight); },
      out / "defaults_inflight_median.png");
  figure(
      rows, "Longest pre-flight (graph and M* search)", "s", 2,
      [](const Row& r) { return r.preflight_max; }, out / "defaults_preflight.png");
  figure(
      rows, "Median horizon flown", "N", 1, [](const Row& r) { return app::median(r.horizons); },
      out / "defaults_horizon.png");
}

}  // namespace

json defaults_section(const std::filesystem::path& root, const DefaultsOptions& options) {
  std::vector<std::pair<std::string, std::filesystem::path>> files;
  for (const char* tile : {"denhaag", "delft", "fuerth"}) {
    files.emplace_back(tile, root / "scenes/cities" / (std::string(tile) + "_street.json"));
  }
  for (const auto& f : options.scenes) files.emplace_back(f.stem().string(), f);
  std::printf(
      "\n### Defaults that fly any tile (issue 30)\n\nScenes with only map, buildings, start "
      "and goal; %d seeded start/goal pairs a tile at the scene's start altitude, at least 60 %% "
      "of the map's diagonal apart, free in both covers' boxes; M_kin and M_ref per cover (see "
      "the city section). Every flight verified against the real triangles.\n\n",
      options.pairs);
  std::vector<Row> rows;
  json out = json::array();
  // The pairs are drawn free in every cover's boxes (the same pairs whichever covers fly).
  auto fly_tiles = [&](const std::vector<Tile>& covers) {
    std::vector<const ObstacleSet*> sets;
    for (const Tile& t : covers) sets.push_back(&t.obstacles);
    std::string note;
    const std::vector<StreetPair> drawn =
        draw_street_pairs(covers.front().scene, sets, options.pairs, &note);
    if (!note.empty()) std::printf("(%s: %s)\n", covers.front().name.c_str(), note.c_str());
    for (const Tile& t : covers) {
      if (t.cover != "boxes" && !listed(options.covers, t.cover)) continue;
      const CollisionChecker checker(t.scene.world.buildings);
      std::vector<StreetPair> pairs;
      for (const StreetPair& p : drawn) pairs.push_back(with_references(p, t.scene, t.obstacles));
      for (const Method& m : methods()) {
        if (!listed(options.strategies, m.label)) continue;
        Row row;
        row.tile = t.name;
        row.cover = t.cover;
        row.method = m.label;
        for (const StreetPair& p : pairs) out.push_back(fly_pair(t, m, p, checker, row));
        rows.push_back(row);
        std::fprintf(stderr, "  defaults: %s %s %s: %d/%d reached\n", t.name.c_str(),
                     t.cover.c_str(), m.label.c_str(), row.reached, row.flights);
      }
    }
  };
  for (const auto& [name, file] : files) {
    if (!options.only.empty() && options.only != name) continue;
    std::vector<Tile> covers;
    try {
      for (const char* cover : {"bbox", "footprint"})
        covers.push_back(file_tile(name, file, cover));
    } catch (const std::exception& e) {
      std::printf("(%s skipped: %s)\n", name.c_str(), e.what());
      continue;
    }
    if (!covers.empty()) fly_tiles(covers);
  }
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    const std::string name = fmt::format("grid{}", seed);
    if (!options.only.empty() && options.only != name) continue;
    StreetCityOptions o;
    o.seed = seed;
    Tile t{name, "boxes", generate_street_city(o), {}};
    t.obstacles = extract_obstacles(t.scene);
    fly_tiles({t});
  }
  print_rows(rows);
  if (!options.out.empty()) figures(rows, options.out);
  return out;
}

}  // namespace uavrhc::bench
