// libFuzzer harness: the scene parser (JSON limits, fields, ranges). Mesh entries resolve to
// files that do not exist beside the fake scene path, so they end as "mesh file not found".
// Any exception other than uavrhc::Error is a finding (libFuzzer reports it as a crash).
#include <cstddef>
#include <cstdint>
#include <string>

#include "planner/scene.h"
#include "world/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    uavrhc::parse_scene(text, "/nonexistent-uavrhc-fuzz/scene.json");
  } catch (const uavrhc::Error&) {
  }
  return 0;
}
