#pragma once
/// @file icp_controller.hpp
/// The chapter 3 ICP feedback controllers as closed-loop `dynamics::WalkingController`s: the
/// heel/toe ICP planner, the feedback QP (IcpFeedbackQp, 3.30-3.46) with its variants (angular
/// momentum, step adjustment by the simple model or plan inversion), and the swing speed-up
/// (dynamics-based 3.10-3.13, or optimization-based 3.47-3.51). docs/closed_loop.md.

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/dynamics/walking_controller.hpp"
#include "fmpc/reachability/terrain.hpp"
#include "fmpc/wbc/feedback_input.hpp"
#include "fmpc/wbc/feedback_qp.hpp"
#include "fmpc/wbc/plan_inversion.hpp"
#include "fmpc/wbc/swing_descent.hpp"

namespace fmpc::wbc {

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
  /// No speed-up moves the touchdown closer than this to now [s]: 0 lets it land at once (the
  /// reduced-order simulator places the foot at the commanded time); a real swing foot needs
  /// time to come down (the rigid body's default is the whole-body controller's shortest
  /// re-timed swing, 0.05 s).
  double speed_up_notice = 0.0;
  bool use_slack = true;      ///< η of 3.34; false: the variant without it
  double cop_shrink = 0.005;  ///< CoP polygon shrunk by this (3.44) [m]
  /// CMP polygon expansion (3.45) [m]; negative: the robot's margin (cmp_margin for the simple
  /// model and no adjustment, cmp_margin_plan_inversion for plan inversion).
  double cmp_expand = -1.0;
  FeedbackWeights weights;
  SwingDescentSettings descent;  ///< optimization-based speed-up settings
  double speed_up_weight = 1.0;  ///< R_t of 3.48 [1/s²]
  /// Throws std::invalid_argument ("FIELD: expected ..., got ...").
  void validate() const;
  /// A short name of the variant, e.g. "icp[am,speedup=dynamics,steps=plan_inversion]".
  std::string variant_name() const;
};

/// Calls around the tick's feedback QP solve, for benchmarks that time the QP alone or hand it
/// to peer solvers. They never change what the controller computes.
struct IcpQpHooks {
  std::function<void()> before_solve;
  std::function<void(const IcpFeedbackQp& qp, const FeedbackOutput& output)> after_solve;
};

/// The ICP feedback controller: IcpPlanner reference, IcpFeedbackQp per tick, step adjustment
/// and swing speed-up as the options say. The planner is built at reset().
class IcpWalkingController final : public dynamics::WalkingController {
 public:
  /// `terrain`, when given, sets the height of each commanded foothold (the ground under the
  /// adjusted target); without it a target keeps its planned step's height. Throws
  /// std::invalid_argument on invalid options.
  explicit IcpWalkingController(const IcpControllerOptions& options,
                                std::optional<reachability::Terrain> terrain = std::nullopt);

  std::string name() const override { return options_.variant_name(); }
  /// plan_time_shift, step_target_x/y, touchdown_time, delta_x/y, kappa_x/y, eta_x/y,
  /// qp_iterations.
  std::vector<std::string> extra_columns() const override;
  void reset(const dynamics::ControllerContext& context) override;
  dynamics::WalkingCommand tick(const dynamics::WalkingObservation& observation) override;

  /// Hooks around the main QP solve of every tick (kept across resets).
  void set_qp_hooks(IcpQpHooks hooks) { hooks_ = std::move(hooks); }
  const IcpControllerOptions& options() const { return options_; }

 private:
  double nominal_swing(std::size_t i) const;
  void rebuild();
  void set_regions(const dynamics::WalkingObservation& obs, std::size_t i);
  void build_input(double tau, std::size_t i, const Eigen::Vector2d& xi, FeedbackInput& in);
  void dynamics_speed_up(const dynamics::WalkingObservation& obs, std::size_t i);
  void optimization_speed_up(const dynamics::WalkingObservation& obs, std::size_t i);

  IcpControllerOptions options_;
  std::optional<reachability::Terrain> terrain_;
  IcpQpHooks hooks_;
  dynamics::RobotDescription robot_;
  dynamics::FootstepPlan plan_;
  dynamics::IcpPlannerSettings settings_;
  Eigen::Vector2d initial_dcm_ = Eigen::Vector2d::Zero();
  std::optional<dynamics::IcpPlanner> planner_;
  std::optional<PlanInversion> inversion_;
  std::optional<IcpFeedbackQp> qp_;
  std::optional<IcpFeedbackQp> candidate_qp_;
  std::optional<SwingTimeDescent> descent_;
  FeedbackInput input_;
  FeedbackInput candidate_input_;
  StepAdjustmentMap map_;
  double cmp_expand_ = 0.0;
  double shift_ = 0.0;  // plan time minus simulated time (speed-ups advance the plan)
  double swing_shift_base_ = 0.0;
  double swing_real_start_ = 0.0;
  std::size_t steps_seen_ = 0;
  std::size_t swing_index_ = std::numeric_limits<std::size_t>::max();
};

/// A new ICP controller (see IcpWalkingController).
std::unique_ptr<dynamics::WalkingController> make_icp_controller(
    const IcpControllerOptions& options,
    std::optional<reachability::Terrain> terrain = std::nullopt);

}  // namespace fmpc::wbc
