#pragma once
/// @file plan_inversion.hpp
/// Plan-inversion step adjustment (dissertation 3.4.1, eqs. 3.14-3.21): the ICP reference of the
/// heel/toe CMP planner (dynamics::IcpPlanner) written as an affine function of the upcoming
/// step positions, ξ_r(t) = Σ_i Γ_i r_f,i + b. The corner-point multipliers are those of
/// Algorithm 1 (each corner is γ_f ξ_f + Σ_k γ_k r_cmp,k, 3.14), the spline boundary values are
/// linear in the corners and the CMPs (A_F, B_T,0, B_H,0 of 3.17), and the cubic Hermite
/// weights are C_ξ(t) of 3.6. For a fixed foot yaw each CMP moves with its foot (3.15), so each
/// Γ_i is a scalar times the 2x2 identity.

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"

namespace fmpc::wbc {

/// ξ_r = Σ_i gamma[i] · r_f,(first_step + i) + b (3.19-3.21); gamma has one scalar per step.
struct StepAdjustmentMap {
  Eigen::VectorXd gamma;                        ///< Γ_i (each multiplies the 2x2 identity)
  Eigen::Vector2d b = Eigen::Vector2d::Zero();  ///< constant part (3.21)
};

/// The affine map from step positions to the planner's ICP reference (3.14-3.21).
class PlanInversion {
 public:
  /// Copies the timing, CMPs and foot ownership from a planner built on `plan`.
  PlanInversion(const dynamics::FootstepPlan& plan, const dynamics::IcpPlanner& planner);

  /// Γ and b at time t for steps [first_step, first_step + count); steps outside the range are
  /// held at their plan positions and go into b. No heap allocation if `out.gamma` already has
  /// size `count`. Throws std::invalid_argument for a range beyond the plan.
  void map(double t, std::size_t first_step, std::size_t count, StepAdjustmentMap& out) const;
  /// As above, returning a new map.
  StepAdjustmentMap map(double t, std::size_t first_step, std::size_t count) const;

  /// Number of steps of the plan.
  std::size_t step_count() const { return steps_xy_.size(); }
  /// Plan (nominal) position of step i (x, y).
  const Eigen::Vector2d& step_position(std::size_t i) const { return steps_xy_.at(i); }

 private:
  // A source is a hold CMP (index < holds) or the final resting ICP (index = holds).
  struct Source {
    int owners[2] = {-1, -1};  // step indices whose landing moves this source (-1: initial foot)
    double owner_weight[2] = {1.0, 0.0};
    Eigen::Vector2d fixed = Eigen::Vector2d::Zero();  // source value minus weighted owner feet
  };
  struct Accumulator;
  void add_source(std::size_t s, double w, Accumulator& acc) const;
  void add_corner(std::size_t j, double w, Accumulator& acc) const;
  void add_on_hold(std::size_t j, double t, double w_pos, double w_vel, Accumulator& acc) const;

  double omega_ = 0.0;
  std::vector<double> hold_start_;  // 2n + 1 entries (the last one: the final rest)
  std::vector<Source> sources_;     // 2n + 1 entries
  std::vector<Eigen::Vector2d> steps_xy_;
  std::vector<dynamics::IcpSegment> segments_;
  Eigen::Vector2d initial_dcm_ = Eigen::Vector2d::Zero();
};

}  // namespace fmpc::wbc
