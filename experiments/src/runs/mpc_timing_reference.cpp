#include "fmpc/experiments/mpc_timing_reference.hpp"

#include <cmath>

namespace fmpc::experiments {

Eigen::VectorXd plan_extended_timing(const dynamics::FootstepPlan& plan) {
  const std::size_t n = plan.steps.size();
  Eigen::VectorXd T(static_cast<Eigen::Index>(4 * n + 2));
  auto pair = [&](std::size_t at, double total, double split) {
    const double share = std::isnan(split) ? 0.5 : split;
    T[static_cast<Eigen::Index>(at)] = share * total;
    T[static_cast<Eigen::Index>(at + 1)] = (1.0 - share) * total;
  };
  for (std::size_t i = 0; i < n; ++i) {
    pair(4 * i, plan.steps[i].transfer_time, plan.steps[i].transfer_split);
    pair(4 * i + 2, plan.steps[i].swing_time, plan.steps[i].swing_split);
  }
  pair(4 * n, plan.final_transfer_time, plan.final_transfer_split);
  return T;
}

MpcTimingReference::MpcTimingReference(const dynamics::FootstepPlan& plan,
                                       const dynamics::RobotDescription& robot,
                                       double cop_inward_offset)
    : plan_(plan), timed_(plan), robot_(robot), offset_(cop_inward_offset) {
  plan_.validate();
  set_timing(plan_extended_timing(plan_));
}

void MpcTimingReference::set_timing(const Eigen::VectorXd& timing) {
  timed_ = wbc::plan_with_timing(plan_, timing);
  timing_ = timing;
  reference_.emplace(timed_, robot_, offset_);
}

Eigen::Vector2d MpcTimingReference::touchdown_com(std::size_t step) const {
  return reference_->com(mpc::touchdown_time(timed_, step));
}

}  // namespace fmpc::experiments
