// The rule of README "Command line" for outputs: every check of the input comes before the
// first write, so bad input (exit 2) never leaves results behind; an output stage that fails
// once results exist is a failed run (exit 1) that names the file.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include "world/error.h"

namespace uavrhc::app {

/// An output could not be written after planning: exit 1, "uavrhc: output failed: ...".
class OutputFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs `write` (an output stage after planning); an Error it throws becomes an OutputFailure
/// that names `what` (the files of the stage).
template <typename Write>
void output_stage(const std::string& what, Write&& write) {
  try {
    write();
  } catch (const OutputFailure&) {
    throw;
  } catch (const Error& e) {
    throw OutputFailure(what + ": " + e.what());
  }
}

/// `path` free for a file: absent, or anything but a folder (a rename replaces it).
/// @throws Error "<path>: is a folder: ..." naming `what` writes there.
void require_file_target(const std::filesystem::path& path, const std::string& what);

/// `path` usable as a folder: absent or a folder (or a link to one).
/// @throws Error naming the path.
void require_folder_target(const std::filesystem::path& path);

/// `folder` and the files of one run's outcome in it (trajectory.csv, steps.csv, summary.json:
/// `uavrhc run`, `uavrhc-ompl`) free, as above.
/// @throws Error naming the path.
void require_outcome_targets(const std::filesystem::path& folder);

}  // namespace uavrhc::app
