#include "bench/disturbance_section.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "app/report.h"
#include "bench/street_pairs.h"
#include "planner/closed_loop.h"
#include "planner/internal/box_faces.h"
#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "world/collision_check.h"

namespace uavrhc::bench {

namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

struct Case {
  std::string name;
  Scene scene;
  ObstacleSet obstacles;
};

struct Kind {
  std::string label;
  double wind = 0.0;   // m/s, its direction from the seed
  double gust = 0.0;   // sigma, m/s, every axis (z half)
  double accel = 0.0;  // scale error, every axis
};

std::vector<Kind> kinds(bool grid) {
  std::vector<Kind> out;
  if (grid) {
    for (double w : {0.0, 2.0, 5.0}) {
      for (double g : {0.5, 1.0, 2.0}) out.push_back({fmt::format("wind {} gust {}", w, g), w, g});
    }
  } else {
    out = {{"wind 2 gust 0.5", 2.0, 0.5}, {"wind 5 gust 1", 5.0, 1.0}, {"wind 0 gust 2", 0.0, 2.0}};
  }
  out.push_back({"accel 5 %", 0.0, 0.0, 0.05});
  return out;
}

Disturbance disturbance_of(const Kind& kind, std::uint64_t seed) {
  Disturbance d;
  // The wind's heading: the golden-ratio sequence of the seed (spread, reproducible).
  const double heading = 2.0 * kPi * std::fmod(0.6180339887498949 * static_cast<double>(seed), 1.0);
  d.wind = kind.wind * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
  d.gust_sigma = Eigen::Vector3d(kind.gust, kind.gust, 0.5 * kind.gust);
  d.accel_scale = Eigen::Vector3d::Constant(kind.accel);
  d.seed = seed;
  return d;
}

// The smallest distance of the flown centre outside the inflated boxes (negative: inside, minus
// the depth past the nearest face).
double margin_left(const std::vector<TimedState>& dense, const ObstacleSet& obstacles) {
  double least = std::numeric_limits<double>::infinity();
  for (const TimedState& x : dense) {
    for (const ObstacleBox& b : obstacles.boxes) {
      const Eigen::Vector3d& p = x.state.position;
      double out = b.inflated.exterior_distance(p);
      if (out <= 0.0) {
        out = -std::numeric_limits<double>::infinity();
        for (int f = 0; f < 6; ++f) out = std::max(out, face_margin(p, b.inflated, f));
      }
      least = std::min(least, out);
    }
  }
  return least;
}

struct Row {
  int flights = 0, reached = 0, collisions = 0, entered = 0, infeasible = 0;
  std::vector<double> clearance, arrival_ratio;
  double inflight_max = 0.0;
  std::vector<double> inflight;
};

std::vector<Case> cases(const std::filesystem::path& root, int pairs) {
  std::vector<Case> out;
  for (const char* name : {"paper_scene_one", "paper_scene_two"}) {
    Case c{name, load_scene(root / "scenes" / (std::string(name) + ".json")), {}};
    c.obstacles = extract_obstacles(c.scene);
    out.push_back(std::move(c));
  }
  if (pairs <= 0) return out;
  for (const char* tile : {"delft", "denhaag", "fuerth"}) {
    const Scene base = load_scene(root / "scenes/cities" / (std::string(tile) + "_street.json"));
    const ObstacleSet boxes = extract_obstacles(base);
    std::string note;
    const std::vector<StreetPair> drawn = draw_street_pairs(base, {&boxes}, pairs, &note);
    if (!note.empty()) std::printf("%s: %s\n", tile, note.c_str());
    for (std::size_t i = 0; i < drawn.size(); ++i) {
      Case c{fmt::format("{}_{}", tile, i), base, boxes};
      c.scene.mission.start.position = drawn[i].start;
      c.scene.mission.goal.position = drawn[i].goal;
      out.push_back(std::move(c));
    }
  }
  return out;
}

}  // namespace

json disturbance_section(const std::filesystem::path& root, const DisturbanceOptions& options) {
  json out = json::array();
  const std::vector<Kind> all = kinds(options.grid);
  std::printf(
      "\n### Disturbance: fixed N = 8 flown under wind, gusts and model error (issue 32)\n\n"
      "%d gust seeds a flight; drag 0.3 1/s (the wind's push: 0.3 x its speed, m/s^2); the "
      "robust bound at 3 sigma. Collisions: the flown path at 0.01 s against the real "
      "triangles; margin: the flown centre inside an inflated box.\n\n",
      options.seeds);
  std::printf(
      "| scene | disturbance | robust | flights | reached | collisions | entered margin | min "
      "clearance m (min / median) | arrival / calm (mean) | in-flight max s | infeasible "
      "solves |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases(root, options.pairs)) {
    const CollisionChecker checker(c.scene.world.buildings);
    VerificationOptions vo;
    vo.radius = c.scene.mission.vehicle.radius;
    const RunResult calm = run_strategy({"fixed", 8}, c.scene, c.obstacles);
    for (const Kind& kind : all) {
      for (bool robust : {false, true}) {
        Row row;
        for (int s = 1; s <= options.seeds; ++s) {
          Scene scene = c.scene;
          scene.disturbance = disturbance_of(kind, static_cast<std::uint64_t>(s));
          scene.planner.robust = robust;
          const RunResult r = run_strategy({"fixed", 8}, scene, c.obstacles);
          const VerificationReport v = checker.verify(dense_trajectory(r.flown_dense), vo);
          ++row.flights;
          row.reached += r.reached ? 1 : 0;
          row.collisions += v.collision_free ? 0 : 1;
          row.clearance.push_back(v.min_clearance_m);
          row.entered += margin_left(r.flown_dense, c.obstacles) < 0.0 ? 1 : 0;
          if (r.reached && calm.reached) {
            row.arrival_ratio.push_back(static_cast<double>(*r.arrival_step) /
                                        static_cast<double>(*calm.arrival_step));
          }
          for (const SolveRecord& rec : r.solves) {
            if (rec.preflight) continue;
            row.inflight_max = std::max(row.inflight_max, rec.solve_s);
            if (rec.status == SolveStatus::kInfeasible || rec.fallback) ++row.infeasible;
          }
          out.push_back(
              {{"scene", c.name},
               {"disturbance", kind.label},
               {"robust", robust},
               {"seed", s},
               {"reached", r.reached},
               {"arrival_step", r.arrival_step ? json(*r.arrival_step) : json()},
               {"calm_arrival_step", calm.arrival_step ? json(*calm.arrival_step) : json()},
               {"collision_free", v.collision_free},
               {"min_clearance_m", v.min_clearance_m},
               {"max_deviation_m", r.max_deviation_m()},
               {"inflight_max_s", r.inflight_max_s()},
               {"reason", r.reason}});
        }
        double mean_ratio = 0;
        for (double x : row.arrival_ratio) mean_ratio += x;
        const std::string ratio =
            row.arrival_ratio.empty()
                ? "n/a"
                : fmt::format("{:.3f}", mean_ratio / static_cast<double>(row.arrival_ratio.size()));
        std::printf("| %s | %s | %s | %d | %d | %d | %d | %.3f / %.3f | %s | %.3f | %d |\n",
                    c.name.c_str(), kind.label.c_str(), robust ? "yes" : "no", row.flights,
                    row.reached, row.collisions, row.entered,
                    *std::min_element(row.clearance.begin(), row.clearance.end()),
                    app::median(row.clearance), ratio.c_str(), row.inflight_max, row.infeasible);
        std::fflush(stdout);
      }
    }
  }
  return out;
}

}  // namespace uavrhc::bench
