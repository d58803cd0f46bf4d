// The scene parser checks each field of planner/scene_limits.h against the table's range: both
// ends are accepted, a value past either is refused naming the field's pointer and the range.
#include "planner/scene_limits.h"

#include <catch2/catch.hpp>
#include <iomanip>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>

#include "planner/scene.h"
#include "world/error.h"

namespace {

using Catch::Contains;
using uavrhc::FieldRange;
namespace limits = uavrhc::scene_limits;

const char* kScene = R"({
  "map": {"min": [0, 0, 0], "max": [100, 100, 50]},
  "start": {"position": [5, 5, 0]},
  "goal": {"position": [95, 95, 10]}
})";

std::string number_text(double x) {
  std::ostringstream out;
  out << std::setprecision(17) << x;
  return out.str();
}

// {"a": {"b": VALUE}} for the pointer /a/b; w_dis and w_obs in range keep their sum at 1.
std::string patch(std::string_view pointer, double value) {
  std::string out = "{", tail = "}";
  std::string_view keys = pointer.substr(1);
  for (std::size_t slash = keys.find('/'); slash != std::string_view::npos;
       slash = keys.find('/')) {
    out += "\"" + std::string(keys.substr(0, slash)) + "\": {";
    tail += "}";
    keys.remove_prefix(slash + 1);
  }
  out += "\"" + std::string(keys) + "\": " + number_text(value);
  if (value >= 0 && value <= 1) {
    if (keys == "w_dis") out += ", \"w_obs\": " + number_text(1 - value);
    if (keys == "w_obs") out += ", \"w_dis\": " + number_text(1 - value);
  }
  return out + tail;
}

uavrhc::Scene parse_with(std::string_view pointer, double value) {
  return uavrhc::parse_scene(uavrhc::apply_merge_patch(kScene, patch(pointer, value), "patch"),
                             "s.json");
}

std::string range_text(double lo, double hi) {
  std::ostringstream out;
  out << "[" << lo << ", " << hi << "]";  // %g, as the messages print them
  return out.str();
}

// Both ends of the field's range parse; past either end is refused naming the field's pointer
// and the range, and so is a fraction for an integer field.
template <typename T>
void check_field(const FieldRange<T>& f) {
  const std::string pointer(f.pointer);
  INFO(pointer);
  CHECK_NOTHROW(parse_with(f.pointer, f.lo));
  CHECK_NOTHROW(parse_with(f.pointer, f.hi));
  const std::string what = std::is_integral_v<T> ? "an integer" : "a number";
  const auto refused =
      Contains("s.json: " + pointer + ": expected " + what + " in " + range_text(f.lo, f.hi));
  CHECK_THROWS_WITH(parse_with(f.pointer, f.lo - 1), refused);
  CHECK_THROWS_WITH(parse_with(f.pointer, f.hi + 1), refused);
  if (std::is_integral_v<T>) CHECK_THROWS_WITH(parse_with(f.pointer, f.lo + 0.5), refused);
}

}  // namespace

TEST_CASE("the scene parser reads each number field in the table's range", "[planner][scene]") {
  for (const FieldRange<double>& f : {limits::kRadius,
                                      limits::kVMax,
                                      limits::kAMax,
                                      limits::kDt,
                                      limits::kWeightA,
                                      limits::kWeightB,
                                      limits::kWeightC,
                                      limits::kTimeLimit,
                                      limits::kPreflightTimeLimit,
                                      limits::kGenerationMargin,
                                      limits::kCostToGoCell,
                                      limits::kGoalTolPosition,
                                      limits::kGoalTolVelocity,
                                      limits::kMargin,
                                      limits::kRelativeGap,
                                      limits::kWDis,
                                      limits::kWObs,
                                      limits::kExcessTolerance,
                                      limits::kGroundExtension,
                                      limits::kGroundTolerance,
                                      limits::kDragPerS,
                                      limits::kGustSpeed,
                                      limits::kNoisePosition,
                                      limits::kNoiseVelocity,
                                      limits::kFineStep,
                                      limits::kBoundSigmas}) {
    check_field(f);
  }
}

TEST_CASE("the scene parser reads each integer field in the table's range", "[planner][scene]") {
  for (const FieldRange<int>& f :
       {limits::kPolyFacets, limits::kCostToGoCandidates, limits::kMaxSteps, limits::kThreads,
        limits::kStallSteps, limits::kNRef, limits::kN0Retries, limits::kNMin, limits::kNMax,
        limits::kBoxesPerBuilding, limits::kDisturbanceSeed}) {
    check_field(f);
  }
}
