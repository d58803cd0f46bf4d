#include "app/output_stage.h"

#include <fmt/format.h>

#include <system_error>

namespace fs = std::filesystem;

namespace uavrhc::app {

void require_file_target(const fs::path& path, const std::string& what) {
  std::error_code ec;
  if (fs::is_directory(fs::symlink_status(path, ec))) {
    throw Error(fmt::format(
        "{}: is a folder, where {} is written: remove it or choose another output folder",
        path.string(), what));
  }
}

void require_folder_target(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::exists(status) && !fs::is_directory(status)) {
    throw Error(fmt::format(
        "{}: is not a folder, where the run writes its folder: remove it or choose another "
        "output folder",
        path.string()));
  }
}

void require_outcome_targets(const fs::path& folder) {
  require_folder_target(folder);
  for (const char* name : {"trajectory.csv", "steps.csv", "summary.json"}) {
    require_file_target(folder / name, "the run's outcome");
  }
}

}  // namespace uavrhc::app
