// `uavrhc sweep collect DIR`: the runs' outputs into one SQLite database, a CSV, figures and
// the side-by-side table. Schema: README, "Sweeps".
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "app/internal/sqlite_db.h"
#include "app/sweep.h"
#include "render/chart.h"
#include "render/image.h"
#include "world/error.h"
#include "world/file_io.h"
#include "world/internal/json_limits.h"
#include "world/trajectory.h"

namespace fs = std::filesystem;

namespace uavrhc::app {
namespace {

using internal::Database;
using nlohmann::json;

json read_json(const fs::path& file) {
  const std::string text = read_file(file);
  uavrhc::internal::check_json_depth(text, file.string());
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: not valid JSON: {}", file.string(), e.what()));
  }
}

std::optional<double> opt_number(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_number()) return std::nullopt;
  return j.at(key).get<double>();
}
std::optional<std::int64_t> opt_int(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_number()) return std::nullopt;
  return static_cast<std::int64_t>(j.at(key).get<double>());
}
std::optional<std::int64_t> opt_bool(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_boolean()) return std::nullopt;
  return j.at(key).get<bool>() ? 1 : 0;
}
std::optional<std::string> opt_text(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_string()) return std::nullopt;
  return j.at(key).get<std::string>();
}

// The leaves of the overrides object as "key=value", sorted.
std::vector<std::string> override_parts(const json& overrides) {
  std::vector<std::string> parts;
  std::vector<const json*> stack{&overrides};
  while (!stack.empty()) {
    const json* node = stack.back();
    stack.pop_back();
    for (auto it = node->begin(); it != node->end(); ++it) {
      if (it->is_object()) {
        stack.push_back(&*it);
      } else {
        parts.push_back(it.key() + "=" + (it->is_string() ? it->get<std::string>() : it->dump()));
      }
    }
  }
  std::sort(parts.begin(), parts.end());
  return parts;
}

// The method's label: the strategy and the override values that vary over the sweep (the
// ones every run shares would only lengthen every label).
std::string method_label(const json& method, const std::vector<std::string>& parts,
                         const std::set<std::string>& common) {
  const std::string s = method.at("strategy").get<std::string>();
  std::string label = s;
  if (s == "fixed") label = fmt::format("fixed N={}", method.at("horizon").get<int>());
  if (s == "ompl") {
    label = fmt::format("ompl {} {:g}s", method.at("planner").get<std::string>(),
                        method.at("time_s").get<double>());
  }
  std::string o;
  for (const std::string& p : parts) {
    if (common.count(p) == 0) o += (o.empty() ? "" : " ") + p;
  }
  return o.empty() ? label : label + " [" + o + "]";
}

// The columns of the runs table, in order (README: the schema). Kept as one list so the
// CREATE, the INSERT and the CSV header agree.
struct Column {
  const char* name;
  const char* type;
};
constexpr Column kRunColumns[] = {
    {"id", "TEXT PRIMARY KEY"},
    {"case_id", "TEXT"},
    {"scene", "TEXT"},
    {"pair", "INTEGER"},
    {"start_x", "REAL"},
    {"start_y", "REAL"},
    {"start_z", "REAL"},
    {"goal_x", "REAL"},
    {"goal_y", "REAL"},
    {"goal_z", "REAL"},
    {"strategy", "TEXT"},
    {"horizon", "INTEGER"},
    {"planner", "TEXT"},
    {"planner_time_s", "REAL"},
    {"seed", "INTEGER"},
    {"overrides", "TEXT"},
    {"repeat", "INTEGER"},
    {"label", "TEXT"},
    {"status", "TEXT"},
    {"exit_status", "INTEGER"},
    {"wall_s", "REAL"},
    {"reached", "INTEGER"},
    {"arrival_step", "INTEGER"},
    {"arrival_time_s", "REAL"},
    {"cost", "REAL"},
    {"cost_ratio", "REAL"},
    {"path_length_m", "REAL"},
    {"solves", "INTEGER"},
    {"total_solve_s", "REAL"},
    {"mean_solve_s", "REAL"},
    {"max_solve_s", "REAL"},
    {"collision_free", "INTEGER"},
    {"within_limits", "INTEGER"},
    {"min_clearance_m", "REAL"},
    {"reason", "TEXT"},
};
constexpr std::size_t kRunColumnCount = sizeof(kRunColumns) / sizeof(kRunColumns[0]);

using Cell = std::variant<std::monostate, std::int64_t, double, std::string>;

template <typename T>
Cell cell(const std::optional<T>& v) {
  if (!v) return std::monostate{};
  return *v;
}

constexpr const char* kStepsHeader =
    "k,horizon,obstacles,binaries,constraints,status,objective,solve_s,nodes,preflight,fallback,"
    "rounds,cpu_s";
constexpr Column kSolveColumns[] = {
    {"run_id", "TEXT"},       {"k", "INTEGER"},         {"horizon", "INTEGER"},
    {"obstacles", "INTEGER"}, {"binaries", "INTEGER"},  {"constraints", "INTEGER"},
    {"status", "TEXT"},       {"objective", "REAL"},    {"solve_s", "REAL"},
    {"nodes", "INTEGER"},     {"preflight", "INTEGER"}, {"fallback", "INTEGER"},
    {"rounds", "INTEGER"},    {"cpu_s", "REAL"},
};

struct RunRow {
  std::vector<Cell> cells;
  std::string label;
  std::string case_id;
  std::string status;
  bool reached = false;
  std::optional<double> cost;
  std::optional<double> total_solve_s;
  std::optional<double> arrival_time_s;
  std::optional<double> max_solve_s;
  bool collision_free = false;
  bool within_limits = false;
  std::vector<double> solve_times;
};

std::vector<std::vector<Cell>> read_steps(const fs::path& file, const std::string& run_id) {
  std::vector<std::vector<Cell>> rows;
  std::istringstream in(read_file(file));
  std::string line;
  if (!std::getline(in, line) || line != kStepsHeader) {
    throw Error(fmt::format("{}: line 1: expected the header '{}'", file.string(), kStepsHeader));
  }
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) f.push_back(item);
    if (f.size() != 13) {
      throw Error(
          fmt::format("{}: line {}: expected 13 fields, got {}", file.string(), number, f.size()));
    }
    std::vector<Cell> row{run_id};
    try {
      for (std::size_t i = 0; i < f.size(); ++i) {
        const std::string type = kSolveColumns[i + 1].type;
        if (type == "TEXT") {
          row.emplace_back(f[i]);
        } else if (type == "REAL") {
          row.emplace_back(std::stod(f[i]));
        } else {
          row.emplace_back(static_cast<std::int64_t>(std::stoll(f[i])));
        }
      }
    } catch (const std::exception&) {
      throw Error(fmt::format("{}: line {}: a field is not a number", file.string(), number));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

double path_length(const Trajectory& t) {
  double length = 0;
  for (std::size_t i = 1; i < t.samples.size(); ++i) {
    length += (t.samples[i].position - t.samples[i - 1].position).norm();
  }
  return length;
}

std::string csv_cell(const Cell& c) {
  if (std::holds_alternative<std::int64_t>(c)) return std::to_string(std::get<std::int64_t>(c));
  if (std::holds_alternative<double>(c)) return fmt::format("{:.10g}", std::get<double>(c));
  if (std::holds_alternative<std::string>(c)) {
    const std::string& s = std::get<std::string>(c);
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  }
  return "";
}

void bind_cell(internal::Statement* st, int i, const Cell& c) {
  if (std::holds_alternative<std::int64_t>(c)) {
    st->bind(i, std::get<std::int64_t>(c));
  } else if (std::holds_alternative<double>(c)) {
    st->bind(i, std::get<double>(c));
  } else if (std::holds_alternative<std::string>(c)) {
    st->bind(i, std::get<std::string>(c));
  } else {
    st->bind_null(i);
  }
}

std::string create_table(const char* name, const Column* columns, std::size_t n) {
  std::string sql = fmt::format("CREATE TABLE {} (", name);
  for (std::size_t i = 0; i < n; ++i) {
    sql += fmt::format("{}{} {}", i ? ", " : "", columns[i].name, columns[i].type);
  }
  return sql + ");";
}

std::string insert_sql(const char* name, std::size_t n) {
  std::string sql = fmt::format("INSERT INTO {} VALUES (", name);
  for (std::size_t i = 0; i < n; ++i) sql += i ? ",?" : "?";
  return sql + ")";
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

int sweep_collect(const fs::path& dir, bool no_render, bool quiet) {
  const fs::path plan_file = dir / "runs.json";
  if (!fs::exists(plan_file)) {
    throw Error(fmt::format("{}: not found (run `uavrhc sweep plan SPEC --out {}` first)",
                            plan_file.string(), dir.string()));
  }
  const json plan = read_json(plan_file);
  if (!plan.is_object() || !plan.contains("runs") || !plan.at("runs").is_array()) {
    throw Error(fmt::format("{}: /runs: expected the list of runs", plan_file.string()));
  }
  std::vector<RunRow> rows;
  std::vector<std::vector<Cell>> solves;
  // Override values every run shares.
  std::set<std::string> common;
  for (std::size_t i = 0; i < plan.at("runs").size(); ++i) {
    const json& r = plan.at("runs").at(i);
    if (!r.is_object() || !r.contains("overrides") || !r.at("overrides").is_object()) {
      throw Error(fmt::format("{}: /runs/{}/overrides: expected an object", plan_file.string(), i));
    }
    const std::vector<std::string> parts = override_parts(r.at("overrides"));
    if (i == 0) {
      common.insert(parts.begin(), parts.end());
    } else {
      std::set<std::string> kept;
      for (const std::string& p : parts) {
        if (common.count(p)) kept.insert(p);
      }
      common = std::move(kept);
    }
  }
  for (std::size_t i = 0; i < plan.at("runs").size(); ++i) {
    const json& r = plan.at("runs").at(i);
    RunRow row;
    std::string id, scene;
    json method, overrides;
    try {
      id = r.at("id").get<std::string>();
      scene = r.at("scene").get<std::string>();
      method = r.at("method");
      overrides = r.at("overrides");
      row.case_id = r.at("case").get<std::string>();
    } catch (const json::exception&) {
      throw Error(fmt::format("{}: /runs/{}: expected a run as `sweep plan` writes it",
                              plan_file.string(), i));
    }
    if (id.size() != 16 || id.find_first_not_of("0123456789abcdef") != std::string::npos) {
      throw Error(fmt::format("{}: /runs/{}/id: expected 16 hex digits", plan_file.string(), i));
    }
    row.label = method_label(method, override_parts(overrides), common);
    const fs::path run_dir = dir / "runs" / id;
    json outcome, summary;
    if (fs::exists(run_dir / "outcome.json")) outcome = read_json(run_dir / "outcome.json");
    row.status = opt_text(outcome, "status").value_or("missing");
    const bool has_summary =
        row.status != "missing" && row.status != "timeout" && fs::exists(run_dir / "summary.json");
    if (has_summary) summary = read_json(run_dir / "summary.json");
    const json verification = summary.is_object() && summary.contains("verification")
                                  ? summary.at("verification")
                                  : json();
    const auto point = [&](const char* key, int axis) -> Cell {
      if (!r.contains(key) || !r.at(key).is_array()) return std::monostate{};
      return r.at(key).at(axis).get<double>();
    };
    const std::optional<std::int64_t> arrival = opt_int(summary, "arrival_step");
    const std::optional<double> dt = opt_number(summary, "dt");
    if (arrival && dt) row.arrival_time_s = static_cast<double>(*arrival) * *dt;
    row.reached = opt_bool(summary, "reached").value_or(0) == 1;
    row.cost = opt_number(summary, "cost");
    row.total_solve_s = opt_number(summary, "total_solve_s");
    row.max_solve_s = opt_number(summary, "max_solve_s");
    row.collision_free = opt_bool(verification, "collision_free").value_or(0) == 1;
    row.within_limits = opt_bool(verification, "within_limits").value_or(0) == 1;
    std::optional<double> length;
    if (has_summary && fs::exists(run_dir / "trajectory.csv")) {
      length = path_length(read_trajectory_csv(run_dir / "trajectory.csv"));
    }
    if (has_summary && fs::exists(run_dir / "steps.csv")) {
      for (auto& s : read_steps(run_dir / "steps.csv", id)) {
        row.solve_times.push_back(std::get<double>(s[8]));
        solves.push_back(std::move(s));
      }
    }
    row.cells = {id,
                 row.case_id,
                 scene,
                 cell(opt_int(r, "pair")),
                 point("start", 0),
                 point("start", 1),
                 point("start", 2),
                 point("goal", 0),
                 point("goal", 1),
                 point("goal", 2),
                 method.at("strategy").get<std::string>(),
                 cell(opt_int(method, "horizon")),
                 cell(opt_text(method, "planner")),
                 cell(opt_number(method, "time_s")),
                 cell(opt_int(method, "seed")),
                 overrides.dump(),
                 cell(opt_int(r, "repeat")),
                 row.label,
                 row.status,
                 cell(opt_int(outcome, "exit_status")),
                 cell(opt_number(outcome, "wall_s")),
                 has_summary ? Cell(std::int64_t{row.reached}) : Cell(),
                 cell(arrival),
                 cell(row.arrival_time_s),
                 cell(row.cost),
                 Cell(),  // cost_ratio, below
                 cell(length),
                 cell(opt_int(summary, "solves")),
                 cell(row.total_solve_s),
                 cell(opt_number(summary, "mean_solve_s")),
                 cell(row.max_solve_s),
                 cell(opt_bool(verification, "collision_free")),
                 cell(opt_bool(verification, "within_limits")),
                 cell(opt_number(verification, "min_clearance_m")),
                 cell(opt_text(summary, "reason"))};
    rows.push_back(std::move(row));
  }
  // Cost ratio to the best reached, collision-free run of the same case (scene and query).
  std::map<std::string, double> best;
  for (const RunRow& row : rows) {
    if (!row.reached || !row.collision_free || !row.cost) continue;
    auto [it, inserted] = best.emplace(row.case_id, *row.cost);
    if (!inserted) it->second = std::min(it->second, *row.cost);
  }
  for (RunRow& row : rows) {
    if (!row.reached || !row.cost) continue;
    const auto it = best.find(row.case_id);
    if (it != best.end() && it->second > 0) row.cells[25] = *row.cost / it->second;
  }

  // The database: written beside, then renamed, so a reader never sees half of it.
  const fs::path db_file = dir / "results.sqlite";
  const fs::path tmp = dir / fmt::format("results.sqlite.tmp{}", ::getpid());
  fs::remove(tmp);
  {
    Database db(tmp, true);
    db.exec("PRAGMA journal_mode=OFF; PRAGMA synchronous=OFF; BEGIN;");
    db.exec(create_table("runs", kRunColumns, kRunColumnCount));
    db.exec(create_table("solves", kSolveColumns, sizeof(kSolveColumns) / sizeof(Column)));
    db.exec("CREATE TABLE sweep (key TEXT PRIMARY KEY, value TEXT);");
    auto ins = db.prepare(insert_sql("runs", kRunColumnCount));
    for (const RunRow& row : rows) {
      for (std::size_t i = 0; i < row.cells.size(); ++i) {
        bind_cell(&ins, static_cast<int>(i + 1), row.cells[i]);
      }
      ins.step();
      ins.reset();
    }
    auto ins_s = db.prepare(insert_sql("solves", sizeof(kSolveColumns) / sizeof(Column)));
    for (const auto& s : solves) {
      for (std::size_t i = 0; i < s.size(); ++i) bind_cell(&ins_s, static_cast<int>(i + 1), s[i]);
      ins_s.step();
      ins_s.reset();
    }
    auto meta = db.prepare("INSERT INTO sweep VALUES (?, ?)");
    const auto put = [&](const std::string& k, const std::string& v) {
      meta.bind(1, k);
      meta.bind(2, v);
      meta.step();
      meta.reset();
    };
    put("schema_version", "1");
    put("sweep", plan.value("sweep", ""));
    put("runs_total", std::to_string(rows.size()));
    db.exec(
        "CREATE INDEX solves_run ON solves(run_id); CREATE INDEX runs_case ON runs(case_id);"
        " CREATE INDEX runs_label ON runs(label); COMMIT;");
  }
  fs::rename(tmp, db_file);

  std::string csv;
  for (std::size_t i = 0; i < kRunColumnCount; ++i)
    csv += (i ? "," : "") + std::string(kRunColumns[i].name);
  csv += "\n";
  for (const RunRow& row : rows) {
    for (std::size_t i = 0; i < row.cells.size(); ++i)
      csv += (i ? "," : "") + csv_cell(row.cells[i]);
    csv += "\n";
  }
  write_file_atomically(dir / "results.csv", csv);

  // Side by side, one line per method, in the plan's order.
  std::vector<std::string> labels;
  std::map<std::string, std::vector<const RunRow*>> by_label;
  for (const RunRow& row : rows) {
    if (by_label[row.label].empty()) labels.push_back(row.label);
    by_label[row.label].push_back(&row);
  }
  std::string table =
      "| method | runs | done | reached | reach % | mean arrival s | mean planning s | max solve "
      "s | collision free | within limits | median cost ratio | failed | timed out |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  BarLineChartData reach, ratio;
  LineChartData times;
  reach.title = "Reach rate by method";
  reach.bar_label = "Reach rate [%]";
  reach.line_label = "Mean planning time [s]";
  reach.x_label = "Method";
  ratio.title = "Cost ratio to the best run of the same case (reached runs)";
  ratio.bar_label = "Median cost ratio";
  ratio.line_label = "Worst cost ratio";
  ratio.line_unit = "";
  ratio.x_label = "Method";
  times.title = "Solve-time distribution (each MILP solve; OMPL: its planning time)";
  times.x_label = "Fraction of solves";
  times.y_label = "Solve time [s]";
  times.log_y = true;
  int done_total = 0;
  for (const std::string& label : labels) {
    const auto& list = by_label[label];
    int done = 0, reached = 0, free = 0, within = 0, failed = 0, timeout = 0;
    std::vector<double> arrivals, planning, ratios, solve_times;
    double max_solve = 0;
    for (const RunRow* row : list) {
      if (row->status != "missing") ++done;
      if (row->status == "timeout") ++timeout;
      if (row->status == "bad_input" || row->status == "crashed") ++failed;
      if (row->reached) ++reached;
      if (row->collision_free) ++free;
      if (row->within_limits) ++within;
      if (row->reached && row->arrival_time_s) arrivals.push_back(*row->arrival_time_s);
      if (row->total_solve_s) planning.push_back(*row->total_solve_s);
      if (row->max_solve_s) max_solve = std::max(max_solve, *row->max_solve_s);
      if (std::holds_alternative<double>(row->cells[25])) {
        ratios.push_back(std::get<double>(row->cells[25]));
      }
      solve_times.insert(solve_times.end(), row->solve_times.begin(), row->solve_times.end());
    }
    done_total += done;
    const auto mean = [](const std::vector<double>& v) {
      double s = 0;
      for (double x : v) s += x;
      return v.empty() ? 0.0 : s / static_cast<double>(v.size());
    };
    const double rate = done ? 100.0 * reached / done : 0.0;
    table += fmt::format(
        "| {} | {} | {} | {} | {:.0f} | {} | {:.3f} | {:.3f} | {} | {} | {} | {} | {} |\n", label,
        list.size(), done, reached, rate,
        arrivals.empty() ? "-" : fmt::format("{:.1f}", mean(arrivals)), mean(planning), max_solve,
        free, within, ratios.empty() ? "-" : fmt::format("{:.3f}", median(ratios)), failed,
        timeout);
    reach.categories.push_back(label);
    reach.bar_values.push_back(rate);
    reach.line_values.push_back(mean(planning));
    ratio.categories.push_back(label);
    ratio.bar_values.push_back(ratios.empty() ? 0.0 : median(ratios));
    ratio.line_values.push_back(ratios.empty() ? 0.0
                                               : *std::max_element(ratios.begin(), ratios.end()));
    if (!solve_times.empty()) {
      std::sort(solve_times.begin(), solve_times.end());
      LineSeries s;
      s.label = label;
      // At most 200 points a series (evenly spaced ranks, the largest always included).
      const std::size_t n = solve_times.size();
      const std::size_t points = std::min<std::size_t>(n, 200);
      for (std::size_t j = 0; j < points; ++j) {
        const std::size_t i = points == 1 ? n - 1 : j * (n - 1) / (points - 1);
        s.x.push_back(n == 1 ? 1.0 : static_cast<double>(i) / static_cast<double>(n - 1));
        s.y.push_back(std::max(solve_times[i], 1e-4));
      }
      times.series.push_back(std::move(s));
    }
  }
  const std::string header =
      fmt::format("{}: {} of {} runs done\n\n", plan.value("sweep", ""), done_total, rows.size());
  write_file_atomically(dir / "summary.md", header + table);
  if (!no_render) {
    write_png(dir / "figures" / "reach_rate.png", render_bar_line_chart(reach));
    write_png(dir / "figures" / "cost_ratio.png", render_bar_line_chart(ratio));
    if (!times.series.empty()) {
      write_png(dir / "figures" / "solve_times.png", render_line_chart(times));
    }
  }
  if (!quiet) {
    std::cout << header << table << "\noutputs in " << dir.string()
              << ": results.sqlite, results.csv, summary.md" << (no_render ? "" : ", figures/")
              << "\n";
  }
  return done_total == static_cast<int>(rows.size()) ? 0 : 1;
}

}  // namespace uavrhc::app
