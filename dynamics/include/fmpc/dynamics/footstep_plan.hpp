#pragma once
// Footstep plans: an initial stance plus a sequence of steps with their timing, the timeline of
// transfer (double support) and swing (single support) phases they imply, and generators for the
// dissertation's scenarios (straight walking, turning, stepping in place, stairs, cinder blocks).

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace fmpc::dynamics {

/// Which foot.
enum class Side { left, right };

/// "left" or "right".
std::string to_string(Side side);

/// The other foot.
Side opposite(Side side);

/// A foot pose: ankle position in the world frame and yaw about +z.
struct FootPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};

/// One step: the swing foot `side` lands at `position` with `yaw`. The `transfer_time` (double
/// support, weight shifting onto the other foot) comes before the `swing_time`.
struct Step {
  Side side = Side::left;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double swing_time = 0.6;
  double transfer_time = 0.2;
  /// Share of the transfer before the CMP moves onto the new stance heel (T_iniDS / transfer of
  /// 4.14) and of the swing before it moves to the toe (T_iniSS / swing), for the heel/toe ICP
  /// planner; NaN (the default): the planner's own split. Set by a timing optimization.
  double transfer_split = std::numeric_limits<double>::quiet_NaN();
  double swing_split = std::numeric_limits<double>::quiet_NaN();
};

/// An initial double-support stance followed by steps and a final transfer to rest.
struct FootstepPlan {
  FootPose initial_left;
  FootPose initial_right;
  std::vector<Step> steps;
  double final_transfer_time = 0.2;
  /// As Step::transfer_split, for the final transfer; NaN: the planner's own split.
  double final_transfer_split = std::numeric_limits<double>::quiet_NaN();

  /// Throws std::invalid_argument ("expected ..., got ...") for non-finite values, non-positive
  /// swing or final transfer times, or negative transfer times.
  void validate() const;

  /// Pose of `side` before step `step_index` is taken (step_index in [0, steps.size()]).
  FootPose foot_before(Side side, std::size_t step_index) const;

  /// Total duration: every transfer and swing plus the final transfer.
  double duration() const;
};

/// Kind of a timeline phase.
enum class PhaseKind { transfer, swing, final_transfer };

/// "transfer", "swing" or "final_transfer".
std::string to_string(PhaseKind kind);

/// One phase of a plan's timeline; `step_index` is the step whose transfer/swing this is
/// (steps.size() for the final transfer). During a swing, `stance` is the supporting foot.
struct Phase {
  PhaseKind kind = PhaseKind::transfer;
  std::size_t step_index = 0;
  double t_begin = 0.0;
  double t_end = 0.0;
  Side stance_side = Side::left;
  FootPose stance;
};

/// The phases of a plan in time order: transfer_0, swing_0, transfer_1, ..., final transfer.
std::vector<Phase> timeline(const FootstepPlan& plan);
/// The same written into `phases` (cleared first; no allocation when its capacity holds the
/// plan's 2 n + 1 phases, e.g. an MPC recomputing the timeline of a plan whose steps landed).
void timeline(const FootstepPlan& plan, std::vector<Phase>& phases);

/// Timing and first foot shared by the generators.
struct GaitTiming {
  double swing_time = 0.6;
  double transfer_time = 0.2;  // ERRATA 2.6.2: 0.2 s double support (text), not 0.25 s
  double final_transfer_time = 0.2;
  Side first_side = Side::left;
};

/// Standing stance: feet at (x, +-width/2, z) with the given yaw (rotated about the midpoint).
FootstepPlan standing_stance(double width,
                             const Eigen::Vector3d& midpoint = Eigen::Vector3d::Zero(),
                             double yaw = 0.0);

/// n steps forward of `step_length` each (the last step squares up next to the other foot).
FootstepPlan straight_walking(int n_steps, double step_length, double step_width,
                              const GaitTiming& timing = {});

/// n steps, each advancing `step_length` along the walking direction and turning it by
/// `yaw_per_step` (the feet stay `step_width` apart across the turning path).
FootstepPlan turning_walking(int n_steps, double step_length, double step_width,
                             double yaw_per_step, const GaitTiming& timing = {});

/// n steps in place (each foot lands where it was).
FootstepPlan stepping_in_place(int n_steps, double step_width, const GaitTiming& timing = {});

/// Climb `n_stairs` stairs of tread `tread` and rise `rise` (default 0.19685 m = 7.75 in), one
/// foot per stair and the other joining it at the top.
FootstepPlan stairs(int n_stairs, double tread, double step_width, double rise = 0.19685,
                    const GaitTiming& timing = {});

/// One step per entry of `heights` (ground height under that step), advancing `step_length`.
FootstepPlan cinder_blocks(const std::vector<double>& heights, double step_length,
                           double step_width, const GaitTiming& timing = {});

}  // namespace fmpc::dynamics
