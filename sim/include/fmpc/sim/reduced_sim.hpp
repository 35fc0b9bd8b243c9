#pragma once
/// @file reduced_sim.hpp
/// The reduced-order walking simulator: a point-mass CoM driven by the time-varying DCM model
/// (the CoM height follows the plan's height profile, the horizontal CoM obeys
/// ẍ = (ω² − ω')(x − r_cmp) + F_push/m, 2.8-2.11), a CoP clipped to the support polygon, a CMP
/// allowed outside it up to the robot's CMP margin (angular momentum), lift-off and touchdown
/// events, a swing foot that moves toward a changing target, external pushes, terrain heights
/// and fall detection. Fixed step, deterministic, never reads the wall clock. It is NOT a
/// full-body model: its numbers are reduced-order ones (docs/reduced_sim.md).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fmpc/dynamics/com_height.hpp"
#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/dynamics/time_varying_dcm.hpp"
#include "fmpc/dynamics/walking_control.hpp"
#include "fmpc/reachability/polygon.hpp"
#include "fmpc/reachability/terrain.hpp"

namespace fmpc::sim {

/// An external horizontal force on the CoM, constant over [start, start + duration).
struct Push {
  Eigen::Vector2d force = Eigen::Vector2d::Zero();  ///< [N], world frame
  double start = 0.0;                               ///< [s]
  double duration = 0.1;                            ///< [s]
  /// A push of `magnitude` newtons toward yaw `direction` (0: +x forward, pi/2: +y left).
  static Push from_polar(double magnitude, double direction, double start, double duration);
  /// Throws std::invalid_argument ("FIELD: expected ..., got ...").
  void validate() const;
};

/// Why a run counts as a fall.
enum class FallReason {
  none,
  not_capturable,     ///< the DCM left the region from which the remaining steps capture it
  step_out_of_reach,  ///< a foot landed outside the reach limits of the stance foot
  step_off_terrain,   ///< a foot landed where the terrain has no surface
  not_at_rest,        ///< at the end the DCM is outside the final support polygon
};

/// "none", "not_capturable", "step_out_of_reach", "step_off_terrain" or "not_at_rest".
std::string to_string(FallReason reason);

/// Settings of the reduced-order simulator.
struct ReducedSimSettings {
  double dt = 0.001;           ///< fixed integration step (RK4) [s]
  double swing_height = 0.08;  ///< apex of the swing foot above the higher of lift-off/landing [m]
  /// Capturability test of the fall detector (docs/reduced_sim.md): the earliest a step can
  /// land after the current instant (optimistic, so only truly lost states count as falls).
  double capture_min_step_time = 0.2;
  /// Allowance on the final support polygon for the DCM at the end of the run [m].
  double rest_tolerance = 0.02;
  double reach_tolerance = 1e-6;  ///< landing outside the reach box by more than this: a fall
  /// CMP allowed outside the support polygon [m]; negative: the larger of the robot's two
  /// margins (cmp_margin, cmp_margin_plan_inversion), so the controller's own bound binds first.
  double cmp_margin = -1.0;
  /// Throws std::invalid_argument ("FIELD: expected ..., got ...").
  void validate() const;
};

/// A landed step.
struct Touchdown {
  std::size_t index = 0;
  dynamics::Side side = dynamics::Side::left;
  dynamics::FootPose pose;    ///< where it landed
  dynamics::FootPose target;  ///< the commanded target at touchdown (the "planned" step)
  double time = 0.0;
};

/// The point-mass state.
struct ReducedState {
  double time = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();
};

/// The reduced-order simulator. Construct it with the plan (for the initial stance, the CoM
/// height profile and ω(t)), call observe() for the controller, then step() with the command in
/// force, one fixed step at a time.
class ReducedSimulator {
 public:
  /// The robot starts at rest with its CoM `robot.com_height` above the midpoint of the initial
  /// soles (or above `initial_com_xy` when given). `terrain` (optional) gives the landing heights;
  /// without it a foot lands at its target's z.
  ReducedSimulator(const dynamics::RobotDescription& robot, const dynamics::FootstepPlan& plan,
                   const ReducedSimSettings& settings, std::vector<Push> pushes = {},
                   std::optional<reachability::Terrain> terrain = std::nullopt,
                   std::optional<Eigen::Vector2d> initial_com_xy = std::nullopt);

  /// The measured state a controller sees now.
  dynamics::WalkingObservation observe() const;
  /// Advances one fixed step `dt` with `command` held; events (lift-off, touchdown, falls) are
  /// handled at the end of the step. Does nothing once fallen.
  void step(const dynamics::WalkingCommand& command);
  /// End-of-run check (the DCM inside the final support polygon): call once when done.
  void finish();

  double time() const { return state_.time; }
  const ReducedState& state() const { return state_; }
  bool fallen() const { return fall_reason_ != FallReason::none; }
  FallReason fall_reason() const { return fall_reason_; }
  double fall_time() const { return fall_time_; }
  const std::vector<Touchdown>& touchdowns() const { return touchdowns_; }
  /// The current support polygon (both soles or the stance sole).
  const reachability::ConvexPolygon& support() const { return support_; }
  /// CoP and CMP applied over the last step, and the last push force.
  const Eigen::Vector2d& applied_cop() const { return cop_; }
  const Eigen::Vector2d& applied_cmp() const { return cmp_; }
  const Eigen::Vector2d& push_force() const { return push_; }
  /// How far the applied CMP was outside the support polygon over the last step (>= 0).
  double cmp_outside_support() const { return cmp_outside_; }
  /// ω(t) and the DCM of the current state.
  double omega() const;
  Eigen::Vector3d dcm() const;
  const dynamics::ComHeightPlan& height_plan() const { return heights_; }
  const ReducedSimSettings& settings() const { return settings_; }

 private:
  Eigen::Vector2d push_at(double t) const;
  void update_support();
  void check_capturable();
  void advance_swing_foot(double t_next);
  void touch_down();
  void fall(FallReason reason);
  double cmp_margin() const;

  dynamics::RobotDescription robot_;
  dynamics::FootstepPlan plan_;
  ReducedSimSettings settings_;
  std::vector<Push> pushes_;
  std::optional<reachability::Terrain> terrain_;
  dynamics::ComHeightPlan heights_;
  dynamics::OmegaTrajectory omega_;
  ReducedState state_;
  long ticks_ = 0;  // steps taken: time = ticks_ * dt
  dynamics::FootPose feet_[2];
  bool contact_[2] = {true, true};
  std::size_t steps_completed_ = 0;
  bool in_swing_ = false;
  dynamics::Side swing_side_ = dynamics::Side::left;
  double phase_start_ = 0.0;
  // swing foot: horizontal velocity and acceleration, lift-off pose and time, the target and
  // touchdown time of the last command for the step in the air
  Eigen::Vector2d swing_vel_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d swing_acc_ = Eigen::Vector2d::Zero();
  dynamics::FootPose swing_lift_;
  double swing_lift_time_ = 0.0;
  dynamics::FootPose swing_target_;
  double swing_touchdown_ = 0.0;
  reachability::ConvexPolygon support_;
  reachability::ConvexPolygon support_expanded_;
  Eigen::Vector2d cop_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d cmp_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d push_ = Eigen::Vector2d::Zero();
  double cmp_outside_ = 0.0;
  FallReason fall_reason_ = FallReason::none;
  double fall_time_ = 0.0;
  std::vector<Touchdown> touchdowns_;
};

}  // namespace fmpc::sim
