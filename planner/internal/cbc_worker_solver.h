#pragma once

#include <atomic>
#include <chrono>
#include <string>
#include <vector>

#include "planner/milp_solver.h"

namespace uavrhc::internal {

/// MilpSolver over a persistent worker process (planner/internal/solver_worker_main.cpp):
/// started with posix_spawn on the first solve (pipes close-on-exec, no fork of this process),
/// each model sent over a pipe, incumbents streamed back as CBC finds them. At the deadline
/// (the limit + 5 % + 25 ms, for CBC's own stop at the limit to come first) the worker is
/// killed and the best incumbent it streamed is returned; the next solve starts a new one. A
/// worker that dies otherwise is kError. One worker per object: objects share nothing.
class CbcWorkerSolver : public MilpSolver {
 public:
  explicit CbcWorkerSolver(std::string worker_path);
  ~CbcWorkerSolver() override;

  MilpSolution solve(const MilpModel& model, const SolveOptions& options) override;
  void prepare() override;
  std::string describe() const override;

  /// Test hook: the pid of the running worker (0 when none), safe to read from any thread.
  int worker_pid() const { return pid_.load(); }
  /// Test hook: workers started so far.
  int workers_started() const { return started_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Frame {
    unsigned char kind = 0;
    std::string bytes;
  };
  enum class Read { kFrame, kDeadline, kClosed };

  std::string start_worker();  // empty, or what failed
  Read read_frame(Frame& frame, Clock::time_point deadline);
  /// SIGKILL; reaped now (`wait`) or later, so that the process teardown (CBC's memory) does
  /// not delay a return at the deadline.
  void stop_worker(bool wait);
  void reap_stopped(bool wait);
  std::string reap_after_failure();  // "killed by signal 9" etc.

  std::string path_;
  std::atomic<int> pid_{0};
  int to_worker_ = -1;
  int from_worker_ = -1;
  bool greeted_ = false;
  int started_ = 0;
  std::string pending_;       // bytes read past the last frame
  std::vector<int> stopped_;  // killed, not yet reaped
};

}  // namespace uavrhc::internal
