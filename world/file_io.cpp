#include "world/file_io.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "world/error.h"

namespace uavrhc {
namespace {

// The temporary file of the write in progress, for the signal handler (async-signal-safe:
// a fixed buffer, read only while `g_temp_active` is set).
char g_temp_path[4096];
volatile sig_atomic_t g_temp_active = 0;

void on_fatal_signal(int sig) {
  if (g_temp_active != 0) ::unlink(g_temp_path);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

}  // namespace

void remove_temporary_files_on_signal() {
  struct sigaction action {};
  action.sa_handler = on_fatal_signal;
  sigemptyset(&action.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &action, nullptr);
}

FolderLock::FolderLock(const std::filesystem::path& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) {
    throw Error(
        fmt::format("{}: cannot create the output folder: {}", folder.string(), ec.message()));
  }
  const std::string lock = (folder / ".uavrhc.lock").string();
  // O_NOFOLLOW: a symbolic link at the lock's name (dangling or not) is refused, not followed,
  // so the lock never creates or takes a file elsewhere.
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0) {
    const int err = errno;
    throw Error(fmt::format("{}: cannot create the lock file: {}", lock,
                            err == ELOOP ? std::string("it is a symbolic link (remove it)")
                                         : std::string(std::strerror(err))));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw Error(
        fmt::format("{}: another uavrhc run is writing into this output folder; wait for "
                    "it or use another folder",
                    folder.string()));
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

void write_file_atomically(const std::filesystem::path& file, std::string_view contents) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (file.has_parent_path()) {
    fs::create_directories(file.parent_path(), ec);
    if (ec) {
      throw Error(fmt::format("{}: cannot create folder {}: {}", file.string(),
                              file.parent_path().string(), ec.message()));
    }
  }
  // The temporary name carries the process id so that two processes never share one.
  fs::path temp = file;
  temp += fmt::format(".tmp{}", static_cast<long>(::getpid()));
  const std::string temp_text = temp.string();
  const bool track = temp_text.size() < sizeof g_temp_path;
  if (track) {
    std::memcpy(g_temp_path, temp_text.c_str(), temp_text.size() + 1);
    std::atomic_signal_fence(std::memory_order_seq_cst);
    g_temp_active = 1;
  }
  struct Untrack {
    ~Untrack() { g_temp_active = 0; }
  } untrack;
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw Error(fmt::format("{}: cannot write: {}", file.string(), std::strerror(errno)));
    }
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(temp, ec);
      throw Error(fmt::format("{}: write failed: {}", file.string(), std::strerror(errno)));
    }
  }
  fs::rename(temp, file, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw Error(fmt::format("{}: cannot rename the temporary file into place", file.string()));
  }
}

std::string read_file(const std::filesystem::path& file) {
  // Refused before opening: a FIFO blocks the reader forever, a device never ends.
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw Error(fmt::format("{}: not a regular file (a FIFO, device or folder is not read)",
                            file.string()));
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw Error(fmt::format("{}: cannot read the file: {}", file.string(), std::strerror(errno)));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace uavrhc
