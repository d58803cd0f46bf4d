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
#include <string_view>
#include <variant>
#include <vector>

#include "app/internal/sqlite_db.h"
#include "app/internal/sweep_files.h"
#include "app/output_stage.h"
#include "app/report.h"
#include "app/sweep.h"
#include "render/chart.h"
#include "render/image.h"
#include "world/error.h"
#include "world/file_io.h"
#include "world/trajectory.h"

namespace fs = std::filesystem;

namespace uavrhc::app {
namespace {

using internal::Database;
using nlohmann::json;

// A sweep file is at most `cap` bytes (a hostile folder cannot make collect read without end).
void require_size(const fs::path& file, std::uintmax_t cap) {
  std::error_code ec;
  if (fs::is_regular_file(file, ec) && fs::file_size(file, ec) > cap) {
    throw Error(
        fmt::format("{}: larger than {} bytes: not a file this sweep wrote", file.string(), cap));
  }
}

std::string read_capped(const fs::path& file, std::uintmax_t cap) {
  require_size(file, cap);
  return read_file(file);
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
std::string method_label(const PlannedRun& run, const std::vector<std::string>& parts,
                         const std::set<std::string>& common) {
  std::string label = run.strategy;
  if (run.horizon) label = fmt::format("{} N={}", run.strategy, *run.horizon);
  if (run.strategy == "ompl") label = fmt::format("ompl {} {:g}s", *run.planner, *run.time_s);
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

constexpr Column kSolveColumns[] = {
    {"run_id", "TEXT"},       {"k", "INTEGER"},         {"horizon", "INTEGER"},
    {"obstacles", "INTEGER"}, {"binaries", "INTEGER"},  {"constraints", "INTEGER"},
    {"status", "TEXT"},       {"objective", "REAL"},    {"solve_s", "REAL"},
    {"nodes", "INTEGER"},     {"preflight", "INTEGER"}, {"fallback", "INTEGER"},
    {"rounds", "INTEGER"},    {"cpu_s", "REAL"},
};
constexpr std::size_t kSolveColumnCount = sizeof(kSolveColumns) / sizeof(kSolveColumns[0]);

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

// The figures, in figures/.
constexpr const char* kFigureFiles[] = {"reach_rate.png", "cost_ratio.png", "solve_times.png"};
// Most methods (labels) a figure shows: past it one bar or curve a method is unreadable, and
// 100,000 labels took 4.3 GB and 190 s to end in a chart without room (summary.md lists them).
constexpr std::size_t kMaxChartMethods = 40;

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

// Every output name free before anything is read further (README: nothing is written when the
// input is bad, and an output that then fails is exit 1).
void require_output_targets(const fs::path& dir, const fs::path& db_file, const fs::path& tmp,
                            bool no_render) {
  for (const fs::path& f : {db_file, tmp, dir / "results.csv", dir / "summary.md"}) {
    require_file_target(f, "a result file of the sweep");
  }
  if (!no_render) {
    require_folder_target(dir / "figures");
    for (const char* png : kFigureFiles) require_file_target(dir / "figures" / png, "a figure");
  }
}

// Override values every run shares.
std::set<std::string> common_overrides(const SweepPlan& plan) {
  std::set<std::string> common;
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    const std::vector<std::string> parts = override_parts(plan.runs[i].overrides);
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
  return common;
}

// The database, built in a temporary file beside the result (removed unless it is renamed
// into place at the end); the solves go into it as they are read, so that a sweep's millions
// of solves are never held in memory. Its own failures are output failures (exit 1).
// Non-copyable.
class ResultsDatabase {
 public:
  explicit ResultsDatabase(const fs::path& tmp) : guard_{tmp} {
    stage([&] {
      db_.emplace(tmp, true);
      db_->exec("PRAGMA journal_mode=OFF; PRAGMA synchronous=OFF; BEGIN;");
      db_->exec(create_table("runs", kRunColumns, kRunColumnCount));
      db_->exec(create_table("solves", kSolveColumns, kSolveColumnCount));
      db_->exec("CREATE TABLE sweep (key TEXT PRIMARY KEY, value TEXT);");
      solves_.emplace(db_->prepare(insert_sql("solves", kSolveColumnCount)));
    });
  }
  ResultsDatabase(const ResultsDatabase&) = delete;
  ResultsDatabase& operator=(const ResultsDatabase&) = delete;

  void add_solve(const std::string& run_id, const SolveRow& s) {
    stage([&] {
      const Cell cells[] = {run_id,        s.k,        s.horizon,   s.obstacles, s.binaries,
                            s.constraints, s.status,   s.objective, s.solve_s,   s.nodes,
                            s.preflight,   s.fallback, s.rounds,    s.cpu_s};
      for (std::size_t i = 0; i < kSolveColumnCount; ++i) {
        bind_cell(&*solves_, static_cast<int>(i + 1), cells[i]);
      }
      solves_->step();
      solves_->reset();
    });
  }

  // The runs, the sweep's own rows and the indexes; then the file is closed.
  void finish(const std::vector<RunRow>& rows, const std::string& sweep) {
    stage([&] {
      auto ins = db_->prepare(insert_sql("runs", kRunColumnCount));
      for (const RunRow& row : rows) {
        for (std::size_t i = 0; i < row.cells.size(); ++i) {
          bind_cell(&ins, static_cast<int>(i + 1), row.cells[i]);
        }
        ins.step();
        ins.reset();
      }
      auto meta = db_->prepare("INSERT INTO sweep VALUES (?, ?)");
      const auto put = [&](const std::string& k, const std::string& v) {
        meta.bind(1, k);
        meta.bind(2, v);
        meta.step();
        meta.reset();
      };
      put("schema_version", "1");
      put("sweep", sweep);
      put("runs_total", std::to_string(rows.size()));
      db_->exec(
          "CREATE INDEX solves_run ON solves(run_id); CREATE INDEX runs_case ON runs(case_id);"
          " CREATE INDEX runs_label ON runs(label); COMMIT;");
      solves_.reset();
      db_.reset();
    });
  }

  void rename_to(const fs::path& file) {
    output_stage("writing " + file.string(), [&] {
      std::error_code ec;
      fs::rename(guard_.file, file, ec);
      if (ec) {
        throw Error(
            fmt::format("cannot rename {} into place: {}", guard_.file.string(), ec.message()));
      }
      guard_.kept = true;
    });
  }

 private:
  template <typename Step>
  void stage(Step&& step) {
    output_stage("writing " + guard_.file.string(), step);
  }

  // First member: the file goes last, after the database is closed, and also when the
  // constructor fails.
  struct RemoveUnlessKept {
    fs::path file;
    bool kept = false;
    ~RemoveUnlessKept() {
      std::error_code ec;
      if (!kept) fs::remove(file, ec);
    }
  } guard_;
  std::optional<Database> db_;
  std::optional<internal::Statement> solves_;
};

// The runs table's cells of one run.
std::vector<Cell> run_cells(const PlannedRun& r, const RunRow& row,
                            const std::optional<RunOutcome>& outcome,
                            const std::optional<RunSummary>& summary,
                            const std::optional<double>& length) {
  const auto coordinate = [](const std::optional<Eigen::Vector3d>& p, int axis) -> Cell {
    if (!p) return std::monostate{};
    return (*p)[axis];
  };
  return {r.id,
          row.case_id,
          r.scene,
          cell(r.pair),
          coordinate(r.start, 0),
          coordinate(r.start, 1),
          coordinate(r.start, 2),
          coordinate(r.goal, 0),
          coordinate(r.goal, 1),
          coordinate(r.goal, 2),
          r.strategy,
          cell(r.horizon),
          cell(r.planner),
          cell(r.time_s),
          cell(r.seed),
          r.overrides.dump(),
          Cell(r.repeat),
          row.label,
          row.status,
          outcome ? Cell(outcome->exit_status) : Cell(),
          outcome ? Cell(outcome->wall_s) : Cell(),
          summary ? Cell(std::int64_t{row.reached}) : Cell(),
          summary ? cell(summary->arrival_step) : Cell(),
          cell(row.arrival_time_s),
          cell(row.cost),
          Cell(),  // cost_ratio: set_cost_ratios()
          cell(length),
          summary ? Cell(summary->solves) : Cell(),
          cell(row.total_solve_s),
          summary ? Cell(summary->mean_solve_s) : Cell(),
          cell(row.max_solve_s),
          summary ? Cell(std::int64_t{row.collision_free}) : Cell(),
          summary ? Cell(std::int64_t{row.within_limits}) : Cell(),
          summary ? cell(summary->min_clearance_m) : Cell(),
          summary ? Cell(summary->reason) : Cell()};
}
constexpr std::size_t kCostRatioCell = 25;
static_assert(std::string_view(kRunColumns[kCostRatioCell].name) == "cost_ratio");

// One run's files (outcome.json, summary.json, trajectory.csv, steps.csv: each optional) as
// its row; its solves go into `db`, counted in `solves_total`. A bad file is bad input.
RunRow read_run(const fs::path& dir, const PlannedRun& r, const std::set<std::string>& common,
                ResultsDatabase& db, std::size_t& solves_total) {
  std::error_code ec;  // error_code forms: a name past NAME_MAX is a missing file
  const auto exists = [&ec](const fs::path& f) { return fs::exists(f, ec); };
  RunRow row;
  row.case_id = r.case_id;
  row.label = method_label(r, override_parts(r.overrides), common);
  const fs::path run_dir = dir / "runs" / r.id;
  std::optional<RunOutcome> outcome;
  if (exists(run_dir / "outcome.json")) {
    const fs::path f = run_dir / "outcome.json";
    outcome = parse_run_outcome(read_capped(f, kMaxRunFileBytes), f.string());
  }
  row.status = outcome ? outcome->status : "missing";
  const bool has_summary = outcome && row.status != "timeout" && exists(run_dir / "summary.json");
  std::optional<RunSummary> summary;
  if (has_summary) {
    const fs::path f = run_dir / "summary.json";
    summary = parse_run_summary(read_capped(f, kMaxRunFileBytes), f.string());
    if (summary->arrival_step) {
      row.arrival_time_s = static_cast<double>(*summary->arrival_step) * summary->dt;
    }
    row.reached = summary->reached;
    row.cost = summary->cost;
    row.total_solve_s = summary->total_solve_s;
    row.max_solve_s = summary->max_solve_s;
    row.collision_free = summary->collision_free;
    row.within_limits = summary->within_limits;
  }
  std::optional<double> length;
  if (has_summary && exists(run_dir / "trajectory.csv")) {
    const fs::path f = run_dir / "trajectory.csv";
    require_size(f, kMaxRunFileBytes);
    length = path_length(read_trajectory_csv(f));
  }
  if (has_summary && exists(run_dir / "steps.csv")) {
    const fs::path f = run_dir / "steps.csv";
    parse_steps_csv(read_capped(f, kMaxRunFileBytes), f.string(), [&](const SolveRow& s) {
      if (++solves_total > kMaxSweepSolves) {
        throw Error(
            fmt::format("{}: more than {} solves in all (steps.csv rows): collect the "
                        "sweep in parts",
                        f.string(), kMaxSweepSolves));
      }
      row.solve_times.push_back(s.solve_s);
      db.add_solve(r.id, s);
    });
  }
  row.cells = run_cells(r, row, outcome, summary, length);
  return row;
}

// Cost ratio to the best reached, collision-free run of the same case (scene and query).
void set_cost_ratios(std::vector<RunRow>& rows) {
  std::map<std::string, double> best;
  for (const RunRow& row : rows) {
    if (!row.reached || !row.collision_free || !row.cost) continue;
    auto [it, inserted] = best.emplace(row.case_id, *row.cost);
    if (!inserted) it->second = std::min(it->second, *row.cost);
  }
  for (RunRow& row : rows) {
    if (!row.reached || !row.cost) continue;
    const auto it = best.find(row.case_id);
    if (it == best.end() || !(it->second > 0)) continue;
    const double ratio = *row.cost / it->second;
    if (std::isfinite(ratio)) row.cells[kCostRatioCell] = ratio;
  }
}

std::string results_csv(const std::vector<RunRow>& rows) {
  std::string csv;
  for (std::size_t i = 0; i < kRunColumnCount; ++i)
    csv += (i ? "," : "") + std::string(kRunColumns[i].name);
  csv += "\n";
  for (const RunRow& row : rows) {
    for (std::size_t i = 0; i < row.cells.size(); ++i)
      csv += (i ? "," : "") + csv_cell(row.cells[i]);
    csv += "\n";
  }
  return csv;
}

// What one method's runs (one label) add up to.
struct MethodStats {
  int done = 0, reached = 0, free = 0, within = 0, failed = 0, timeout = 0;
  std::vector<double> arrivals, planning, ratios, solve_times;
  double max_solve = 0;
};

MethodStats method_stats(const std::vector<const RunRow*>& list, bool with_solve_times) {
  MethodStats m;
  for (const RunRow* row : list) {
    if (row->status != "missing") ++m.done;
    if (row->status == "timeout") ++m.timeout;
    if (row->status == "bad_input" || row->status == "crashed") ++m.failed;
    if (row->reached) ++m.reached;
    if (row->collision_free) ++m.free;
    if (row->within_limits) ++m.within;
    if (row->reached && row->arrival_time_s) m.arrivals.push_back(*row->arrival_time_s);
    if (row->total_solve_s) m.planning.push_back(*row->total_solve_s);
    if (row->max_solve_s) m.max_solve = std::max(m.max_solve, *row->max_solve_s);
    if (std::holds_alternative<double>(row->cells[kCostRatioCell])) {
      m.ratios.push_back(std::get<double>(row->cells[kCostRatioCell]));
    }
    if (with_solve_times) {
      m.solve_times.insert(m.solve_times.end(), row->solve_times.begin(), row->solve_times.end());
    }
  }
  return m;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// The side-by-side table (summary.md) and the figures' data, one method a line.
struct MethodSummary {
  std::string table =
      "| method | runs | done | reached | reach % | mean arrival s | mean planning s | max solve "
      "s | collision free | within limits | median cost ratio | failed | timed out |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  BarLineChartData reach, ratio;
  LineChartData times;
  bool draw = false;  // the figures are drawn
  std::size_t methods = 0;
  int done_total = 0;
};

// A chart of one bar and one line value per method.
BarLineChartData method_chart(const char* title, const char* bar_label, const char* line_label) {
  BarLineChartData chart;
  chart.title = title;
  chart.bar_label = bar_label;
  chart.line_label = line_label;
  chart.x_label = "Method";
  return chart;
}

void title_charts(MethodSummary& out) {
  out.reach = method_chart("Reach rate by method", "Reach rate [%]", "Mean planning time [s]");
  out.ratio = method_chart("Cost ratio to the best run of the same case (reached runs)",
                           "Median cost ratio", "Worst cost ratio");
  out.ratio.line_unit = "";
  out.times.title = "Solve-time distribution (each MILP solve; OMPL: its planning time)";
  out.times.x_label = "Fraction of solves";
  out.times.y_label = "Solve time [s]";
  out.times.log_y = true;
}

// A method's solve times as a distribution: at most 200 points (evenly spaced ranks, the
// largest always included).
LineSeries solve_time_series(const std::string& label, std::vector<double> solve_times) {
  std::sort(solve_times.begin(), solve_times.end());
  LineSeries s;
  s.label = label;
  const std::size_t n = solve_times.size();
  const std::size_t points = std::min<std::size_t>(n, 200);
  for (std::size_t j = 0; j < points; ++j) {
    const std::size_t i = points == 1 ? n - 1 : j * (n - 1) / (points - 1);
    s.x.push_back(n == 1 ? 1.0 : static_cast<double>(i) / static_cast<double>(n - 1));
    s.y.push_back(std::max(solve_times[i], 1e-4));
  }
  return s;
}

void add_method(const std::string& label, std::size_t runs, const MethodStats& m,
                MethodSummary& out) {
  out.done_total += m.done;
  const double rate = m.done ? 100.0 * m.reached / m.done : 0.0;
  out.table += fmt::format(
      "| {} | {} | {} | {} | {:.0f} | {} | {:.3f} | {:.3f} | {} | {} | {} | {} | {} |\n", label,
      runs, m.done, m.reached, rate,
      m.arrivals.empty() ? "-" : fmt::format("{:.1f}", mean(m.arrivals)), mean(m.planning),
      m.max_solve, m.free, m.within,
      m.ratios.empty() ? "-" : fmt::format("{:.3f}", median(m.ratios)), m.failed, m.timeout);
  if (!out.draw) return;
  out.reach.categories.push_back(label);
  out.reach.bar_values.push_back(rate);
  out.reach.line_values.push_back(mean(m.planning));
  out.ratio.categories.push_back(label);
  out.ratio.bar_values.push_back(m.ratios.empty() ? 0.0 : median(m.ratios));
  out.ratio.line_values.push_back(
      m.ratios.empty() ? 0.0 : *std::max_element(m.ratios.begin(), m.ratios.end()));
  if (!m.solve_times.empty()) out.times.series.push_back(solve_time_series(label, m.solve_times));
}

// Side by side, one line per method, in the plan's order.
MethodSummary summarise_methods(const std::vector<RunRow>& rows, bool no_render) {
  std::vector<std::string> labels;
  std::map<std::string, std::vector<const RunRow*>> by_label;
  for (const RunRow& row : rows) {
    if (by_label[row.label].empty()) labels.push_back(row.label);
    by_label[row.label].push_back(&row);
  }
  MethodSummary out;
  title_charts(out);
  out.methods = labels.size();
  out.draw = !no_render && labels.size() <= kMaxChartMethods;
  for (const std::string& label : labels) {
    const auto& list = by_label[label];
    add_method(label, list.size(), method_stats(list, out.draw), out);
  }
  return out;
}

void write_figures(const fs::path& dir, const MethodSummary& s) {
  output_stage("writing the figures into " + (dir / "figures").string(), [&] {
    write_png(dir / "figures" / kFigureFiles[0], render_bar_line_chart(s.reach));
    write_png(dir / "figures" / kFigureFiles[1], render_bar_line_chart(s.ratio));
    if (!s.times.series.empty()) {
      write_png(dir / "figures" / kFigureFiles[2], render_line_chart(s.times));
    }
  });
}

}  // namespace

int sweep_collect(const fs::path& dir, bool no_render, bool quiet) {
  const fs::path plan_file = dir / "runs.json";
  std::error_code ec;  // error_code form: a name past NAME_MAX is a missing file
  if (!fs::exists(plan_file, ec)) {
    throw Error(fmt::format("{}: not found (run `uavrhc sweep plan SPEC --out {}` first)",
                            plan_file.string(), dir.string()));
  }
  const SweepPlan plan =
      parse_sweep_plan(read_capped(plan_file, kMaxPlanBytes), plan_file.string());
  const fs::path db_file = dir / "results.sqlite";
  const fs::path tmp = dir / fmt::format("results.sqlite.tmp{}", ::getpid());
  require_output_targets(dir, db_file, tmp, no_render);
  const std::set<std::string> common = common_overrides(plan);
  // A bad file of a run is bad input (exit 2) and leaves no output.
  ResultsDatabase db(tmp);
  std::vector<RunRow> rows;
  std::size_t solves_total = 0;
  for (const PlannedRun& r : plan.runs) rows.push_back(read_run(dir, r, common, db, solves_total));
  set_cost_ratios(rows);
  db.finish(rows, plan.sweep);
  const std::string csv = results_csv(rows);
  const MethodSummary methods = summarise_methods(rows, no_render);
  const std::string header =
      fmt::format("{}: {} of {} runs done\n\n", plan.sweep, methods.done_total, rows.size());
  // The outputs, once every input is read: the database first (renamed into place), then the
  // CSV, the table and the figures; a failure among them is exit 1, naming the file.
  db.rename_to(db_file);
  output_stage("writing the results into " + dir.string(), [&] {
    write_file_atomically(dir / "results.csv", csv);
    write_file_atomically(dir / "summary.md", header + methods.table);
  });
  if (!no_render && !methods.draw) {
    std::cerr << fmt::format(
        "uavrhc: note: figures not drawn: {} methods, a figure shows at most {} (summary.md "
        "lists every one)\n",
        methods.methods, kMaxChartMethods);
  }
  if (methods.draw) write_figures(dir, methods);
  if (!quiet) {
    std::cout << header << methods.table << "\noutputs in " << dir.string()
              << ": results.sqlite, results.csv, summary.md" << (no_render ? "" : ", figures/")
              << "\n";
  }
  return methods.done_total == static_cast<int>(rows.size()) ? 0 : 1;
}

}  // namespace uavrhc::app
