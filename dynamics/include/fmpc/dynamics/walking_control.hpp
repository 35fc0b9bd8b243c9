#pragma once
/// @file walking_control.hpp
/// The controller-facing types of the closed loop: what a walking controller observes at a
/// control tick (`WalkingObservation`, filled by a simulator) and what it commands
/// (`WalkingCommand`: desired CoP and CMP, the swing foot's target and timing, the references it
/// tracks, solve flags). Plain structs in `dynamics` so that controllers (`mpc`, `wbc`) and
/// simulators (`sim`) share them without depending on each other; `docs/closed_loop.md` describes
/// the protocol.

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"

namespace fmpc::dynamics {

/// The measured state at one control tick (world frame, SI units).
struct WalkingObservation {
  double time = 0.0;  ///< simulated time [s] (never the wall clock)
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();
  /// DCM ξ = x + ẋ/ω (2.2) with the simulator's ω(t) (2.11); its x-y part is the ICP when the
  /// CoM height is constant.
  Eigen::Vector3d dcm = Eigen::Vector3d::Zero();
  double omega = 0.0;      ///< ω(t) of the simulator's height plan
  double omega_dot = 0.0;  ///< ω'(t)
  /// Current foot poses: a foot in contact where it stands, a swinging foot where it is in the
  /// air (its z above the ground).
  FootPose left_foot;
  FootPose right_foot;
  bool left_contact = true;
  bool right_contact = true;
  /// Steps of the plan that have touched down: the index of the step in progress (its swing or
  /// the transfer before it), plan.steps.size() when every step has landed.
  std::size_t steps_completed = 0;
  bool in_swing = false;          ///< one foot is in the air
  Side swing_side = Side::left;   ///< the swinging foot (meaningful when in_swing)
  double phase_start_time = 0.0;  ///< time of the last lift-off or touchdown (0 at start)
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();  ///< CoP applied over the last sim step
  Eigen::Vector2d cmp = Eigen::Vector2d::Zero();  ///< CMP applied over the last sim step

  /// Pose of one foot.
  const FootPose& foot(Side side) const { return side == Side::left ? left_foot : right_foot; }
  /// The foot that carries the robot in single support (the other one when in_swing).
  Side stance_side() const { return in_swing ? opposite(swing_side) : Side::left; }
};

/// The swing command: which step, where it lands and when. A simulator lifts foot `side` off
/// once `time >= lift_off_time` (when `index` equals the observation's steps_completed and both
/// feet are down), moves it toward `target` (which may change every tick) and sets it down at
/// `touchdown_time` (which may move earlier, e.g. a swing speed-up).
struct StepCommand {
  bool active = false;          ///< false when no step is left to take
  std::size_t index = 0;        ///< plan index of the step
  Side side = Side::left;       ///< the swing foot
  FootPose target;              ///< landing pose (z: the ground height the controller expects)
  double lift_off_time = 0.0;   ///< absolute time the swing starts [s]
  double touchdown_time = 0.0;  ///< absolute time the foot lands [s]
};

/// What a controller commands at a tick. The simulator holds it until the next command is due
/// (zero-order hold; with a simulated solve latency it starts to apply later).
struct WalkingCommand {
  /// Desired CoP; a simulator clips it to the support polygon.
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();
  /// Desired CMP; cmp - cop is the centroidal-moment (angular momentum) offset. A simulator
  /// clips the CMP to the support polygon expanded by the robot's CMP margin.
  Eigen::Vector2d cmp = Eigen::Vector2d::Zero();
  /// References the controller tracks (logged as dcm_ref, vrp in the time series).
  Eigen::Vector2d dcm_ref = Eigen::Vector2d::Zero();
  Eigen::Vector2d vrp_ref = Eigen::Vector2d::Zero();
  StepCommand step;
  bool solved = false;        ///< an optimization was solved at this tick (counts in "solves")
  bool solve_failed = false;  ///< that solve did not return a usable solution
  /// Controller-specific values, one per name of the controller's extra columns.
  std::vector<double> extras;
};

}  // namespace fmpc::dynamics
