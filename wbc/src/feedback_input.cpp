#include "fmpc/wbc/feedback_input.hpp"

#include <algorithm>
#include <stdexcept>

#include "fmpc/wbc/simple_adjustment.hpp"

namespace fmpc::wbc {

std::string to_string(StepAdjustmentModel model) {
  switch (model) {
    case StepAdjustmentModel::simple:
      return "simple";
    case StepAdjustmentModel::plan_inversion:
      return "plan_inversion";
  }
  return "unknown";
}

std::size_t upcoming_step(const dynamics::IcpPlanner& planner, double t) {
  // Step i touches down at transfer_start(i + 1).
  const std::size_t n = planner.step_count();
  for (std::size_t i = 0; i < n; ++i) {
    if (t < planner.transfer_start(i + 1)) return i;
  }
  return n;
}

void plan_inversion_input(const PlanInversion& inversion, const dynamics::IcpPlanner& planner,
                          double t, std::size_t first, std::size_t count,
                          const Eigen::Vector2d& dcm, StepAdjustmentMap& scratch,
                          FeedbackInput& out) {
  inversion.map(t, first, count, scratch);
  const dynamics::IcpSample ref = planner.sample(t);
  out.dcm = dcm;
  out.cmp_ref = ref.cmp;
  out.gamma = scratch.gamma;
  out.b = scratch.b;
  out.nominal_steps.resize(static_cast<Eigen::Index>(count), 2);
  for (std::size_t i = 0; i < count; ++i) {
    out.nominal_steps.row(static_cast<Eigen::Index>(i)) =
        inversion.step_position(first + i).transpose();
  }
}

void simple_input(const dynamics::IcpPlanner& planner, const Eigen::Vector2d& nominal_step,
                  double t, double safety_factor, const Eigen::Vector2d& dcm, FeedbackInput& out) {
  const std::size_t i = upcoming_step(planner, t);
  const std::size_t n = planner.step_count();
  if (i >= n) {
    throw std::invalid_argument("simple_input: expected a step left at t = " + std::to_string(t) +
                                ", got none (plan of " + std::to_string(n) + " steps)");
  }
  SimpleAdjustmentInput in;
  in.omega = planner.settings().omega;
  in.remaining_swing = std::max(0.0, planner.transfer_start(i + 1) - t);
  // α_DS T_DS is the planner's own initial part of the next transfer (to the next corner).
  in.next_transfer = i + 1 < n ? planner.step_durations(i + 1).initial_transfer
                               : planner.final_transfer_durations()[0];
  in.transfer_split = 1.0;
  in.safety_factor = safety_factor;
  const dynamics::IcpSample ref = planner.sample(t);
  const double gamma = simple_step_multiplier(in);
  out.dcm = dcm;
  out.cmp_ref = ref.cmp;
  out.gamma.resize(1);
  out.gamma[0] = gamma;
  out.b = ref.dcm - gamma * nominal_step;  // 3.29
  out.nominal_steps.resize(1, 2);
  out.nominal_steps.row(0) = nominal_step.transpose();
}

}  // namespace fmpc::wbc
