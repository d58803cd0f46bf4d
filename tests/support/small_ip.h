// A small integer program with a known optimum, for the solver tests (milp_model_test,
// solver_worker_test): max 5x + 4y + 3z s.t. 2x + 3y + z <= 5, 4x + y + 2z <= 11,
// 3x + 4y + 2z <= 8, x, y, z integer in [0, 10]; the optimum comes from enumeration.
#pragma once

#include <algorithm>

#include "planner/milp_model.h"

namespace uavrhc::test {

/// The program, minimising -5x - 4y - 3z.
inline MilpModel small_ip() {
  MilpModel m;
  const int x = m.add_column("x", 0, 10, -5, true);
  const int y = m.add_column("y", 0, 10, -4, true);
  const int z = m.add_column("z", 0, 10, -3, true);
  m.add_row("c1", {x, y, z}, {2, 3, 1}, MilpModel::Sense::kLe, 5);
  m.add_row("c2", {x, y, z}, {4, 1, 2}, MilpModel::Sense::kLe, 11);
  m.add_row("c3", {x, y, z}, {3, 4, 2}, MilpModel::Sense::kLe, 8);
  return m;
}

/// Its optimum by enumeration of every integer point (-13, at x = 2, z = 1).
inline double small_ip_optimum() {
  double best = 0;
  for (int x = 0; x <= 10; ++x)
    for (int y = 0; y <= 10; ++y)
      for (int z = 0; z <= 10; ++z)
        if (2 * x + 3 * y + z <= 5 && 4 * x + y + 2 * z <= 11 && 3 * x + 4 * y + 2 * z <= 8)
          best = std::min(best, -5.0 * x - 4.0 * y - 3.0 * z);
  return best;
}

}  // namespace uavrhc::test
