#include "planner/milp_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

#include "world/error.h"

namespace uavrhc {

namespace {

std::string full_precision(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

// Fixed MPS numeric fields hold 12 characters: the most digits that fit.
std::string mps_number(double value) {
  char buffer[40];
  for (int precision = 12; precision >= 1; --precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, value);
    if (std::string(buffer).size() <= 12) return buffer;
  }
  throw Error("write_mps: the number " + full_precision(value) +
              " does not fit a fixed MPS field; use the LP export");
}

std::string pad(const std::string& text, std::size_t width) {
  std::string out = text;
  if (out.size() < width) out.append(width - out.size(), ' ');
  return out;
}

// One fixed-format MPS data line: fields at columns 2-3, 5-12, 15-22, 25-36, 40-47, 50-61.
std::string mps_line(const std::string& f1, const std::string& f2, const std::string& f3,
                     const std::string& f4, const std::string& f5 = "",
                     const std::string& f6 = "") {
  std::string line = " " + pad(f1, 2) + " " + pad(f2, 8) + "  " + pad(f3, 8) + "  " + pad(f4, 12);
  if (!f5.empty()) line += "   " + pad(f5, 8) + "  " + f6;
  while (!line.empty() && line.back() == ' ') line.pop_back();
  return line + "\n";
}

void append_terms(std::ostringstream& out, const std::vector<int>& columns,
                  const std::vector<double>& coefficients,
                  const std::vector<MilpModel::Column>& all) {
  if (columns.empty()) {
    out << " 0 " << all.front().name;
    return;
  }
  for (std::size_t j = 0; j < columns.size(); ++j) {
    if (j > 0 && j % 8 == 0) out << "\n   ";
    const double c = coefficients[j];
    out << (c < 0 ? " - " : " + ") << full_precision(std::abs(c)) << ' '
        << all[static_cast<std::size_t>(columns[j])].name;
  }
}

}  // namespace

int MilpModel::add_column(std::string name, double lower, double upper, double objective,
                          bool integer) {
  columns_.push_back(Column{std::move(name), lower, upper, objective, integer});
  return static_cast<int>(columns_.size()) - 1;
}

int MilpModel::add_binary(std::string name, double objective) {
  return add_column(std::move(name), 0.0, 1.0, objective, true);
}

int MilpModel::add_row(std::string name, std::vector<int> columns, std::vector<double> coefficients,
                       Sense sense, double rhs) {
  if (columns.size() != coefficients.size()) {
    throw Error("MilpModel::add_row: row '" + name + "' has " + std::to_string(columns.size()) +
                " columns but " + std::to_string(coefficients.size()) + " coefficients");
  }
  rows_.push_back(Row{std::move(name), std::move(columns), std::move(coefficients), sense, rhs});
  return static_cast<int>(rows_.size()) - 1;
}

int MilpModel::num_integer() const {
  return static_cast<int>(
      std::count_if(columns_.begin(), columns_.end(), [](const Column& c) { return c.integer; }));
}

long MilpModel::num_nonzeros() const {
  long n = 0;
  for (const Row& r : rows_) n += static_cast<long>(r.columns.size());
  return n;
}

double MilpModel::objective_value(const std::vector<double>& x) const {
  double value = 0.0;
  for (std::size_t j = 0; j < columns_.size(); ++j) value += columns_[j].objective * x.at(j);
  return value;
}

double MilpModel::max_violation(const std::vector<double>& x) const {
  double worst = 0.0;
  for (std::size_t j = 0; j < columns_.size(); ++j) {
    worst = std::max({worst, columns_[j].lower - x.at(j), x.at(j) - columns_[j].upper});
  }
  for (const Row& r : rows_) {
    double lhs = 0.0;
    for (std::size_t j = 0; j < r.columns.size(); ++j) {
      lhs += r.coefficients[j] * x.at(static_cast<std::size_t>(r.columns[j]));
    }
    const double d = lhs - r.rhs;
    if (r.sense == Sense::kLe) worst = std::max(worst, d);
    if (r.sense == Sense::kGe) worst = std::max(worst, -d);
    if (r.sense == Sense::kEq) worst = std::max(worst, std::abs(d));
  }
  return worst;
}

std::string MilpModel::write_lp() const {
  if (columns_.empty()) throw Error("MilpModel::write_lp: the model has no columns");
  std::ostringstream out;
  out << "\\ uavrhc horizon problem: " << columns_.size() << " columns, " << rows_.size()
      << " rows, " << num_integer() << " integer\nMinimize\n obj:";
  std::vector<int> obj_columns;
  std::vector<double> obj_coefficients;
  for (std::size_t j = 0; j < columns_.size(); ++j) {
    if (columns_[j].objective != 0.0) {
      obj_columns.push_back(static_cast<int>(j));
      obj_coefficients.push_back(columns_[j].objective);
    }
  }
  append_terms(out, obj_columns, obj_coefficients, columns_);
  out << "\nSubject To\n";
  for (const Row& r : rows_) {
    out << ' ' << r.name << ':';
    append_terms(out, r.columns, r.coefficients, columns_);
    out << (r.sense == Sense::kLe   ? " <= "
            : r.sense == Sense::kGe ? " >= "
                                    : " = ")
        << full_precision(r.rhs) << '\n';
  }
  out << "Bounds\n";
  for (const Column& c : columns_) {
    if (c.integer && c.lower == 0.0 && c.upper == 1.0) continue;  // in Binaries
    const bool lo_inf = std::isinf(c.lower);
    const bool hi_inf = std::isinf(c.upper);
    if (lo_inf && hi_inf) {
      out << ' ' << c.name << " free\n";
    } else if (c.lower == c.upper) {
      out << ' ' << c.name << " = " << full_precision(c.lower) << '\n';
    } else if (hi_inf) {
      out << ' ' << c.name << " >= " << full_precision(c.lower) << '\n';
    } else {
      out << ' ' << (lo_inf ? std::string("-inf") : full_precision(c.lower)) << " <= " << c.name
          << " <= " << full_precision(c.upper) << '\n';
    }
  }
  std::ostringstream binaries;
  std::ostringstream generals;
  for (const Column& c : columns_) {
    if (!c.integer) continue;
    ((c.lower == 0.0 && c.upper == 1.0) ? binaries : generals) << ' ' << c.name << '\n';
  }
  if (!binaries.str().empty()) out << "Binaries\n" << binaries.str();
  if (!generals.str().empty()) out << "Generals\n" << generals.str();
  out << "End\n";
  return out.str();
}

std::string MilpModel::write_mps() const {
  if (columns_.empty()) throw Error("MilpModel::write_mps: the model has no columns");
  auto col_name = [](std::size_t j) { return "C" + std::to_string(j + 1); };
  auto row_name = [](std::size_t i) { return "R" + std::to_string(i + 1); };
  if (columns_.size() > 9999999 || rows_.size() > 9999999) {
    throw Error("MilpModel::write_mps: too many columns or rows for fixed MPS names");
  }
  // Column-major entries.
  std::vector<std::vector<std::pair<std::size_t, double>>> by_column(columns_.size());
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const Row& r = rows_[i];
    for (std::size_t j = 0; j < r.columns.size(); ++j) {
      by_column[static_cast<std::size_t>(r.columns[j])].emplace_back(i, r.coefficients[j]);
    }
  }
  std::ostringstream out;
  out << "NAME          UAVRHC\nROWS\n N  OBJ\n";
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const Sense s = rows_[i].sense;
    out << ' '
        << (s == Sense::kLe   ? 'L'
            : s == Sense::kGe ? 'G'
                              : 'E')
        << "  " << row_name(i) << '\n';
  }
  out << "COLUMNS\n";
  bool in_integer = false;
  int marker = 0;
  for (std::size_t j = 0; j < columns_.size(); ++j) {
    const Column& c = columns_[j];
    if (c.integer != in_integer) {
      const std::string m = "M" + std::to_string(marker++);
      out << mps_line("", m, "'MARKER'", "", c.integer ? "'INTORG'" : "'INTEND'");
      in_integer = c.integer;
    }
    bool written = false;
    if (c.objective != 0.0) {
      out << mps_line("", col_name(j), "OBJ", mps_number(c.objective));
      written = true;
    }
    for (const auto& [i, a] : by_column[j]) {
      out << mps_line("", col_name(j), row_name(i), mps_number(a));
      written = true;
    }
    // A column in no row and not in the objective still has to be declared.
    if (!written) out << mps_line("", col_name(j), "OBJ", "0");
  }
  if (in_integer) out << mps_line("", "M" + std::to_string(marker), "'MARKER'", "", "'INTEND'");
  out << "RHS\n";
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    if (rows_[i].rhs != 0.0) out << mps_line("", "RHS", row_name(i), mps_number(rows_[i].rhs));
  }
  out << "BOUNDS\n";
  for (std::size_t j = 0; j < columns_.size(); ++j) {
    const Column& c = columns_[j];
    const std::string n = col_name(j);
    const bool lo_inf = std::isinf(c.lower);
    const bool hi_inf = std::isinf(c.upper);
    if (c.integer && c.lower == 0.0 && c.upper == 1.0) {
      out << mps_line("BV", "BND", n, "");
    } else if (lo_inf && hi_inf) {
      out << mps_line("FR", "BND", n, "");
    } else if (c.lower == c.upper) {
      out << mps_line("FX", "BND", n, mps_number(c.lower));
    } else {
      if (lo_inf) {
        out << mps_line("MI", "BND", n, "");
      } else {
        out << mps_line("LO", "BND", n, mps_number(c.lower));
      }
      if (!hi_inf) out << mps_line("UP", "BND", n, mps_number(c.upper));
    }
  }
  out << "ENDATA\n";
  return out.str();
}

}  // namespace uavrhc
