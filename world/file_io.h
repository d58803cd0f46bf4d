#pragma once

#include <filesystem>
#include <string_view>

namespace uavrhc {

/// Writes `contents` to `file` atomically: a temporary file beside it, then a rename, so a
/// reader never sees half a file. Creates missing parent folders.
/// @throws Error naming the file when it cannot be written.
void write_file_atomically(const std::filesystem::path& file, std::string_view contents);

/// Reads a whole regular file. @throws Error naming the file when it cannot be read or is not
/// a regular file (FIFOs and devices are refused before they are opened).
std::string read_file(const std::filesystem::path& file);

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the temporary file of a
/// write_file_atomically() in progress and then end the process by the same signal, so that
/// an interrupted run never leaves `<file>.tmp<pid>` behind. Call once, early in main().
void remove_temporary_files_on_signal();

/// An exclusive lock on an output folder (flock on `<folder>/.uavrhc.lock`, created with the
/// folder), held until destruction: one run owns the folder, so two runs never mix their
/// files. The lock file stays (removing it would race with a waiting run).
class FolderLock {
 public:
  /// @throws Error naming the folder when another process holds it or it cannot be created.
  explicit FolderLock(const std::filesystem::path& folder);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  /// The lock's descriptor (close-on-exec). A child process that keeps it open past exec
  /// holds the lock with this one: it is released when the last of them closes it.
  int descriptor() const { return fd_; }

 private:
  int fd_ = -1;
};

}  // namespace uavrhc
