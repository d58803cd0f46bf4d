// Running a program from a test: its exit status, standard output and standard error. The end-
// to-end tests (cli, boxes, hardening, sweep) use it to run the real uavrhc program.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <string>

#include "world/file_io.h"

namespace uavrhc::test {

struct ShellResult {
  int status = -1;  ///< the exit status; -1 when killed by a signal
  std::string out;  ///< standard output
  std::string err;  ///< standard error
};

/// A folder of this process's own under the temp directory, emptied when made (ctest runs the
/// cases of one binary in parallel processes, so the pid keeps them apart).
inline std::filesystem::path make_scratch(const std::string& prefix) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// `text` as one word of a /bin/sh command (single quotes; a quote inside as '\'').
inline std::string quoted(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// Runs `command` through /bin/sh; its standard error is kept in `dir`/stderr.txt.
inline ShellResult shell(const std::string& command, const std::filesystem::path& dir) {
  const std::filesystem::path err_file = dir / "stderr.txt";
  ShellResult r;
  FILE* pipe = popen((command + " 2>" + err_file.string()).c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  std::size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) r.out.append(buffer, n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.err = read_file(err_file);
  return r;
}

}  // namespace uavrhc::test
