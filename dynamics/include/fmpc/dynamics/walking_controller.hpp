#pragma once
/// @file walking_controller.hpp
/// The one interface every walking controller implements (the footstep MPC of chapter 2 in
/// `mpc`, the ICP feedback controllers of chapter 3 in `wbc`): it is told the robot and the
/// nominal plan once, then turns a `WalkingObservation` into a `WalkingCommand` at every control
/// tick (walking_control.hpp). Simulators and the closed-loop runner only see this interface.
/// What a controller needs of the world beyond the robot and the plan (the terrain's heights or
/// regions) it is given by its own library's constructor, so that `dynamics` knows no terrain.

#include <string>
#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/dynamics/walking_control.hpp"

namespace fmpc::dynamics {

/// What a controller is given once before the first tick.
struct ControllerContext {
  RobotDescription robot;
  FootstepPlan plan;           ///< the nominal plan (steps' z: their planned ground heights)
  double control_dt = 0.004;   ///< time between ticks [s]
  double latency = 0.0;        ///< a command computed at t applies from t + latency [s]
  WalkingObservation initial;  ///< the state at t = 0
};

/// A walking controller: one tick per control period. Implementations must be deterministic
/// (no wall clock, seeded randomness only) so that runs are bitwise reproducible.
class WalkingController {
 public:
  virtual ~WalkingController() = default;
  /// Name written as "controller" in summary.json (e.g. "mpc", "icp[feedback,am]").
  virtual std::string name() const = 0;
  /// Called once before the first tick; may throw std::invalid_argument on bad setup.
  virtual void reset(const ControllerContext& context) = 0;
  /// One control tick: the command computed from `observation` (applied after the latency).
  virtual WalkingCommand tick(const WalkingObservation& observation) = 0;
  /// Names of the CSV columns after the standard ones; WalkingCommand::extras has one value each.
  virtual std::vector<std::string> extra_columns() const { return {}; }
};

}  // namespace fmpc::dynamics
