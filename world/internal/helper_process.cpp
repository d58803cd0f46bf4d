#include "world/internal/helper_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "world/internal/fd_io.h"

extern char** environ;

namespace uavrhc::internal {
namespace {

bool executable(const std::string& path) {
  return !path.empty() && ::access(path.c_str(), X_OK) == 0;
}

std::string errno_text(const char* what, int error) {
  return std::string(what) + ": " + std::strerror(error);
}

std::string limit_text(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", seconds);
  return text;
}

}  // namespace

std::string find_helper(const std::string& name, const char* env_var,
                        const std::string& installed_path, const std::string& build_path) {
  if (const char* env = std::getenv(env_var); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::string beside =
        (self.parent_path().parent_path() / "libexec/uavrhc" / name).string();
    if (executable(beside)) return beside;
  }
  if (executable(installed_path)) return installed_path;
  if (executable(build_path)) return build_path;
  return {};
}

int spawn_helper(pid_t* pid, const std::string& path, const posix_spawn_file_actions_t* actions,
                 char* const argv[]) {
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  const int rc = ::posix_spawn(pid, path.c_str(), actions, &attr, argv, environ);
  posix_spawnattr_destroy(&attr);
  return rc;
}

HelperRun run_helper(const std::string& path, const std::vector<std::string>& args,
                     double timeout_s, std::uint64_t max_output) {
  HelperRun run;
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) {
    run.failure = errno_text("cannot create a pipe", errno);
    return run;
  }
  // Above the standard descriptors, so that the child's dup2 onto 3 cannot clobber its source.
  for (int& fd : pipe_fds) {
    const int moved = ::fcntl(fd, F_DUPFD_CLOEXEC, 10);
    ::close(fd);
    fd = moved;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 3);  // dup2 clears close-on-exec
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(path.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = spawn_helper(&pid, path, &actions, argv.data());
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  if (rc != 0) {
    ::close(pipe_fds[0]);
    run.failure = errno_text(("cannot start " + path).c_str(), rc);
    return run;
  }

  using Clock = std::chrono::steady_clock;
  const double limit_s = std::min(std::max(timeout_s, 0.0), 1e6);
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(limit_s));
  char buffer[1 << 16];
  for (;;) {
    std::size_t n = 0;
    const ReadSome got = read_some_by(pipe_fds[0], buffer, sizeof buffer, n, deadline);
    if (got == ReadSome::kDeadline) {
      run.timed_out = true;
      break;
    }
    if (got == ReadSome::kPollError) {
      run.failure = errno_text("cannot wait for the helper's output", errno);
      break;
    }
    if (got == ReadSome::kEnd) break;  // end of output (or a broken pipe: the exit status says)
    if (run.output.size() + n > max_output) {
      run.output_cut = true;
      break;
    }
    run.output.append(buffer, n);
  }
  ::close(pipe_fds[0]);
  if (run.timed_out || run.output_cut || !run.failure.empty()) ::kill(pid, SIGKILL);
  int status = 0;
  waitpid_retrying(pid, &status, 0);
  if (!run.failure.empty()) return run;
  if (run.timed_out) {
    run.failure = "ran past its " + limit_text(limit_s) + " s limit (killed)";
  } else if (run.output_cut) {
    run.failure = "wrote more than " + std::to_string(max_output) + " bytes (killed)";
  } else if (WIFSIGNALED(status)) {
    run.failure = "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
                  strsignal(WTERMSIG(status)) + ")";
  } else if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
    run.failure = "exited with status " + std::to_string(WEXITSTATUS(status));
  }
  return run;
}

}  // namespace uavrhc::internal
