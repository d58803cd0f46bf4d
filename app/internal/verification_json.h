// The "verification" object of summary.json (DESIGN.md), written by `uavrhc run` / `compare`
// and by the OMPL peer alike.
#pragma once

#include <nlohmann/json.hpp>

#include "world/collision_check.h"

namespace uavrhc::app {

/// A 3-vector as a JSON array [x, y, z].
nlohmann::ordered_json vec_json(const Eigen::Vector3d& v);

/// The verification report: verdict, limits, clearance and every listed contact.
nlohmann::ordered_json verification_json(const VerificationReport& v);

}  // namespace uavrhc::app
