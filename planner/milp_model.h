#pragma once

#include <limits>
#include <string>
#include <vector>

namespace uavrhc {

/// A solver-neutral mixed-integer linear program: minimise c'x subject to single-sided or
/// equality rows and column bounds, some columns integer. The horizon problem builds one, the
/// CBC seam solves it, write_lp()/write_mps() export it for other solvers.
class MilpModel {
 public:
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  enum class Sense { kLe, kGe, kEq };

  struct Column {
    std::string name;
    double lower = 0.0;
    double upper = kInf;
    double objective = 0.0;
    bool integer = false;
  };

  struct Row {
    std::string name;
    std::vector<int> columns;
    std::vector<double> coefficients;
    Sense sense = Sense::kLe;
    double rhs = 0.0;
  };

  /// Adds a column and returns its index. Names must be unique (MIP starts match them).
  int add_column(std::string name, double lower, double upper, double objective = 0.0,
                 bool integer = false);
  /// Adds a binary column (integer, bounds [0, 1]).
  int add_binary(std::string name, double objective = 0.0);
  /// Adds a row sum_j coefficients[j] * x[columns[j]] (sense) rhs; returns its index.
  int add_row(std::string name, std::vector<int> columns, std::vector<double> coefficients,
              Sense sense, double rhs);

  const std::vector<Column>& columns() const { return columns_; }
  const std::vector<Row>& rows() const { return rows_; }
  int num_columns() const { return static_cast<int>(columns_.size()); }
  int num_rows() const { return static_cast<int>(rows_.size()); }
  int num_integer() const;
  long num_nonzeros() const;
  Column& column(int j) { return columns_.at(static_cast<std::size_t>(j)); }

  /// Objective value of a full assignment.
  double objective_value(const std::vector<double>& x) const;
  /// Largest violation of any row or bound by `x` (0 when feasible); integrality not included.
  double max_violation(const std::vector<double>& x) const;

  /// CPLEX LP text (full precision, lines wrapped), readable by `glpsol --lp`.
  std::string write_lp() const;
  /// Fixed-format MPS text readable by `glpsol --mps`. Fixed MPS allows 8-character names, so
  /// columns are written C1..Cn and rows R1..Rm (in model order; the LP file keeps the real
  /// names) and numbers with at most 12 characters.
  std::string write_mps() const;

 private:
  std::vector<Column> columns_;
  std::vector<Row> rows_;
};

}  // namespace uavrhc
