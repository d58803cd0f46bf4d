#include "app/internal/verification_json.h"

namespace uavrhc::app {

nlohmann::ordered_json vec_json(const Eigen::Vector3d& v) {
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

nlohmann::ordered_json verification_json(const VerificationReport& v) {
  nlohmann::ordered_json ver;
  ver["collision_free"] = v.collision_free;
  ver["within_limits"] = v.within_limits;
  ver["limit_violation"] = v.limit_violation;
  ver["min_clearance_m"] = v.min_clearance_m;
  ver["min_clearance_at"] = {{"k", v.min_clearance_k},
                             {"t", v.min_clearance_t},
                             {"obstacle", v.min_clearance_obstacle},
                             {"point", vec_json(v.min_clearance_point)}};
  ver["touches_only_at_start"] = v.touches_only_at_start;
  ver["chords_checked"] = v.chords_checked;
  ver["solids"] = {
      {"winding", v.solids_winding}, {"parity", v.solids_parity}, {"open", v.solids_open}};
  nlohmann::ordered_json violations = nlohmann::ordered_json::array();
  for (const Contact& c : v.contacts) {
    violations.push_back({{"k", c.k},
                          {"t", c.t},
                          {"obstacle", c.obstacle},
                          {"point", vec_json(c.point)},
                          {"depth_m", c.depth},
                          {"inside", c.inside},
                          {"open_surface", c.rule == SolidRule::kUnderSurface}});
  }
  ver["violations"] = violations;
  return ver;
}

}  // namespace uavrhc::app
