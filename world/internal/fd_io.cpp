#include "world/internal/fd_io.h"

#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

namespace uavrhc::internal {

namespace {

using Clock = std::chrono::steady_clock;

// poll()'s timeout until `deadline`, rounded up so that a wake-up is never early; 0 once the
// deadline has passed.
int poll_ms_until(Clock::time_point deadline) {
  const auto us =
      std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now()).count();
  if (us <= 0) return 0;
  return static_cast<int>(std::min<long long>((us + 999) / 1000, 1 << 30));
}

// Calls transfer(p, left), a read or a write, until `size` bytes have moved, retried across
// signals: false at end of file or on an error.
template <typename Byte, typename Transfer>
bool transfer_all(Byte* p, std::size_t size, Transfer&& transfer) {
  while (size > 0) {
    const ssize_t n = transfer(p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

bool read_exactly(int fd, void* data, std::size_t size) {
  return transfer_all(static_cast<char*>(data), size,
                      [fd](char* p, std::size_t n) { return ::read(fd, p, n); });
}

bool write_all(int fd, const void* data, std::size_t size) {
  return transfer_all(static_cast<const char*>(data), size,
                      [fd](const char* p, std::size_t n) { return ::write(fd, p, n); });
}

Wrote write_all_by(int fd, const std::string& bytes, Clock::time_point deadline) {
  sigset_t pipe_set, old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  Wrote result = Wrote::kAll;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n >= 0) {
      p += n;
      left -= static_cast<std::size_t>(n);
      continue;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      result = Wrote::kBroken;
      break;
    }
    const int ms = poll_ms_until(deadline);
    if (ms == 0) {
      result = Wrote::kDeadline;
      break;
    }
    pollfd q{fd, POLLOUT, 0};
    ::poll(&q, 1, ms);
  }
  if (result == Wrote::kBroken && errno == EPIPE) {
    const timespec zero{0, 0};
    while (sigtimedwait(&pipe_set, nullptr, &zero) == SIGPIPE) {
    }
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return result;
}

ReadSome read_some_by(int fd, char* data, std::size_t size, std::size_t& got,
                      Clock::time_point deadline) {
  for (;;) {
    const int ms = poll_ms_until(deadline);
    if (ms == 0) return ReadSome::kDeadline;
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, ms);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) return ReadSome::kPollError;
    if (ready == 0) continue;
    const ssize_t n = ::read(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return ReadSome::kEnd;
    got = static_cast<std::size_t>(n);
    return ReadSome::kData;
  }
}

pid_t waitpid_retrying(pid_t pid, int* status, int options) {
  pid_t got;
  while ((got = ::waitpid(pid, status, options)) < 0 && errno == EINTR) {
  }
  return got;
}

}  // namespace uavrhc::internal
