#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "planner/scene.h"
#include "planner/termination.h"
#include "world/mission.h"
#include "world/trajectory.h"

namespace uavrhc {

/// The flight as a closed loop (issue 31; Drake's Simulator/System split, the reset/step/
/// observation shape of gym-style environments). Three parts, each replaceable without the
/// others:
///
///     Plant      the vehicle: its true state, advanced by a command
///     Sensing    what the controller observes of the plant (and, later, of the world)
///     Controller a strategy's receding-horizon decision: a command from an observation
///
/// fly() joins them step by step and records what was flown apart from what was planned.
/// Today's parts: the exact double integrator (the planner's own model, so that the flown
/// trajectory is the plan), perfect sensing of the state (the whole map known before take-off),
/// and the receding-horizon MILP of the strategies.

/// A state at a time of a flight (a plant's fine integration: the dense flown path).
struct TimedState {
  double t = 0.0;
  State state;
};

/// The vehicle (the plant of the closed loop).
class Plant {
 public:
  virtual ~Plant() = default;
  /// Starts a flight at `start`.
  virtual void reset(const State& start) = 0;
  /// The true state now.
  virtual State state() const = 0;
  /// Applies the acceleration `u` for one step of `dt` seconds.
  virtual void step(const Eigen::Vector3d& u, double dt) = 0;
};

/// x[k+1] = A x[k] + B u[k] exactly: the constant-acceleration parabola of PAPER.md section 1.
class ExactDoubleIntegrator final : public Plant {
 public:
  void reset(const State& start) override { x_ = start; }
  State state() const override { return x_; }
  void step(const Eigen::Vector3d& u, double dt) override;

 private:
  State x_;
};

/// x[k+1] = A x[k] + B u[k]: the state after one step of `dt` from `x` under acceleration `u`.
State step_dynamics(const State& x, const Eigen::Vector3d& u, double dt);

/// What the controller is given at step k.
struct Observation {
  int k = 0;
  State state;  ///< the measured state
};

/// What the controller observes of the plant.
class Sensing {
 public:
  virtual ~Sensing() = default;
  virtual Observation observe(int k, const Plant& plant) = 0;
};

/// The true state, exactly.
class PerfectSensing final : public Sensing {
 public:
  Observation observe(int k, const Plant& plant) override { return {k, plant.state()}; }
};

/// The notes of a flight: each kind of event once, with its count and first and last step.
class FlightEvents {
 public:
  void add(const std::string& kind, int k);
  /// "kind (k = 3)" or "kind (23 times, k = 3..40)", joined by "; ", in order of first event.
  std::string text() const;

 private:
  struct Event {
    std::string kind;
    int count = 0;
    int first = 0;
    int last = 0;
  };
  std::vector<Event> events_;
};

/// A controller's decision for one step.
struct Command {
  Eigen::Vector3d u = Eigen::Vector3d::Zero();  ///< the acceleration over the step
  /// The state the controller expects after the step (its plan's next state): what fly()
  /// records as planned.
  State predicted;
  /// No command: the flight ends here (the controller's events say why).
  bool stop = false;
};

/// A strategy's decision from an observation.
class Controller {
 public:
  virtual ~Controller() = default;
  virtual Command step(const Observation& observation, FlightEvents& events) = 0;
  /// True while the controller flies out a plan that reaches the goal: no decision is left to
  /// make, so the step limits do not cut the flight short.
  virtual bool committed() const { return false; }
  /// The distance still to go from `observation` (the measure of progress for the stall
  /// limit).
  virtual double distance_to_goal(const Observation& observation) const = 0;
};

/// What a flight flew and planned.
struct FlightRecord {
  std::vector<State> flown;             ///< the true states, k = 0..end
  std::vector<Eigen::Vector3d> inputs;  ///< applied from k to k + 1
  std::vector<State> planned;           ///< planned[k]: the state predicted for step k + 1
  bool reached = false;
  std::optional<int> arrival_step;
  std::string notes;  ///< the events, FlightEvents::text()
};

/// The flown trajectory of `record` at sample time `dt` (zero input on the last sample).
Trajectory flown_trajectory(const FlightRecord& record, double dt);

/// A dense flown path (a plant's fine steps, evenly spaced) as a trajectory at that step, each
/// sample's acceleration the velocity's change over the next step (the step's mean): what
/// verification judges of a disturbed flight. Fewer than two states: one sample, dt 1.
Trajectory dense_trajectory(const std::vector<TimedState>& dense);

/// Flies `controller` on `plant` through `sensing` from the scene's start until it arrives (the
/// start at the goal: |p - p_f|_inf <= tol_p, |v - v_f|_inf <= tol_v; later, the last command's
/// predicted state so and the true state within those tolerances grown by one step's error of
/// the scene's disturbance, flown_at_goal()), the controller stops, or `termination`'s step
/// limits end the flight (while the controller is not committed).
FlightRecord fly(Plant& plant, Sensing& sensing, Controller& controller,
                 const Termination& termination, const Scene& scene);

}  // namespace uavrhc
