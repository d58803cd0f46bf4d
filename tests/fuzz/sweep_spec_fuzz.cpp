// libFuzzer harness: the sweep spec (`uavrhc sweep plan`'s reader: JSON limits, fields, ranges,
// grid axes and their duplicates, the run count). The spec lives in a folder of its own with
// one scene file, scene.json, so that specs naming it get past the scenes to the other fields.
// Any exception other than uavrhc::Error, or a run count outside [1, kMaxSweepRuns], is a
// finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/internal/sweep_files.h"
#include "app/sweep.h"
#include "world/error.h"

namespace {

std::filesystem::path g_dir, g_spec;

void remove_dir() {
  std::error_code ec;
  std::filesystem::remove_all(g_dir, ec);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("uavrhc_sweep_spec_fuzz_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "scene.json") << R"({"map": {"min": [0, 0, 0], "max": [100, 100, 50]},
    "start": {"position": [10, 10, 5]}, "goal": {"position": [90, 90, 5]}})";
  g_spec = g_dir / "spec.json";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const long long runs = uavrhc::app::check_sweep_spec(text, g_spec);
    if (runs < 1 || runs > uavrhc::app::kMaxSweepRuns) __builtin_trap();
  } catch (const uavrhc::Error&) {
  }
  return 0;
}
