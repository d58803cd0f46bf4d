// `uavrhc sweep plan SPEC --out DIR`: the spec, its grid, the runs' stable ids.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "app/internal/sweep_files.h"
#include "app/names.h"
#include "app/output_stage.h"
#include "app/sweep.h"
#include "planner/internal/json_field.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "world/error.h"
#include "world/file_io.h"
#include "world/free_points.h"
#include "world/internal/json_limits.h"
#include "world/obstacle_boxes.h"

namespace fs = std::filesystem;

namespace uavrhc::app {
namespace {

using nlohmann::json;
using uavrhc::internal::JsonField;
using uavrhc::internal::kMaxAxisValues;
using uavrhc::internal::show;

constexpr std::size_t kMaxSpecBytes = 1 << 20;
constexpr int kMaxScenes = 1000;
constexpr int kMaxPairs = 10000;

// One concrete method: a uavrhc strategy with its horizon, or an OMPL planner with its time.
struct Method {
  std::string strategy;
  std::optional<int> horizon;
  std::string planner;
  double time_s = 0;
  std::uint64_t seed = 0;
};

struct PairsSpec {
  int count = 0;
  std::uint64_t seed = 1;
  std::optional<double> altitude;
  double min_distance = 0.5;
};

struct OverrideAxis {
  std::vector<std::string> path;  // object keys from the scene document's root
  std::vector<json> values;
};

std::string pointer_text(const std::vector<std::string>& path) {
  std::string out;
  for (const std::string& key : path) out += "/" + key;
  return out;
}

// Sets root[path[0]][path[1]]... = value, creating objects (never arrays, whatever the keys).
void set_path(json* root, const std::vector<std::string>& path, const json& value) {
  json* node = root;
  for (const std::string& key : path) {
    if (!node->is_object()) *node = json::object();
    node = &(*node)[key];
  }
  *node = value;
}

struct Spec {
  std::string name;
  std::vector<std::pair<std::string, fs::path>> scenes;  // as written, resolved
  std::optional<PairsSpec> pairs;
  std::vector<Method> methods;
  json fixed_overrides = json::object();
  std::vector<OverrideAxis> axes;
  int repeat = 1;
  double run_timeout_s = 600;
  long long runs = 0;  // what the grid expands to
};

// The planner's registry, and the OMPL peer.
std::vector<std::string> sweep_strategies() {
  std::vector<std::string> names = strategy_names();
  names.push_back("ompl");
  return names;
}

std::vector<Method> read_strategy(JsonField f) {
  f.object();
  const std::string s = f.at("strategy").non_empty_string();
  const std::vector<std::string> known = sweep_strategies();
  if (std::find(known.begin(), known.end(), s) == known.end()) {
    std::string list;
    for (const std::string& name : known) list += (list.empty() ? "" : ", ") + name;
    f.at("strategy").expected("one of " + list);
  }
  std::vector<Method> out;
  if (s == "ompl") {
    std::vector<std::string> planners{"rrtstar"};
    std::vector<double> times{1.0};
    std::uint64_t seed = 1;
    if (f.has("planner")) {
      planners = f.at("planner").axis([](const JsonField& e) {
        const std::string p = e.non_empty_string();
        for (const char* name : kOmplPlanners) {
          if (p == name) return p;
        }
        std::string all;
        for (const char* name : kOmplPlanners) all += (all.empty() ? "" : ", ") + std::string(name);
        e.expected("an OMPL planner: one of " + all);
      });
    }
    if (f.has("time")) {
      times = f.at("time").axis([](const JsonField& e) { return e.number(0, 3600, true); });
    }
    // OMPL 1.5.2 keeps 32 bits of its seed and takes 0 as 1 (uavrhc-ompl --seed).
    if (f.has("seed")) {
      seed = static_cast<std::uint64_t>(f.at("seed").integer(1, kMaxOmplSeed));
    }
    f.finish();
    for (const std::string& p : planners) {
      for (double t : times) out.push_back({s, std::nullopt, p, t, seed});
    }
    return out;
  }
  if (strategy_info(s).fixed_horizon) {
    for (long long n :
         f.at("horizon").axis([](const JsonField& e) { return e.integer(1, 1000); })) {
      out.push_back({s, static_cast<int>(n), "", 0, 0});
    }
  } else {
    out.push_back({s, std::nullopt, "", 0, 0});
  }
  f.finish();
  return out;
}

// Splits `overrides` into fixed values and grid axes (every array is an axis; an array-valued
// scene field is written as a one-value axis, [[...]]). Explicit stack, no recursion.
void read_overrides(JsonField f, const std::string& file, Spec* spec) {
  f.object();
  std::vector<std::pair<const json*, std::vector<std::string>>> stack{{&f.value(), {}}};
  while (!stack.empty()) {
    auto [node, path] = stack.back();
    stack.pop_back();
    for (auto it = node->begin(); it != node->end(); ++it) {
      std::vector<std::string> p = path;
      p.push_back(it.key());
      const std::string where = fmt::format("{}: /overrides{}", file, pointer_text(p));
      if (it->is_object()) {
        stack.emplace_back(&*it, p);
      } else if (it->is_array()) {
        if (it->empty() || it->size() > kMaxAxisValues) {
          throw Error(
              fmt::format("{}: expected a non-empty list of at most {} values (a grid "
                          "axis), got {}",
                          where, kMaxAxisValues, show(*it)));
        }
        // Values the scene reads alike (1 and 1.0: nlohmann orders numbers by value) would be
        // two runs of one scene under two ids.
        std::set<json> seen;
        for (std::size_t i = 0; i < it->size(); ++i) {
          if (!seen.insert(it->at(i)).second) {
            throw Error(fmt::format(
                "{}/{}: {} equals an earlier value of this axis (numbers compare by value: 1 "
                "and 1.0 are one value): list each value once",
                where, i, show(it->at(i))));
          }
        }
        spec->axes.push_back({p, std::vector<json>(it->begin(), it->end())});
      } else if (it->is_null()) {
        throw Error(
            fmt::format("{}: null would delete the scene field (RFC 7386); omit it", where));
      } else {
        set_path(&spec->fixed_overrides, p, *it);
      }
    }
  }
  std::sort(spec->axes.begin(), spec->axes.end(),
            [](const OverrideAxis& a, const OverrideAxis& b) { return a.path < b.path; });
}

// The scene files, resolved against the spec's folder.
void read_scenes(JsonField& top, const fs::path& file, Spec* spec) {
  JsonField list = top.at("scenes");
  if (!list.value().is_array() || list.value().empty()) {
    list.expected("a non-empty list of scene files");
  }
  if (list.value().size() > static_cast<std::size_t>(kMaxScenes)) {
    list.fail(fmt::format("more than {} scenes", kMaxScenes));
  }
  const fs::path dir = fs::absolute(file).parent_path();
  for (std::size_t i = 0; i < list.value().size(); ++i) {
    const JsonField e = list.element(i);
    const std::string written = e.non_empty_string();
    const fs::path resolved = (dir / written).lexically_normal();
    // The error_code form: a name past NAME_MAX is "not found", not std::filesystem's
    // exception (found by tests/fuzz/sweep_spec_fuzz.cpp).
    std::error_code ec;
    if (!fs::is_regular_file(resolved, ec)) {
      e.fail(fmt::format("scene file not found: {}{}", resolved.string(),
                         ec ? " (" + ec.message() + ")" : std::string()));
    }
    spec->scenes.emplace_back(fs::path(written).lexically_normal().generic_string(), resolved);
  }
}

PairsSpec read_pairs(const JsonField& f) {
  JsonField p = f.object();
  PairsSpec ps;
  ps.count = static_cast<int>(p.at("count").integer(1, kMaxPairs));
  if (p.has("seed")) ps.seed = static_cast<std::uint64_t>(p.at("seed").integer(0, 1LL << 53));
  if (p.has("altitude")) ps.altitude = p.at("altitude").number(-1e6, 1e6);
  if (p.has("min_distance")) {
    ps.min_distance = p.at("min_distance").number(0, 0.99);
  }
  p.finish();
  return ps;
}

void read_strategies(JsonField& top, Spec* spec) {
  if (!top.has("strategies")) {
    spec->methods.push_back({"adaptive", std::nullopt, "", 0, 0});
    return;
  }
  JsonField list = top.at("strategies");
  if (!list.value().is_array() || list.value().empty()) {
    list.expected("a non-empty list of strategy objects");
  }
  if (list.value().size() > kMaxAxisValues) list.fail("too many strategies");
  for (std::size_t i = 0; i < list.value().size(); ++i) {
    for (Method& m : read_strategy(list.element(i))) spec->methods.push_back(std::move(m));
  }
}

void check_ompl_seeds(const Spec& spec, const std::string& name) {
  for (const Method& m : spec.methods) {
    if (m.strategy == "ompl" &&
        m.seed + static_cast<std::uint64_t>(spec.repeat - 1) > kMaxOmplSeed) {
      throw Error(fmt::format(
          "{}: /strategies: an OMPL seed of {} with repeat {} passes {}, OMPL's largest seed "
          "(the seed grows by one a repeat)",
          name, m.seed, spec.repeat, kMaxOmplSeed));
    }
  }
}

// The grid's size before it expands, without overflow.
long long count_runs(const Spec& spec, const std::string& name) {
  long long runs = 1;
  const auto times = [&](long long n) {
    if (n <= 0 || runs > kMaxSweepRuns / n) {
      throw Error(
          fmt::format("{}: the grid expands to more than {} runs (scenes x pairs x "
                      "strategies x override values x repeat); split the sweep",
                      name, kMaxSweepRuns));
    }
    runs *= n;
  };
  times(static_cast<long long>(spec.scenes.size()));
  if (spec.pairs) times(spec.pairs->count);
  times(static_cast<long long>(spec.methods.size()));
  for (const OverrideAxis& a : spec.axes) times(static_cast<long long>(a.values.size()));
  times(spec.repeat);
  return runs;
}

// The spec's text, read from `file` (its folder resolves the scenes; its name is in messages).
Spec parse_spec(const std::string& text, const fs::path& file) {
  const std::string name = file.string();
  if (text.size() > kMaxSpecBytes) {
    throw Error(fmt::format("{}: larger than {} bytes", name, kMaxSpecBytes));
  }
  uavrhc::internal::check_json_depth(text, name);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: not valid JSON: {}", name, e.what()));
  }
  Spec spec;
  JsonField top(root, &name, "");
  top.object();
  spec.name = top.has("name") ? top.at("name").non_empty_string() : file.stem().string();
  read_scenes(top, file, &spec);
  if (top.has("pairs")) spec.pairs = read_pairs(top.at("pairs"));
  read_strategies(top, &spec);
  if (top.has("overrides")) {
    read_overrides(top.at("overrides"), name, &spec);
  }
  if (top.has("repeat")) spec.repeat = static_cast<int>(top.at("repeat").integer(1, 1000));
  if (top.has("run_timeout_s")) spec.run_timeout_s = top.at("run_timeout_s").number(0, 86400, true);
  top.finish();
  check_ompl_seeds(spec, name);
  spec.runs = count_runs(spec, name);
  return spec;
}

Spec read_spec(const fs::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!fs::exists(file, ec)) throw Error(fmt::format("{}: sweep spec not found", name));
  if (fs::is_regular_file(file, ec) && fs::file_size(file, ec) > kMaxSpecBytes) {
    throw Error(fmt::format("{}: larger than {} bytes", name, kMaxSpecBytes));
  }
  return parse_spec(read_file(file), file);
}

// FNV-1a, 64 bits: fully specified, so ids are the same on every machine.
std::string stable_id(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return fmt::format("{:016x}", h);
}

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// A scene's query: its own start and goal, or one of the drawn pairs.
struct Query {
  std::optional<int> pair;
  json patch = json::object();  // start/goal part of the patch
  json params = nullptr;        // start/goal part of the id
};

// The pairs drawn in the scene `resolved` (written `written` in the spec) as queries.
std::vector<Query> drawn_queries(const Spec& spec, const fs::path& spec_file,
                                 const std::string& written, const fs::path& resolved) {
  const Scene scene = load_scene(resolved);
  const ObstacleSet set = extract_obstacles(scene);
  std::vector<TurnedBox> boxes;
  for (const ObstacleBox& b : set.boxes) boxes.push_back(b.inflated);
  FreePairOptions fo;
  fo.count = spec.pairs->count;
  fo.seed = spec.pairs->seed;
  fo.altitude = spec.pairs->altitude.value_or(scene.mission.start.position.z());
  fo.min_distance = spec.pairs->min_distance;
  std::vector<PointPair> pairs;
  try {
    pairs = free_pairs(scene.world.map, boxes, fo);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: /pairs: {} ({})", spec_file.string(), e.what(), written));
  }
  std::vector<Query> list;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    Query q;
    q.pair = static_cast<int>(i);
    const json zero = json::array({0, 0, 0});
    q.patch = {{"start", {{"position", vec(pairs[i].start)}, {"velocity", zero}}},
               {"goal", {{"position", vec(pairs[i].goal)}, {"velocity", zero}}}};
    q.params = {{"start", vec(pairs[i].start)}, {"goal", vec(pairs[i].goal)}};
    list.push_back(std::move(q));
  }
  return list;
}

// Every combination of the override axes (the last axis fastest).
std::vector<json> override_combinations(const Spec& spec) {
  std::vector<json> combos{spec.fixed_overrides};
  for (const OverrideAxis& a : spec.axes) {
    std::vector<json> next;
    for (const json& c : combos) {
      for (const json& v : a.values) {
        json d = c;
        set_path(&d, a.path, v);
        next.push_back(std::move(d));
      }
    }
    combos = std::move(next);
  }
  return combos;
}

// The programs a run calls.
struct Programs {
  fs::path uavrhc, ompl;
};

// The method of repeat `r`, as the run's id and record have it.
json method_json(const Method& m, int r) {
  json method = {{"strategy", m.strategy}};
  if (m.horizon) method["horizon"] = *m.horizon;
  if (m.strategy == "ompl") {
    method["planner"] = m.planner;
    method["time_s"] = m.time_s;
    method["seed"] = m.seed + static_cast<std::uint64_t>(r);
  }
  return method;
}

// The run's program and its arguments.
std::pair<std::string, json> run_command(const Programs& programs, const Method& m, int r,
                                         const fs::path& resolved, const fs::path& patch_file) {
  if (m.strategy == "ompl") {
    return {
        programs.ompl.string(),
        {resolved.string(), "--planner", m.planner, "--time", fmt::format("{}", m.time_s), "--seed",
         std::to_string(m.seed + static_cast<std::uint64_t>(r)), "--patch", patch_file.string()}};
  }
  json args = {"run", resolved.string(), "--strategy", m.strategy};
  if (m.horizon) {
    args.push_back("--horizon");
    args.push_back(std::to_string(*m.horizon));
  }
  for (const char* a : {"--patch", "", "--no-render", "--no-viewer", "--quiet"}) {
    args.push_back(std::string(a).empty() ? patch_file.string() : std::string(a));
  }
  return {programs.uavrhc.string(), args};
}

// The planned runs, and their patches (written only once every run is planned: a spec that
// fails leaves nothing behind).
struct Plan {
  json runs = json::array();
  std::vector<std::pair<fs::path, std::string>> patches;
  std::set<std::string> ids;
};

// The runs of one scene's query under one override combination.
void plan_query_runs(const Spec& spec, const fs::path& spec_file, const Programs& programs,
                     const fs::path& dir, std::size_t scene, const Query& q, const json& overrides,
                     Plan& plan) {
  const auto& [written, resolved] = spec.scenes[scene];
  const json case_params = {{"scene", written}, {"query", q.params}};
  const std::string case_id = stable_id(case_params.dump());
  json patch = overrides;
  patch.merge_patch(q.patch);
  for (const Method& m : spec.methods) {
    for (int r = 0; r < spec.repeat; ++r) {
      const json method = method_json(m, r);
      // The id hashes the run's canonical parameters (sorted keys): it does not change when
      // the spec's order or its other axes change.
      const json params = {{"scene", written},
                           {"query", q.params},
                           {"overrides", overrides},
                           {"method", method},
                           {"repeat", r}};
      const std::string id = stable_id(params.dump());
      if (!plan.ids.insert(id).second) {
        throw Error(
            fmt::format("{}: two runs have the same parameters ({}); list each "
                        "scene, strategy and override value once",
                        spec_file.string(), params.dump()));
      }
      const fs::path patch_file = dir / "patches" / (id + ".json");
      plan.patches.emplace_back(patch_file, patch.dump(2) + "\n");
      auto [program, args] = run_command(programs, m, r, resolved, patch_file);
      json run = {{"id", id},
                  {"case", case_id},
                  {"scene", written},
                  {"scene_file", resolved.string()},
                  {"pair", q.pair ? json(*q.pair) : json(nullptr)},
                  {"start", q.params.is_null() ? json(nullptr) : q.params["start"]},
                  {"goal", q.params.is_null() ? json(nullptr) : q.params["goal"]},
                  {"method", method},
                  {"overrides", overrides},
                  {"repeat", r},
                  {"program", program},
                  {"args", args}};
      plan.runs.push_back(std::move(run));
    }
  }
}

// runs.json and the patches, every name checked free before the first file is written; a
// write that fails after it is exit 1.
void write_plan(const Spec& spec, const fs::path& spec_file, const fs::path& dir,
                const Plan& plan) {
  nlohmann::ordered_json doc;
  doc["sweep"] = spec.name;
  doc["spec"] = fs::absolute(spec_file).lexically_normal().string();
  doc["run_timeout_s"] = spec.run_timeout_s;
  doc["runs_total"] = plan.runs.size();
  doc["runs"] = plan.runs;
  require_folder_target(dir);
  require_folder_target(dir / "patches");
  require_file_target(dir / "runs.json", "the sweep's plan");
  for (const auto& [file, text] : plan.patches) require_file_target(file, "a run's patch");
  const std::string plan_text = doc.dump(1) + "\n";
  output_stage("writing the plan into " + dir.string(), [&] {
    for (const auto& [file, text] : plan.patches) write_file_atomically(file, text);
    write_file_atomically(dir / "runs.json", plan_text);
  });
}

}  // namespace

long long check_sweep_spec(const std::string& text, const fs::path& file) {
  return parse_spec(text, file).runs;
}

int sweep_plan(const fs::path& spec_file, const fs::path& out_dir, const fs::path& programs_dir,
               bool quiet) {
  const Spec spec = read_spec(spec_file);
  const bool any_ompl = std::any_of(spec.methods.begin(), spec.methods.end(),
                                    [](const Method& m) { return m.strategy == "ompl"; });
  const Programs programs{fs::absolute(programs_dir / "uavrhc"),
                          fs::absolute(programs_dir / "uavrhc-ompl")};
  std::error_code ec;
  if (any_ompl && !fs::exists(programs.ompl, ec)) {
    throw Error(
        fmt::format("{}: /strategies: names \"ompl\", but the OMPL adapter {} was not "
                    "built (install libompl-dev and re-run cmake)",
                    spec_file.string(), programs.ompl.string()));
  }
  const fs::path dir = fs::absolute(out_dir).lexically_normal();
  // runs.json records these paths for the workflow: they must reach it as they are.
  require_workflow_path(dir, "--out", false);
  require_utf8(programs.uavrhc.string(), "the uavrhc program's path");
  std::vector<std::vector<Query>> queries;
  for (const auto& [written, resolved] : spec.scenes) {
    queries.push_back(spec.pairs ? drawn_queries(spec, spec_file, written, resolved)
                                 : std::vector<Query>(1));
  }
  const std::vector<json> combos = override_combinations(spec);
  Plan plan;
  for (std::size_t s = 0; s < spec.scenes.size(); ++s) {
    for (const Query& q : queries[s]) {
      for (const json& overrides : combos) {
        plan_query_runs(spec, spec_file, programs, dir, s, q, overrides, plan);
      }
    }
  }
  write_plan(spec, spec_file, dir, plan);
  if (!quiet) {
    std::cout << fmt::format("{}: {} runs planned in {}\n", spec.name, plan.runs.size(),
                             (dir / "runs.json").string());
  }
  return 0;
}

}  // namespace uavrhc::app
