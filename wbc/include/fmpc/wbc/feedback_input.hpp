#pragma once
/// @file feedback_input.hpp
/// Per-tick glue from the ICP planner to the feedback QP's input: the reference CMP, the
/// upcoming step(s) and the affine map ξ_r = Σ Γ_i r_f,i + b from either step-adjustment model
/// (plan inversion 3.19 or simple 3.28).

#include <cstddef>
#include <string>

#include <Eigen/Core>

#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/wbc/feedback_qp.hpp"
#include "fmpc/wbc/plan_inversion.hpp"

namespace fmpc::wbc {

/// Which step-adjustment model maps the steps to the ICP reference.
enum class StepAdjustmentModel { simple, plan_inversion };

/// "simple" or "plan_inversion".
std::string to_string(StepAdjustmentModel model);

/// Index of the next step that has not touched down at time t (step_count() after the last).
std::size_t upcoming_step(const dynamics::IcpPlanner& planner, double t);

/// Plan-inversion input for steps [first, first + count) at time t with measured ICP `dcm`;
/// `scratch.gamma` and `out` keep their storage (no allocation once sized).
void plan_inversion_input(const PlanInversion& inversion, const dynamics::IcpPlanner& planner,
                          double t, std::size_t first, std::size_t count,
                          const Eigen::Vector2d& dcm, StepAdjustmentMap& scratch,
                          FeedbackInput& out);

/// Simple-adjustment input for the upcoming step at time t: T_r is the time to its touchdown,
/// α_DS T_DS the planner's initial part of the following transfer (of the final transfer after
/// the last step), so the corner is the planner's own. Throws std::invalid_argument when no step is
/// left.
void simple_input(const dynamics::IcpPlanner& planner, const Eigen::Vector2d& nominal_step,
                  double t, double safety_factor, const Eigen::Vector2d& dcm, FeedbackInput& out);

}  // namespace fmpc::wbc
