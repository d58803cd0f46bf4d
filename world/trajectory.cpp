#include "world/trajectory.h"

#include <fmt/format.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "world/error.h"
#include "world/file_io.h"
#include "world/parabola.h"

namespace uavrhc {
namespace {

constexpr const char* kHeader = "k,t,x,y,z,vx,vy,vz,ax,ay,az";
constexpr int kColumns = 11;
// Ranges of the columns (README, Output files): beyond them FCL's and the MILP's arithmetic
// lose the precision a verdict needs.
constexpr double kMaxTime = 1e7;          // s
constexpr double kMaxPosition = 1e6;      // m
constexpr double kMaxVelocity = 1e4;      // m/s
constexpr double kMaxAcceleration = 1e5;  // m/s^2

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::string trim(std::string s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

}  // namespace

Eigen::Vector3d Trajectory::position_at(int k, double tau) const {
  const TrajectorySample& s = samples.at(static_cast<std::size_t>(k));
  return parabola_position(s.position, s.velocity, s.acceleration, tau);
}

int Trajectory::first_dynamics_violation(double tol, double* max_error) const {
  double worst = 0.0;
  int first = -1;
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    const TrajectorySample& s = samples[i];
    const TrajectorySample& n = samples[i + 1];
    const Eigen::Vector3d p = parabola_position(s.position, s.velocity, s.acceleration, dt);
    const Eigen::Vector3d v = parabola_velocity(s.velocity, s.acceleration, dt);
    const double err =
        std::max((p - n.position).cwiseAbs().maxCoeff(), (v - n.velocity).cwiseAbs().maxCoeff());
    worst = std::max(worst, err);
    if (err > tol && first < 0) first = static_cast<int>(i + 1);
  }
  if (max_error != nullptr) *max_error = worst;
  return first;
}

void write_trajectory_csv(const std::filesystem::path& file, const Trajectory& trajectory) {
  std::string out = std::string(kHeader) + "\n";
  for (const TrajectorySample& s : trajectory.samples) {
    // {:.17g} round-trips a double exactly; -0 is printed as 0 for readable files.
    auto num = [](double x) { return fmt::format("{:.17g}", x == 0.0 ? 0.0 : x); };
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", s.k, num(s.t), num(s.position.x()),
                       num(s.position.y()), num(s.position.z()), num(s.velocity.x()),
                       num(s.velocity.y()), num(s.velocity.z()), num(s.acceleration.x()),
                       num(s.acceleration.y()), num(s.acceleration.z()));
  }
  write_file_atomically(file, out);
}

namespace {

// One row's eleven numbers, each finite and in its column's range; k must be `expected_k`.
TrajectorySample parse_row(const std::string& line, int line_no, int expected_k,
                           const std::string& name) {
  const auto fields = split_csv(trim(line));
  if (static_cast<int>(fields.size()) != kColumns) {
    throw Error(fmt::format("{}: line {}: expected {} comma-separated columns ({}), got {}", name,
                            line_no, kColumns, kHeader, fields.size()));
  }
  double values[kColumns];
  for (int c = 0; c < kColumns; ++c) {
    const std::string f = trim(fields[static_cast<std::size_t>(c)]);
    std::size_t used = 0;
    bool ok = !f.empty();
    if (ok) {
      try {
        values[c] = std::stod(f, &used);
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok || used != f.size() || !std::isfinite(values[c])) {
      throw Error(fmt::format("{}: line {}: column '{}': expected a finite number, got '{}'", name,
                              line_no, split_csv(kHeader)[static_cast<std::size_t>(c)], f));
    }
  }
  if (values[0] != expected_k) {
    throw Error(
        fmt::format("{}: line {}: column 'k': expected {} (rows are consecutive steps "
                    "from 0), got {}",
                    name, line_no, expected_k, fields[0]));
  }
  for (int c = 1; c < kColumns; ++c) {
    const double limit = c == 1   ? kMaxTime
                         : c <= 4 ? kMaxPosition
                         : c <= 7 ? kMaxVelocity
                                  : kMaxAcceleration;
    if (!(std::abs(values[c]) <= limit)) {
      throw Error(
          fmt::format("{}: line {}: column '{}': expected a number in [{:g}, {:g}], "
                      "got {}",
                      name, line_no, split_csv(kHeader)[static_cast<std::size_t>(c)], -limit, limit,
                      trim(fields[static_cast<std::size_t>(c)])));
    }
  }
  TrajectorySample s;
  s.k = expected_k;
  s.t = values[1];
  s.position = {values[2], values[3], values[4]};
  s.velocity = {values[5], values[6], values[7]};
  s.acceleration = {values[8], values[9], values[10]};
  return s;
}

// Sets dt from the first two rows and checks that every row follows it.
void check_uniform_time(Trajectory* trajectory, const std::string& name) {
  const auto& samples = trajectory->samples;
  if (samples.size() < 2) return;
  trajectory->dt = samples[1].t - samples[0].t;
  if (!(trajectory->dt >= 1e-6)) {
    throw Error(
        fmt::format("{}: line 3: column 't': expected t to increase by at least 1e-6 s "
                    "per row (dt), got dt = {}",
                    name, trajectory->dt));
  }
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const double expected = samples[0].t + static_cast<double>(i) * trajectory->dt;
    if (std::abs(samples[i].t - expected) > 1e-6 * std::max(1.0, std::abs(expected))) {
      throw Error(
          fmt::format("{}: line {}: column 't': expected {} (uniform steps of dt = {}), "
                      "got {}",
                      name, i + 2, expected, trajectory->dt, samples[i].t));
    }
  }
}

// Checks that each row follows from the one before by the double-integrator dynamics.
void check_dynamics(const Trajectory& trajectory, double dynamics_tol, const std::string& name) {
  double max_error = 0.0;
  const int bad = trajectory.first_dynamics_violation(dynamics_tol, &max_error);
  if (bad < 0) return;
  const auto& s = trajectory.samples[static_cast<std::size_t>(bad)];
  const auto& p = trajectory.samples[static_cast<std::size_t>(bad - 1)];
  const Eigen::Vector3d pe =
      parabola_position(p.position, p.velocity, p.acceleration, trajectory.dt);
  throw Error(fmt::format(
      "{}: line {} (k = {}): the state does not follow from the previous row by the "
      "double-integrator dynamics (p' = p + v dt + a dt^2/2, v' = v + a dt): expected position "
      "({:.6g}, {:.6g}, {:.6g}), got ({:.6g}, {:.6g}, {:.6g}); tolerance {}",
      name, bad + 2, s.k, pe.x(), pe.y(), pe.z(), s.position.x(), s.position.y(), s.position.z(),
      dynamics_tol));
}

std::string too_large(const std::string& name, std::uintmax_t bytes) {
  return fmt::format(
      "{}: {} bytes: expected a trajectory file of at most {} bytes ({} rows of at most {} "
      "bytes)",
      name, bytes, kMaxTrajectoryBytes, kMaxTrajectoryRows,
      kMaxTrajectoryBytes / kMaxTrajectoryRows);
}

}  // namespace

Trajectory read_trajectory_csv(const std::filesystem::path& file, double dynamics_tol) {
  // The size before the file is read (a 10^7-row file took 2.8 GB and a minute).
  std::error_code ec;
  if (std::filesystem::is_regular_file(file, ec)) {
    const std::uintmax_t bytes = std::filesystem::file_size(file, ec);
    if (!ec && bytes > kMaxTrajectoryBytes) throw Error(too_large(file.string(), bytes));
  }
  return parse_trajectory_csv(read_file(file), file.string(), dynamics_tol);
}

Trajectory parse_trajectory_csv(std::string text, const std::string& name, double dynamics_tol) {
  if (text.size() > kMaxTrajectoryBytes) throw Error(too_large(name, text.size()));
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // a UTF-8 byte order mark
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  if (!std::getline(in, line)) {
    throw Error(fmt::format("{}: empty file, expected the header {}", name, kHeader));
  }
  ++line_no;
  if (trim(line) != kHeader) {
    throw Error(
        fmt::format("{}: line 1: expected the header '{}', got '{}'", name, kHeader, trim(line)));
  }
  Trajectory trajectory;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const int k = static_cast<int>(trajectory.samples.size());
    if (k >= kMaxTrajectoryRows) {
      throw Error(fmt::format("{}: line {}: expected at most {} rows (states k = 0 .. {})", name,
                              line_no, kMaxTrajectoryRows, kMaxTrajectoryRows - 1));
    }
    trajectory.samples.push_back(parse_row(line, line_no, k, name));
  }
  if (trajectory.samples.empty()) {
    throw Error(fmt::format("{}: no rows after the header: expected at least one state", name));
  }
  check_uniform_time(&trajectory, name);
  check_dynamics(trajectory, dynamics_tol, name);
  return trajectory;
}

}  // namespace uavrhc
