#pragma once
/// @file mpc_timing_reference.hpp
/// The chapter 2 MPC's own reference (mpc::ReferenceCom) as the touchdown reference of the
/// chapter 4 timing optimization (wbc::TouchdownReference), so that `fmpc timing --reference
/// mpc` shapes the CoM the MPC plans toward instead of the heel/toe ICP planner's.

#include <cstddef>
#include <optional>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/mpc/reference_com.hpp"
#include "fmpc/wbc/step_timing.hpp"

namespace fmpc::experiments {

/// The MPC's reference CoM as a function of the extended timing vector (4.14 + the final
/// transfer). The MPC's VRP reference depends only on each phase's total duration, so the
/// heel/toe shares of a pair (T_iniDS, T_endDS) move it only through their sum; they are kept in
/// the vector (and written to plans as splits) so that the chapter's variables and costs apply
/// unchanged.
class MpcTimingReference final : public wbc::TouchdownReference {
 public:
  /// Starts from the plan's durations, each pair split by the plan's split or half and half.
  /// Throws std::invalid_argument for an invalid plan or robot.
  MpcTimingReference(const dynamics::FootstepPlan& plan, const dynamics::RobotDescription& robot,
                     double cop_inward_offset = 0.02);

  std::size_t step_count() const override { return plan_.steps.size(); }
  Eigen::VectorXd timing() const override { return timing_; }
  void set_timing(const Eigen::VectorXd& timing) override;
  Eigen::Vector2d touchdown_com(std::size_t step) const override;
  /// The plan with the current timing (wbc::plan_with_timing).
  const dynamics::FootstepPlan& plan() const { return timed_; }
  const mpc::ReferenceCom& reference() const { return *reference_; }

 private:
  dynamics::FootstepPlan plan_, timed_;
  dynamics::RobotDescription robot_;
  double offset_ = 0.02;
  Eigen::VectorXd timing_;
  std::optional<mpc::ReferenceCom> reference_;
};

/// The extended timing vector of a plan's own durations: each transfer and swing split by its
/// split (half and half when unset), the final transfer likewise.
Eigen::VectorXd plan_extended_timing(const dynamics::FootstepPlan& plan);

}  // namespace fmpc::experiments
