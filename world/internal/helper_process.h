// Internal (not installed): the project's helper executables (not user commands), found and run.
// The solver worker (planner/internal/cbc_worker_solver.cpp) and the mesh reader
// (world/internal/mesh_reader_main.cpp) live in <build>/libexec/uavrhc/ and, installed, in
// <prefix>/libexec/uavrhc/.
#pragma once

#include <spawn.h>
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace uavrhc::internal {

/// Where the helper `name` is: the environment variable `env_var` when set, else
/// `<program dir>/../libexec/uavrhc/<name>` (a relocated install), else `installed_path`, else
/// `build_path`; empty when none of them is executable.
std::string find_helper(const std::string& name, const char* env_var,
                        const std::string& installed_path, const std::string& build_path);

/// posix_spawn with an empty signal mask and SIGPIPE's default action (this process may block
/// it: the solver blocks it around writes), so that the helper starts as from a shell.
/// @returns posix_spawn's error number (0: started, `*pid` set)
int spawn_helper(pid_t* pid, const std::string& path, const posix_spawn_file_actions_t* actions,
                 char* const argv[]);

/// What one run of a helper gave.
struct HelperRun {
  std::string failure;      ///< non-empty: the helper could not run to its end (why, in words)
  std::string output;       ///< everything it wrote to its fd 3
  bool output_cut = false;  ///< it wrote more than the limit (the rest was not read)
  bool timed_out = false;   ///< it ran past the time limit
};

/// Runs `path args...` to its end: stdin /dev/null, stdout and stderr this process's, fd 3 a
/// pipe read whole (at most `max_output` bytes). Started with posix_spawn (no fork of this
/// process, whose other threads may hold locks). A helper still running after `timeout_s` is
/// killed; one that is killed by a signal or exits non-zero is a failure ("killed by signal 11
/// (Segmentation fault)", "exited with status 1", "ran past its 60 s limit").
HelperRun run_helper(const std::string& path, const std::vector<std::string>& args,
                     double timeout_s, std::uint64_t max_output);

}  // namespace uavrhc::internal
