// libFuzzer harness: the trajectory CSV reader (header, numbers, ranges, dynamics). Any
// exception other than uavrhc::Error is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "world/error.h"
#include "world/trajectory.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    uavrhc::parse_trajectory_csv(std::move(text), "fuzz.csv");
  } catch (const uavrhc::Error&) {
  }
  return 0;
}
