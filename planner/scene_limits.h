// The ranges of the scene file's numeric settings (the README's scene table), written once: the
// scene parser checks the fields against them and the command line the options that override
// the same settings (`uavrhc run --time-limit`, ...).
#pragma once

#include <string_view>

namespace uavrhc {

/// A numeric field of the scene file and its range [lo, hi]. `T` is int for an integer field.
template <typename T>
struct FieldRange {
  std::string_view pointer;  ///< the field's JSON pointer in the scene file
  T lo;
  T hi;
  /// The field's key in its object: the pointer's last part.
  constexpr std::string_view key() const { return pointer.substr(pointer.rfind('/') + 1); }
};

/// The fields of the scene's `vehicle`, `planner`, `disturbance` and `obstacles` objects that take
/// any value in a range. Fields with a rule of their own (w_ini in (0, 0.5], cell_m 0 or at least
/// 0.1, ...) are checked where they are read.
namespace scene_limits {

inline constexpr FieldRange<double> kRadius{"/vehicle/radius", 0, 100};
inline constexpr FieldRange<double> kVMax{"/vehicle/v_max", 1e-2, 1e3};
inline constexpr FieldRange<double> kAMax{"/vehicle/a_max", 1e-2, 1e3};
inline constexpr FieldRange<int> kPolyFacets{"/vehicle/poly_facets", 4, 64};

inline constexpr FieldRange<double> kDt{"/planner/dt", 1e-3, 100};
inline constexpr FieldRange<double> kWeightA{"/planner/weights/a", 0, 1e6};
inline constexpr FieldRange<double> kWeightB{"/planner/weights/b", 0, 1e6};
inline constexpr FieldRange<double> kWeightC{"/planner/weights/c", 0, 1e6};
inline constexpr FieldRange<double> kTimeLimit{"/planner/time_limit_s", 0, 86400};
inline constexpr FieldRange<double> kPreflightTimeLimit{"/planner/preflight_time_limit_s", 0,
                                                        86400};
inline constexpr FieldRange<double> kGenerationMargin{"/planner/generation_margin_m", 0, 1000};
inline constexpr FieldRange<double> kCostToGoCell{"/planner/cost_to_go/cell_m", 0, 100};
inline constexpr FieldRange<int> kCostToGoCandidates{"/planner/cost_to_go/candidates", 1, 200};
inline constexpr FieldRange<double> kGoalTolPosition{"/planner/goal_tolerance/position", 1e-6, 1e3};
inline constexpr FieldRange<double> kGoalTolVelocity{"/planner/goal_tolerance/velocity", 1e-6, 1e3};
inline constexpr FieldRange<int> kMaxSteps{"/planner/max_steps", 1, 10000};
inline constexpr FieldRange<double> kMargin{"/planner/margin", 0, 100};
inline constexpr FieldRange<double> kRelativeGap{"/planner/relative_gap", 0, 1};
inline constexpr FieldRange<int> kThreads{"/planner/threads", 1, 64};
inline constexpr FieldRange<int> kStallSteps{"/planner/stall_steps", 1, 10000};
inline constexpr FieldRange<double> kWDis{"/planner/adaptive/w_dis", 0, 1};
inline constexpr FieldRange<double> kWObs{"/planner/adaptive/w_obs", 0, 1};
inline constexpr FieldRange<int> kNRef{"/planner/adaptive/n_ref", 0, 1000};
inline constexpr FieldRange<int> kN0Retries{"/planner/adaptive/n0_retries", 0, 10};
inline constexpr FieldRange<int> kNMin{"/planner/adaptive/n_min", 1, 1000};
inline constexpr FieldRange<int> kNMax{"/planner/adaptive/n_max", 0, 1000};

inline constexpr FieldRange<double> kDragPerS{"/disturbance/drag_per_s", 0, 10};
inline constexpr FieldRange<double> kGustSpeed{"/disturbance/gust/speed_m_s", 0.1, 100};
inline constexpr FieldRange<double> kNoisePosition{"/disturbance/noise/position_m", 0, 10};
inline constexpr FieldRange<double> kNoiseVelocity{"/disturbance/noise/velocity_m_s", 0, 10};
inline constexpr FieldRange<int> kDisturbanceSeed{"/disturbance/seed", 0, 999999};
inline constexpr FieldRange<double> kFineStep{"/disturbance/step_s", 1e-4, 1};
inline constexpr FieldRange<double> kBoundSigmas{"/disturbance/bound_sigmas", 0, 10};

inline constexpr FieldRange<int> kBoxesPerBuilding{"/obstacles/boxes_per_building", 1, 64};
inline constexpr FieldRange<double> kExcessTolerance{"/obstacles/excess_tolerance", 0, 1};
inline constexpr FieldRange<double> kGroundExtension{"/obstacles/ground_extension", 0, 1000};
inline constexpr FieldRange<double> kGroundTolerance{"/obstacles/ground_tolerance", 0, 1000};

}  // namespace scene_limits
}  // namespace uavrhc
