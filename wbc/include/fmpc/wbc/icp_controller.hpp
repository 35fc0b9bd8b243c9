#pragma once
/// @file icp_controller.hpp
/// The chapter 3 ICP feedback controllers as closed-loop `WalkingController`s: the heel/toe ICP
/// planner, the feedback QP (wbc::IcpFeedbackQp, 3.30-3.46) with its variants (angular momentum,
/// step adjustment by the simple model or plan inversion), and the swing speed-up
/// (dynamics-based 3.10-3.13, or optimization-based 3.47-3.51). docs/closed_loop.md.

#include <memory>
#include <string>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/wbc/feedback_qp.hpp"
#include "fmpc/wbc/swing_descent.hpp"

namespace fmpc::experiments {

class WalkingController;

/// Which swing speed-up the controller uses.
enum class SpeedUpMode {
  none,
  dynamics,      ///< closed form 3.10-3.13 (dynamics::swing_speed_up)
  optimization,  ///< finite-difference descent on the QP cost (3.47-3.51, wbc::SwingTimeDescent)
};
/// "none", "dynamics" or "optimization".
std::string to_string(SpeedUpMode mode);

/// Which step adjustment the controller uses.
enum class StepAdjustmentMode { none, simple, plan_inversion };
/// "none", "simple" or "plan_inversion".
std::string to_string(StepAdjustmentMode mode);

/// Variant and parameters of the ICP controller.
struct IcpControllerOptions {
  bool angular_momentum = false;  ///< κ free (CMP may leave the support polygon), else κ = 0
  SpeedUpMode speed_up = SpeedUpMode::none;
  StepAdjustmentMode step_adjustment = StepAdjustmentMode::none;
  int adjusted_steps = 1;             ///< plan inversion: steps adjusted at once (N of 3.19)
  double simple_safety_factor = 1.0;  ///< simple adjustment: γ scale (3.29)
  double min_swing_time = 0.6;        ///< no speed-up makes a swing shorter [s]
  bool use_slack = true;              ///< η of 3.34; false: the variant without it
  double cop_shrink = 0.005;          ///< CoP polygon shrunk by this (3.44) [m]
  /// CMP polygon expansion (3.45) [m]; negative: the robot's margin (cmp_margin for the simple
  /// model and no adjustment, cmp_margin_plan_inversion for plan inversion).
  double cmp_expand = -1.0;
  wbc::FeedbackWeights weights;
  wbc::SwingDescentSettings descent;  ///< optimization-based speed-up settings
  double speed_up_weight = 1.0;       ///< R_t of 3.48 [1/s²]
  /// Throws std::invalid_argument ("FIELD: expected ..., got ...").
  void validate() const;
  /// A short name of the variant, e.g. "icp[am,speedup=dynamics,steps=plan_inversion]".
  std::string variant_name() const;
};

/// A new ICP controller for the plan and robot (the planner is built at reset()).
std::unique_ptr<WalkingController> make_icp_controller(const IcpControllerOptions& options);

}  // namespace fmpc::experiments
