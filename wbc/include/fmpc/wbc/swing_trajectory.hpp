#pragma once
/// @file swing_trajectory.hpp
/// Swing foot reference for the whole-body QP: a minimum-jerk (quintic) path from the lift-off
/// pose to the touchdown pose with a swing-height bump, ending with a constant downward
/// velocity that continues past the expected touchdown (5.4.2), the lift-off scaling α of the
/// floating-base Jacobian columns (5.13), and the touchdown weight schedules of 5.4.2.

#include <array>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"

namespace fmpc::wbc {

struct SwingSettings {
  double height = 0.1;               ///< apex of the bump above the straight path [m]
  double touchdown_velocity = 0.15;  ///< downward speed at and after the expected touchdown [m/s]
  double alpha_start = 0.1;          ///< 5.13's α at lift-off
  double alpha_ramp_fraction = 0.5;  ///< α reaches 1 at this share of the swing
  /// 5.4.2: swing weight multiplied by (1 + swing_weight_rate · t_late), pelvis orientation
  /// weight by max(pelvis_weight_floor, 1 − pelvis_weight_rate · t_late), t_late the time past
  /// the expected touchdown.
  double swing_weight_rate = 10.0;  ///< [1/s]
  double pelvis_weight_rate = 5.0;  ///< [1/s]
  double pelvis_weight_floor = 0.1;
  /// Share of the swing spent lifting before the foot moves horizontally (x, y and yaw start
  /// at t0 + lift_fraction (t1 − t0)); 0 moves all axes together. A step up a stair uses it so
  /// that the toe rises above the riser before it moves toward it.
  double lift_fraction = 0.0;
  /// Share of the swing before the straight-line height change starts (the bump is unchanged):
  /// a step down moves out over the edge it leaves before it descends. 0: from lift-off.
  double drop_fraction = 0.0;
};

/// Position, velocity and acceleration of the swing foot's sole origin and its yaw.
struct SwingSample {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double yaw = 0.0, yaw_rate = 0.0, yaw_acceleration = 0.0;
};

class SwingTrajectory {
 public:
  /// From `start` (at rest) at t0 to `end` at t1 > t0, arriving with the downward velocity.
  /// Throws std::invalid_argument for t1 <= t0 or invalid settings.
  SwingTrajectory(const dynamics::FootPose& start, const dynamics::FootPose& end, double t0,
                  double t1, const SwingSettings& settings = {});
  /// Moves the end pose (a re-planned touchdown) keeping the timing; the path from now on is
  /// re-planned from the current reference state so that it stays continuous. From 1 ms before
  /// the expected touchdown on, the target is kept (the final descent is not moved sideways).
  void retarget(const dynamics::FootPose& end, double time);
  /// Moves the expected touchdown to `touchdown_time` (a swing speed-up or re-planned timing),
  /// re-planned at `time` from the current reference so that position, velocity and
  /// acceleration stay continuous. The remaining swing keeps its shape: the bump runs its
  /// remaining share over the new remaining time, the base path is refitted (minimum jerk) to
  /// the end pose with the 5.4.2 downward velocity, and the swing fraction (5.13's α, the
  /// touchdown detector's arming) is re-scaled to reach 1 at the new touchdown, continuously.
  /// The same time, or a time from 1 ms before the expected touchdown on, changes nothing.
  /// Throws std::invalid_argument for touchdown_time <= time.
  void retime(double touchdown_time, double time);
  /// Sample at t: clamped to the start before t0; after t1 the foot keeps descending at the
  /// touchdown velocity (5.4.2).
  SwingSample sample(double time) const;
  double start_time() const { return t_start_; }
  double end_time() const { return t1_; }
  /// Elapsed share of the swing, (t − t0)/(t1 − t0), not clamped above 1; after a retime,
  /// linear from its value at the retime instant to 1 at the new touchdown.
  double fraction(double time) const;

 private:
  /// Quintic in the normalized time u ∈ [0, 1] of a segment of length T.
  struct Quintic {
    Eigen::Matrix<double, 6, 1> c = Eigen::Matrix<double, 6, 1>::Zero();
    void fit(double p0, double v0, double a0, double p1, double v1, double a1, double T);
    void eval(double u, double T, double& p, double& v, double& a) const;
  };
  /// The path without the bump, fitted from state (p, v, a) at time t to the end pose.
  void fit_base(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& a,
                double yaw, double yaw_rate, double yaw_acc, double t);
  SwingSample base_sample(double time) const;

  SwingSettings settings_;
  dynamics::FootPose end_;
  double t_start_ = 0.0;   ///< lift-off (the bump's start)
  double t_fit_ = 0.0;     ///< start of the current base fit (lift-off or the last retarget)
  double t1_ = 1.0;        ///< expected touchdown
  double t_xy_ = 0.0;      ///< start of the horizontal motion (lift_fraction)
  double t_fit_xy_ = 0.0;  ///< start of the current fit of x, y and yaw
  double t_z_ = 0.0;       ///< start of the straight-line height change (drop_fraction)
  double t_fit_z_ = 0.0;   ///< start of the current fit of z
  /// The swing fraction (and the bump's argument) is (t − fraction_t0_) / fraction_T_: t0 and
  /// t1 − t0 until a retime, then the line through (t_retime, fraction) and (t1, 1).
  double fraction_t0_ = 0.0;
  double fraction_T_ = 1.0;
  /// A retime before the height change starts (drop_fraction) leaves the base z with the
  /// velocity and acceleration by which the bump's rate changed; this quintic takes it back to
  /// rest at pre_z_rest_ over [t_pre_z_, t_z_], where the height change is fitted from rest.
  bool pre_z_active_ = false;
  Quintic pre_z_;
  double t_pre_z_ = 0.0;
  double pre_z_rest_ = 0.0;
  std::array<Quintic, 4> base_;  // x, y, z, yaw
};

/// 5.13's α at a share s of the swing: alpha_start at s = 0 rising smoothly (cubic) to 1 at
/// alpha_ramp_fraction.
double lift_off_alpha(double fraction, const SwingSettings& settings);
/// 5.4.2: the factors on the swing foot weight and the pelvis orientation weight at t_late
/// seconds past the expected touchdown (1 and 1 before it).
double late_swing_weight_factor(double t_late, const SwingSettings& settings);
double late_pelvis_weight_factor(double t_late, const SwingSettings& settings);

}  // namespace fmpc::wbc
