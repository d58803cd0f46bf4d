#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace uavrhc {

/// One sample of a trajectory: the state at step k and the acceleration applied from k to k+1
/// (zero on the last sample).
struct TrajectorySample {
  int k = 0;
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
};

/// A piecewise constant-acceleration trajectory sampled every `dt`: between samples k and k+1
/// the motion is p(t) = p_k + v_k t + a_k t^2 / 2.
struct Trajectory {
  double dt = 1.0;
  std::vector<TrajectorySample> samples;

  bool empty() const { return samples.empty(); }
  int steps() const { return samples.empty() ? 0 : static_cast<int>(samples.size()) - 1; }
  /// Position at time `tau` in [0, dt] after sample k (the exact parabola).
  Eigen::Vector3d position_at(int k, double tau) const;
  /// Largest deviation from the double-integrator dynamics between consecutive samples
  /// (infinity norm over position and velocity), and the first row index where it exceeds
  /// `tol` (or -1).
  int first_dynamics_violation(double tol, double* max_error = nullptr) const;
};

/// Writes `k,t,x,y,z,vx,vy,vz,ax,ay,az` with full precision, atomically (temporary file, then
/// rename). @throws Error when the file cannot be written.
void write_trajectory_csv(const std::filesystem::path& file, const Trajectory& trajectory);

/// Rows a trajectory file may hold: ten times the longest run the planner flies
/// (`planner.max_steps` <= 10,000), so that verification answers in seconds.
inline constexpr int kMaxTrajectoryRows = 100000;
/// Bytes a trajectory file may hold (checked before it is read): kMaxTrajectoryRows rows of up
/// to 671 bytes (eleven numbers at 17 significant digits take at most 265).
inline constexpr std::uintmax_t kMaxTrajectoryBytes = 64ull << 20;

/// Reads a trajectory CSV in the format above; `dt` is taken from the t column. A UTF-8 byte
/// order mark is skipped. Ranges: |t| <= 1e7 s, positions within +-1e6 m, velocities
/// +-1e4 m/s, accelerations +-1e5 m/s^2, dt >= 1e-6 s; at most kMaxTrajectoryRows rows and
/// kMaxTrajectoryBytes bytes.
/// @throws Error naming the file, the row and what was expected: wrong header, malformed or
///         out-of-range number, non-uniform t, too many rows or bytes, or dynamics that do not
///         hold between two rows (tolerance `dynamics_tol`, infinity norm); a FIFO or device
///         instead of a file.
Trajectory read_trajectory_csv(const std::filesystem::path& file, double dynamics_tol = 1e-4);

/// The same from text in memory; `name` labels the messages.
Trajectory parse_trajectory_csv(std::string text, const std::string& name,
                                double dynamics_tol = 1e-4);

}  // namespace uavrhc
