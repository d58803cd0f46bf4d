// libFuzzer harness: a JSON merge patch (RFC 7386, `uavrhc run --patch`, every sweep run)
// applied to a fixed valid scene, then the patched scene parsed: the patch's own limits and
// every field it can reach. Any exception other than uavrhc::Error is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "planner/scene.h"
#include "world/error.h"

namespace {

const char* const kScene = R"({"name": "base", "map": {"min": [0, 0, 0], "max": [100, 100, 50]},
  "buildings": [{"name": "b", "box": {"min": [40, 40, 0], "max": [60, 60, 30]}}],
  "vehicle": {"radius": 0.5, "v_max": 10, "a_max": 5},
  "start": {"position": [10, 10, 5]}, "goal": {"position": [90, 90, 5]},
  "planner": {"dt": 1, "max_steps": 100}})";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string patch(reinterpret_cast<const char*>(data), size);
  try {
    const std::string patched = uavrhc::apply_merge_patch(kScene, patch, "fuzz-patch.json");
    uavrhc::parse_scene(patched, "/nonexistent-uavrhc-fuzz/scene.json");
  } catch (const uavrhc::Error&) {
  }
  return 0;
}
