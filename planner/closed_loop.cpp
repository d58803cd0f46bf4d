#include "planner/closed_loop.h"

#include "planner/internal/receding_horizon.h"
#include "world/parabola.h"

namespace uavrhc {

State step_dynamics(const State& x, const Eigen::Vector3d& u, double dt) {
  State next;
  next.position = parabola_position(x.position, x.velocity, u, dt);
  next.velocity = parabola_velocity(x.velocity, u, dt);
  return next;
}

void ExactDoubleIntegrator::step(const Eigen::Vector3d& u, double dt) {
  x_ = step_dynamics(x_, u, dt);
}

void FlightEvents::add(const std::string& kind, int k) {
  for (Event& e : events_) {
    if (e.kind == kind) {
      ++e.count;
      e.last = k;
      return;
    }
  }
  events_.push_back({kind, 1, k, k});
}

std::string FlightEvents::text() const {
  std::string out;
  for (const Event& e : events_) {
    if (!out.empty()) out += "; ";
    out += e.kind;
    if (e.count == 1) {
      out += " (k = " + std::to_string(e.first) + ")";
    } else {
      out += " (" + std::to_string(e.count) + " times, k = " + std::to_string(e.first) + ".." +
             std::to_string(e.last) + ")";
    }
  }
  return out;
}

Trajectory flown_trajectory(const FlightRecord& record, double dt) {
  Trajectory t;
  t.dt = dt;
  for (std::size_t k = 0; k < record.flown.size(); ++k) {
    TrajectorySample s;
    s.k = static_cast<int>(k);
    s.t = static_cast<double>(k) * dt;
    s.position = record.flown[k].position;
    s.velocity = record.flown[k].velocity;
    s.acceleration = k < record.inputs.size() ? record.inputs[k] : Eigen::Vector3d::Zero();
    t.samples.push_back(s);
  }
  return t;
}

Trajectory dense_trajectory(const std::vector<TimedState>& dense) {
  Trajectory t;
  t.dt = dense.size() >= 2 ? dense[1].t - dense[0].t : 1.0;
  for (std::size_t i = 0; i < dense.size(); ++i) {
    TrajectorySample s;
    s.k = static_cast<int>(i);
    s.t = dense[i].t;
    s.position = dense[i].state.position;
    s.velocity = dense[i].state.velocity;
    if (i + 1 < dense.size()) s.acceleration = (dense[i + 1].state.velocity - s.velocity) / t.dt;
    t.samples.push_back(s);
  }
  return t;
}

FlightRecord fly(Plant& plant, Sensing& sensing, Controller& controller,
                 const Termination& termination, const Scene& scene) {
  FlightRecord record;
  FlightEvents events;
  const double dt = scene.planner.dt;
  plant.reset(scene.mission.start);
  record.flown.push_back(plant.state());
  Observation observation = sensing.observe(0, plant);
  double best = controller.distance_to_goal(observation);
  int best_k = 0;
  for (int k = 0;; ++k) {
    // Arrived: at the start, the goal itself; later, the last command's plan at the goal and the
    // flown state within one step's error of it (a disturbance's bound never makes a state the
    // plan did not bring there an arrival).
    const bool arrived =
        k == 0 ? at_goal(plant.state(), scene)
               : at_goal(record.planned.back(), scene) && flown_at_goal(plant.state(), scene);
    if (arrived) {
      record.reached = true;
      record.arrival_step = k;
      break;
    }
    if (!controller.committed()) {
      if (const auto why = termination.ends_flight(k, best_k)) {
        events.add(*why, k);
        break;
      }
    }
    const Command command = controller.step(observation, events);
    if (command.stop) break;
    plant.step(command.u, dt);
    record.inputs.push_back(command.u);
    record.planned.push_back(command.predicted);
    record.flown.push_back(plant.state());
    observation = sensing.observe(k + 1, plant);
    // A plan flown out to the goal needs no progress check.
    if (controller.committed()) continue;
    const double distance = controller.distance_to_goal(observation);
    if (distance < best - 1e-6) {
      best = distance;
      best_k = k + 1;
    }
  }
  record.notes = events.text();
  return record;
}

}  // namespace uavrhc
