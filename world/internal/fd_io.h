// Internal (not installed): reads, writes and waits of the helper processes and of the programs
// that talk to them (world/internal/helper_process.cpp, planner/internal/cbc_worker_solver.cpp,
// the mesh reader, the solver worker, `sweep run`), each retried across signals (EINTR) here
// and nowhere else.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <string>

namespace uavrhc::internal {

/// Reads exactly `size` bytes into `data` from a blocking descriptor.
/// @returns false at end of file or on an error before all of them came
bool read_exactly(int fd, void* data, std::size_t size);

/// Writes all `size` bytes of `data` to a blocking descriptor.
/// @returns false on an error (errno says which)
bool write_all(int fd, const void* data, std::size_t size);
inline bool write_all(int fd, const std::string& bytes) {
  return write_all(fd, bytes.data(), bytes.size());
}

/// What write_all_by() did.
enum class Wrote { kAll, kBroken, kDeadline };

/// Writes all of `bytes` to a non-blocking descriptor by `deadline`, waiting (poll) while the
/// pipe is full. SIGPIPE (the reader is gone) is blocked in this thread and consumed, so that
/// it becomes kBroken instead of ending the program.
Wrote write_all_by(int fd, const std::string& bytes,
                   std::chrono::steady_clock::time_point deadline);

/// What read_some_by() found.
enum class ReadSome {
  kData,       ///< `got` bytes read
  kEnd,        ///< end of file, or a read error
  kDeadline,   ///< nothing came by the deadline
  kPollError,  ///< the wait itself failed (errno says why)
};

/// Waits (poll, never waking before `deadline`) until `fd` has bytes, then reads what there is,
/// at most `size` of them, into `data`.
ReadSome read_some_by(int fd, char* data, std::size_t size, std::size_t& got,
                      std::chrono::steady_clock::time_point deadline);

/// waitpid(), retried across signals. @returns waitpid's result (-1: errno says why)
pid_t waitpid_retrying(pid_t pid, int* status, int options);

}  // namespace uavrhc::internal
