#include "planner/internal/cbc_worker_solver.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <limits>

#include "planner/internal/cbc_solver.h"
#include "planner/internal/milp_wire.h"
#include "world/internal/fd_io.h"
#include "world/internal/helper_process.h"

namespace uavrhc::internal {

namespace {

constexpr std::uint64_t kMaxFrameBytes = std::uint64_t{1} << 34;  // 16 GiB: garbage beyond

std::string errno_text(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

// A pipe end above the standard descriptors (so that the child's dup2 onto 0 and 3 cannot
// clobber one with the other), close-on-exec.
int high_fd(int fd) {
  const int moved = ::fcntl(fd, F_DUPFD_CLOEXEC, 10);
  ::close(fd);
  return moved;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

MilpSolution failure(std::string message, std::chrono::steady_clock::time_point start) {
  MilpSolution s;
  s.status = SolveStatus::kError;
  s.message = std::move(message);
  s.solve_s = seconds_since(start);
  return s;
}

}  // namespace

CbcWorkerSolver::CbcWorkerSolver(std::string worker_path) : path_(std::move(worker_path)) {}

CbcWorkerSolver::~CbcWorkerSolver() {
  stop_worker(true);
  reap_stopped(true);
}

void CbcWorkerSolver::prepare() {
  reap_stopped(false);
  if (pid_.load() == 0) start_worker();  // a failure is the next solve's to report
}

std::string CbcWorkerSolver::describe() const { return "cbc (worker " + path_ + ")"; }

std::string CbcWorkerSolver::start_worker() {
  if (path_.empty()) {
    return "no solver worker executable found (set UAVRHC_SOLVER_WORKER to the path of "
           "uavrhc-solver-worker)";
  }
  int request[2], reply[2];
  if (::pipe2(request, O_CLOEXEC) != 0) return errno_text("solver: cannot create a pipe");
  if (::pipe2(reply, O_CLOEXEC) != 0) {
    ::close(request[0]);
    ::close(request[1]);
    return errno_text("solver: cannot create a pipe");
  }
  for (int* fd : {&request[0], &request[1], &reply[0], &reply[1]}) *fd = high_fd(*fd);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, request[0], 0);  // dup2 clears close-on-exec
  posix_spawn_file_actions_adddup2(&actions, reply[1], 3);
  char* argv[] = {const_cast<char*>(path_.c_str()), nullptr};
  pid_t pid = 0;
  const int rc = spawn_helper(&pid, path_, &actions, argv);
  posix_spawn_file_actions_destroy(&actions);
  ::close(request[0]);
  ::close(reply[1]);
  if (rc != 0) {
    ::close(request[1]);
    ::close(reply[0]);
    return "solver: cannot start the worker " + path_ + ": " + std::strerror(rc);
  }
  pid_.store(static_cast<int>(pid));
  // Non-blocking: a model's hand-over must not outlast its deadline.
  ::fcntl(request[1], F_SETFL, ::fcntl(request[1], F_GETFL) | O_NONBLOCK);
  to_worker_ = request[1];
  from_worker_ = reply[0];
  greeted_ = false;
  pending_.clear();
  ++started_;
  return {};
}

void CbcWorkerSolver::stop_worker(bool wait) {
  const pid_t pid = pid_.load();
  if (to_worker_ >= 0) ::close(to_worker_);
  if (from_worker_ >= 0) ::close(from_worker_);
  to_worker_ = from_worker_ = -1;
  if (pid > 0) {
    ::kill(pid, SIGKILL);
    stopped_.push_back(pid);
  }
  pid_.store(0);
  reap_stopped(wait);
}

void CbcWorkerSolver::reap_stopped(bool wait) {
  std::vector<int> left;
  for (const int pid : stopped_) {
    int status = 0;
    if (waitpid_retrying(pid, &status, wait ? 0 : WNOHANG) == 0)
      left.push_back(pid);  // still going down: next time
  }
  stopped_ = std::move(left);
}

std::string CbcWorkerSolver::reap_after_failure() {
  const pid_t pid = pid_.load();
  ::close(to_worker_);
  ::close(from_worker_);
  to_worker_ = from_worker_ = -1;
  pid_.store(0);
  int status = 0;
  waitpid_retrying(pid, &status, 0);
  const std::string who = "the solver worker " + path_ + " (pid " + std::to_string(pid) + ") ";
  if (WIFSIGNALED(status)) {
    return who + "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ") during a solve";
  }
  if (WIFEXITED(status)) {
    return who + "exited with status " + std::to_string(WEXITSTATUS(status)) + " during a solve";
  }
  return who + "ended during a solve";
}

CbcWorkerSolver::Read CbcWorkerSolver::read_frame(Frame& frame, Clock::time_point deadline) {
  constexpr std::size_t kHeader = 1 + sizeof(std::uint64_t);
  char buffer[1 << 16];
  for (;;) {
    if (pending_.size() >= kHeader) {
      std::uint64_t length = 0;
      std::memcpy(&length, pending_.data() + 1, sizeof length);
      if (length > kMaxFrameBytes) return Read::kClosed;  // garbage: treat as a dead worker
      if (pending_.size() - kHeader >= length) {
        frame.kind = static_cast<unsigned char>(pending_[0]);
        frame.bytes = pending_.substr(kHeader, static_cast<std::size_t>(length));
        pending_.erase(0, kHeader + static_cast<std::size_t>(length));
        return Read::kFrame;
      }
    }
    std::size_t n = 0;
    const ReadSome got = read_some_by(from_worker_, buffer, sizeof buffer, n, deadline);
    if (got == ReadSome::kDeadline) return Read::kDeadline;
    if (got != ReadSome::kData) return Read::kClosed;
    pending_.append(buffer, n);
  }
}

MilpSolution CbcWorkerSolver::solve(const MilpModel& model, const SolveOptions& given) {
  const auto start = Clock::now();
  const SolveOptions options = cbc_request(given);  // the limit left, the hints as arguments
  if (!(options.time_limit_s > 0.0)) {
    MilpSolution none;
    none.status = SolveStatus::kNoSolutionTimeLimit;
    return none;
  }
  // CBC stops itself at the limit; the kill is for where it does not (root LP, root cuts).
  const double hard_s = std::min(options.time_limit_s * 1.05 + 0.025, 1e9);
  const auto deadline =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(hard_s));
  reap_stopped(false);
  if (pid_.load() == 0) {
    const std::string failed = start_worker();
    if (!failed.empty()) return failure(failed, start);
  }
  std::string request = encode_request(model, options);
  const std::uint64_t length = request.size();
  std::string framed(reinterpret_cast<const char*>(&length), sizeof length);
  framed += request;
  const Wrote wrote = write_all_by(to_worker_, framed, deadline);
  if (wrote == Wrote::kBroken) return failure(reap_after_failure(), start);

  std::vector<double> best;
  double best_objective = std::numeric_limits<double>::infinity();
  long nodes = 0;
  Frame frame;
  for (;;) {
    const Read got = wrote == Wrote::kDeadline ? Read::kDeadline : read_frame(frame, deadline);
    if (got == Read::kDeadline) {
      stop_worker(false);  // the next solve starts a fresh worker
      MilpSolution stopped;
      stopped.status =
          best.empty() ? SolveStatus::kNoSolutionTimeLimit : SolveStatus::kFeasibleTimeLimit;
      stopped.values = std::move(best);
      stopped.objective = stopped.values.empty() ? 0.0 : model.objective_value(stopped.values);
      stopped.nodes = nodes;
      stopped.solve_s = seconds_since(start);
      stopped.cpu_s = stopped.solve_s;  // the killed worker's CPU time is not known
      return stopped;
    }
    if (got == Read::kClosed) return failure(reap_after_failure(), start);
    try {
      if (!greeted_) {
        if (frame.kind != static_cast<unsigned char>(FrameKind::kHello)) {
          throw WireError("solver wire: the worker did not greet");
        }
        decode_hello(frame.bytes);
        greeted_ = true;
        continue;
      }
      if (frame.kind == static_cast<unsigned char>(FrameKind::kIncumbent)) {
        std::vector<double> values;
        double objective = 0.0;
        decode_incumbent(frame.bytes, values, objective, nodes);
        if (values.size() == static_cast<std::size_t>(model.num_columns()) &&
            objective < best_objective) {
          best = std::move(values);
          best_objective = objective;
        }
        continue;
      }
      if (frame.kind != static_cast<unsigned char>(FrameKind::kResult)) {
        throw WireError("solver wire: a frame of unknown kind");
      }
      MilpSolution result = decode_solution(frame.bytes);
      result.solve_s = seconds_since(start);  // the whole call, hand-over included
      return result;
    } catch (const WireError& e) {
      stop_worker(true);
      return failure(std::string(e.what()) + " (worker " + path_ + ")", start);
    }
  }
}

}  // namespace uavrhc::internal
