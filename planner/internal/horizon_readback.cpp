// Reading a solution of P(k, N) back: the plan, the deferred pairs it breaks, the last check
// before it is flown, and a MIP start from guessed positions.
#include <algorithm>
#include <cmath>
#include <string>

#include "planner/internal/box_faces.h"
#include "planner/internal/horizon_problem.h"
#include "world/error.h"

namespace uavrhc {

double HorizonProblem::value(int quantity, const std::vector<double>& values) const {
  const Quantity& q = quantities_[static_cast<std::size_t>(quantity)];
  double x = q.offset + values[static_cast<std::size_t>(q.plus)];
  if (q.minus >= 0) x -= values[static_cast<std::size_t>(q.minus)];
  return x;
}

std::vector<std::pair<int, int>> HorizonProblem::violated(const HorizonPlan& plan) const {
  constexpr double kTol = 1e-6;
  std::vector<std::pair<int, int>> out;
  for (const BoxStep& bs : deferred_) {
    const auto& box = box_at(static_cast<std::size_t>(bs.box), bs.step);
    const auto& box_before = box_at(static_cast<std::size_t>(bs.box), bs.step == 1 ? 0 : bs.step);
    const Eigen::Vector3d& here = plan.states[static_cast<std::size_t>(bs.step)].position;
    const Eigen::Vector3d& before = plan.states[static_cast<std::size_t>(bs.step) - 1].position;
    // By a face, not by step_clear()'s world axes: a deferred pair's region meets the box, and
    // the next problem (the shifted plan) may hold the pair, which only a face can satisfy.
    // Step 1 starts at the current position, held to kFlownTol as in add_avoidance.
    const double before_tol = bs.step == 1 ? kFlownTol : kTol;
    const bool clear = std::any_of(bs.faces.begin(), bs.faces.end(), [&](int f) {
      return face_holds(here, box, f, kTol) &&
             (!segments_ || face_holds(before, box_before, f, before_tol));
    });
    if (!clear) out.emplace_back(bs.box, bs.step);
  }
  if (target_ != nullptr && plan.terminal_node >= 0) {
    const Eigen::Vector3d& end = plan.states.back().position;
    const Eigen::Vector3d& node = target_->nodes[static_cast<std::size_t>(plan.terminal_node)];
    for (const BoxStep& bs : deferred_visibility_) {
      const auto& box = boxes_[static_cast<std::size_t>(bs.box)];
      const bool clear = std::any_of(bs.faces.begin(), bs.faces.end(), [&](int f) {
        return face_holds(end, box, f, kTol) && face_holds(node, box, f, kTol);
      });
      if (!clear) out.emplace_back(bs.box, bs.step);
    }
  }
  return out;
}

std::optional<std::pair<int, int>> HorizonProblem::first_crossing(const HorizonPlan& plan) const {
  constexpr double kTol = kFlownTol;
  for (int i = 1; i < static_cast<int>(plan.states.size()); ++i) {
    const Eigen::Vector3d& here = plan.states[static_cast<std::size_t>(i)].position;
    const Eigen::Vector3d& before = plan.states[static_cast<std::size_t>(i) - 1].position;
    for (std::size_t o = 0; o < boxes_.size(); ++o) {
      // Step 1's chord starts at the measured state, which only the box as given excludes.
      if (!step_clear(segments_ ? before : here, here, box_at(o, i == 1 ? 0 : i), kTol)) {
        return std::make_pair(static_cast<int>(o), i);
      }
    }
  }
  return std::nullopt;
}

HorizonPlan HorizonProblem::plan(const std::vector<double>& values) const {
  if (values.size() != static_cast<std::size_t>(model_.num_columns())) {
    throw Error("HorizonProblem::plan: expected " + std::to_string(model_.num_columns()) +
                " values, got " + std::to_string(values.size()));
  }
  HorizonPlan out;
  out.states.push_back(current_);
  for (int i = 1; i <= horizon_; ++i) {
    State s;
    for (int j = 0; j < 3; ++j) {
      s.position[j] = value(p_q_[3 * (i - 1) + j], values);
      s.velocity[j] = value(v_q_[3 * (i - 1) + j], values);
    }
    out.states.push_back(s);
  }
  for (int i = 0; i < horizon_; ++i) {
    Eigen::Vector3d a;
    for (int j = 0; j < 3; ++j) a[j] = value(u_q_[3 * i + j], values);
    out.inputs.push_back(a);
  }
  double best = 0.5;
  for (std::size_t q = 0; q < node_columns_.size(); ++q) {
    const double l = values[static_cast<std::size_t>(node_columns_[q])];
    if (l > best) {
      best = l;
      out.terminal_node = static_cast<int>(q);
    }
  }
  return out;
}

std::vector<std::pair<std::string, double>> HorizonProblem::mip_start(
    const std::vector<Eigen::Vector3d>& guess) const {
  std::vector<std::pair<std::string, double>> start;
  if (guess.size() != static_cast<std::size_t>(horizon_) + 1) return start;
  const auto& cols = model_.columns();
  for (const BoxStep& bs : box_steps_) {
    if (bs.binaries.empty()) continue;
    const auto& box = box_at(static_cast<std::size_t>(bs.box), bs.step);
    // For `segments`: both ends of the step.
    const Eigen::Vector3d& p = guess[static_cast<std::size_t>(bs.step)];
    const std::size_t chosen = roomiest_face(
        bs.faces, box, p, segments_ ? guess[static_cast<std::size_t>(bs.step) - 1] : p);
    if (chosen == bs.faces.size()) return {};  // the guess crosses a box: no start
    for (std::size_t q = 0; q < bs.binaries.size(); ++q) {
      start.emplace_back(cols[static_cast<std::size_t>(bs.binaries[q])].name,
                         q == chosen ? 0.0 : 1.0);
    }
  }
  if (target_ == nullptr || node_columns_.empty()) return start;
  // The node: the target's start node if the guess's end sees it by the model's visibility
  // boxes, else the first candidate that it sees; none: no start.
  const Eigen::Vector3d& end = guess.back();
  auto faces_seen = [&](const Eigen::Vector3d& q, std::vector<std::size_t>* chosen) {
    for (const BoxStep& bs : visibility_) {
      if (bs.binaries.empty()) continue;
      const auto& box = boxes_[static_cast<std::size_t>(bs.box)];
      const std::size_t face = roomiest_face(bs.faces, box, end, q);
      if (face == bs.faces.size()) return false;
      if (chosen != nullptr) chosen->push_back(face);
    }
    return true;
  };
  const int count = static_cast<int>(node_columns_.size());
  int node = -1;
  for (int pass = -1; pass < count && node < 0; ++pass) {
    const int candidate = pass < 0 ? target_->start_node : pass;
    if (candidate < 0 || candidate >= count) continue;
    if (faces_seen(target_->nodes[static_cast<std::size_t>(candidate)], nullptr)) node = candidate;
  }
  if (node < 0) return {};  // the guess's end sees no node
  std::vector<std::size_t> chosen;
  faces_seen(target_->nodes[static_cast<std::size_t>(node)], &chosen);
  for (int i = 0; i < count; ++i) {
    start.emplace_back(
        cols[static_cast<std::size_t>(node_columns_[static_cast<std::size_t>(i)])].name,
        i == node ? 1.0 : 0.0);
  }
  std::size_t next = 0;
  for (const BoxStep& bs : visibility_) {
    if (bs.binaries.empty()) continue;
    for (std::size_t k = 0; k < bs.binaries.size(); ++k) {
      start.emplace_back(cols[static_cast<std::size_t>(bs.binaries[k])].name,
                         k == chosen[next] ? 0.0 : 1.0);
    }
    ++next;
  }
  return start;
}

}  // namespace uavrhc
