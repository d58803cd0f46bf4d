// `uavrhc sweep run DIR`: snakemake over the plan (local cores or Slurm), then collect.
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "app/names.h"
#include "app/sweep.h"
#include "world/error.h"
#include "world/file_io.h"
#include "world/internal/fd_io.h"

namespace fs = std::filesystem;

namespace uavrhc::app {
namespace {

// After a stop, how long Snakemake has to end its jobs (Slurm's default KillWait is 30 s)
// before its process group is killed.
constexpr auto kStopGrace = std::chrono::seconds(20);

// Blocks SIGINT, SIGTERM and SIGHUP for its lifetime: they are taken by sigtimedwait() while
// Snakemake runs, and act as before (remove_temporary_files_on_signal) afterwards.
class BlockedStopSignals {
 public:
  BlockedStopSignals() {
    sigemptyset(&set_);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set_, sig);
    sigprocmask(SIG_BLOCK, &set_, &old_);
  }
  ~BlockedStopSignals() { sigprocmask(SIG_SETMASK, &old_, nullptr); }
  BlockedStopSignals(const BlockedStopSignals&) = delete;
  BlockedStopSignals& operator=(const BlockedStopSignals&) = delete;
  const sigset_t& set() const { return set_; }

 private:
  sigset_t set_{}, old_{};
};

// `name` on PATH, or empty.
std::string on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/bin:/bin";
  std::size_t from = 0;
  while (from <= dirs.size()) {
    const std::size_t to = std::min(dirs.find(':', from), dirs.size());
    const std::string dir = dirs.substr(from, to - from);
    const std::string file = (dir.empty() ? std::string(".") : dir) + "/" + name;
    std::error_code ec;
    // Absolute: Snakemake is started in the sweep folder, where a relative PATH entry
    // would name another file.
    if (::access(file.c_str(), X_OK) == 0 && !fs::is_directory(file, ec)) {
      return fs::absolute(file).string();
    }
    from = to + 1;
  }
  return {};
}

// Snakemake as the leader of its own process group (a stop signal to this process's group does
// not reach it: this process passes it on), stdin from /dev/null, the stop signals at their
// defaults and unblocked (a shell's background job inherits SIGINT ignored, and Python then
// keeps it ignored), and SIGINT when this process dies (even by SIGKILL), so that it never
// runs on orphaned. It keeps `lock_fd` open, so the folder stays locked until it ends too.
// It starts in `workdir` (the sweep folder), so that no path of the user's reaches its command
// line, config or patterns. Forked, not posix_spawn'ed, for the parent-death signal (prctl);
// this process has no other thread here, and the child calls only async-signal-safe functions
// before exec.
pid_t spawn_snakemake(std::vector<std::string>& args, int lock_fd, const fs::path& workdir) {
  const std::string program = on_path("snakemake");
  if (program.empty())
    throw Error("snakemake: not found on PATH (Debian: apt-get install snakemake)");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int report[2];  // the child's exec error, if any
  if (::pipe2(report, O_CLOEXEC) != 0) {
    throw Error(fmt::format("snakemake: cannot create a pipe: {}", std::strerror(errno)));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(report[0]);
    ::close(report[1]);
    throw Error(fmt::format("snakemake: cannot start it: {}", std::strerror(err)));
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGINT);
    if (::getppid() != parent) ::_exit(127);  // the parent died before the line above
    ::fcntl(lock_fd, F_SETFD, 0);             // not close-on-exec
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) ::signal(sig, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (::chdir(workdir.c_str()) != 0) {
      const int err = -errno;  // negative: the folder, not the program
      internal::write_all(report[1], &err, sizeof err);
      ::_exit(127);
    }
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0 && null != 0) {
      ::dup2(null, 0);
      ::close(null);
    }
    ::execv(program.c_str(), argv.data());
    const int err = errno;
    internal::write_all(report[1], &err, sizeof err);
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // here too: a stop before the child's own call still finds the group
  ::close(report[1]);
  int err = 0;
  // A whole error number: the child could not start the program; end of file: it did.
  const bool refused = internal::read_exactly(report[0], &err, sizeof err);
  ::close(report[0]);
  if (refused) {
    internal::waitpid_retrying(pid, nullptr, 0);
    if (err < 0) {
      throw Error(fmt::format("snakemake: cannot start it in {}: {}", workdir.string(),
                              std::strerror(-err)));
    }
    throw Error(fmt::format("snakemake: cannot start {}: {}", program, std::strerror(err)));
  }
  return pid;
}

// Waits for Snakemake (`pid`, its group's leader). A stop signal to this process is passed on
// to Snakemake's group as SIGINT. Not SIGTERM: Snakemake 7.21's SIGTERM handler takes its
// scheduler's lock, which the interrupted main thread may hold, and then waits forever
// (measured: 9 of 40 SIGTERMs at random moments of a 400-job workflow; none of 60 SIGINTs);
// SIGINT raises KeyboardInterrupt, which releases the lock on its way out and cancels the
// jobs. A second signal, or kStopGrace without an end, kills the group. Returns the exit
// status and sets `stopped_by` to the first stop signal (0: none).
int wait_for_snakemake(pid_t pid, const sigset_t& stops, int& stopped_by) {
  stopped_by = 0;
  auto deadline = std::chrono::steady_clock::time_point::max();
  while (true) {
    // Ended, but not reaped: its pid, and so its group's id, stays taken until waitpid().
    siginfo_t info{};
    if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
        info.si_pid == pid) {
      break;
    }
    const timespec tick{0, 100'000'000};
    const int sig = ::sigtimedwait(&stops, nullptr, &tick);
    if (sig > 0) {
      if (stopped_by == 0) {
        stopped_by = sig;
        ::kill(-pid, SIGINT);
        deadline = std::chrono::steady_clock::now() + kStopGrace;
      } else {
        ::kill(-pid, SIGKILL);
      }
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      deadline = std::chrono::steady_clock::time_point::max();
    }
  }
  // Stopped: nothing of the sweep outlives it (what is left of Snakemake's group goes too).
  if (stopped_by != 0) ::kill(-pid, SIGKILL);
  int status = 0;
  internal::waitpid_retrying(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

int sweep_run(const fs::path& dir, int cores, const std::optional<std::string>& slurm, int jobs,
              const fs::path& snakefile, bool no_render, bool quiet) {
  std::error_code ec;  // error_code forms: a name past NAME_MAX is not found, not an exception
  if (!fs::exists(dir / "runs.json", ec)) {
    throw Error(fmt::format("{}: not found (run `uavrhc sweep plan SPEC --out {}` first)",
                            (dir / "runs.json").string(), dir.string()));
  }
  if (!fs::exists(snakefile, ec)) {
    throw Error(fmt::format("--snakefile: {} not found", snakefile.string()));
  }
  const fs::path abs = fs::absolute(dir).lexically_normal();
  // Before Snakemake starts: a name its job scripts cannot carry is refused, not mangled.
  require_workflow_path(abs, "sweep run: DIR", slurm.has_value());
  require_workflow_path(fs::absolute(snakefile), "--snakefile", slurm.has_value());
  // One sweep run owns the folder. The kernel drops this lock however the run ends, so
  // Snakemake's own lock (left behind by a SIGKILL) is not needed: --nolock. A run's outcome
  // is written whole or not at all (run_one.sh), so one that exists is done, even where
  // Snakemake was stopped before it marked it so: --ignore-incomplete, not
  // --rerun-incomplete (which would run it again).
  const FolderLock lock(abs);
  // No --directory and no --config: Snakemake starts in DIR (spawn_snakemake), and the
  // workflow's paths are relative to it (workflows/sweep.smk).
  std::vector<std::string> args = {
      "snakemake",    "--snakefile",         fs::absolute(snakefile).string(),
      "--cores",      std::to_string(cores), "--ignore-incomplete",
      "--keep-going", "--nocolor",           "--nolock"};
  if (slurm) {
    fs::create_directories(abs / "logs", ec);
    if (ec)
      throw Error(fmt::format("{}: cannot create it: {}", (abs / "logs").string(), ec.message()));
    // Snakemake 7.21's generic cluster mode (its --slurm executor needs Slurm's accounting).
    // The log path is relative: sbatch runs in DIR, and the command is shell text that
    // Snakemake formats ({...}), where DIR's name has no place.
    args.insert(
        args.end(),
        {"--cluster",
         fmt::format("sbatch --parsable --cpus-per-task=1 --job-name=uavrhc-sweep "
                     "--output=logs/slurm-%j.out {}",
                     *slurm),
         "--cluster-cancel", "scancel", "--jobs", std::to_string(jobs), "--latency-wait", "30"});
  }
  if (quiet) args.push_back("--quiet");
  int rc = 0, stopped_by = 0;
  {
    const BlockedStopSignals blocked;
    const pid_t pid = spawn_snakemake(args, lock.descriptor(), abs);
    rc = wait_for_snakemake(pid, blocked.set(), stopped_by);
  }
  if (stopped_by != 0) {
    // Stopped (a cluster's time limit, kill, Ctrl-C): no collect, so the process ends at once.
    std::cerr << fmt::format(
        "uavrhc: sweep stopped by {}; the finished runs keep their outcome: `uavrhc sweep run "
        "{}` runs the rest, `uavrhc sweep collect {}` collects what is done\n",
        stopped_by == SIGINT    ? "SIGINT"
        : stopped_by == SIGTERM ? "SIGTERM"
                                : "SIGHUP",
        dir.string(), dir.string());
    return 128 + stopped_by;
  }
  if (rc != 0) {
    std::cerr << fmt::format("uavrhc: snakemake exited with {}; collecting what is done\n", rc);
  }
  const int collected = sweep_collect(dir, no_render, quiet);
  return rc != 0 ? 1 : collected;
}

}  // namespace uavrhc::app
