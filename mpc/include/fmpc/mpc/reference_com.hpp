#pragma once
/// @file reference_com.hpp
/// The continuous CoM the chapter 2 MPC plans toward on an undisturbed plan: the step-defined
/// CoP/VRP reference of 2.16 (the stance foot's CoP point held through each swing, a quintic
/// minimum-jerk blend across each transfer, from and to the feet midpoints), its reverse-time DCM
/// (2.8 with ω constant, integrated backward from rest at the end of the plan, the continuous
/// counterpart of the Heun reference of 2.22 that fixes the window's ξ_f), and the CoM of
/// x' = ω(ξ − x) from rest at the start. Every phase is integrated in closed form (the VRP is a
/// polynomial in time on each phase), so the touchdown CoM is a smooth function of the phase
/// durations: the f of 4.15 for the MPC's own reference (docs/step_timing.md).

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"

namespace fmpc::mpc {

/// The MPC's reference VRP, DCM and CoM of a whole plan (constant ω).
class ReferenceCom {
 public:
  /// ω = sqrt(g / robot.com_height); `cop_inward_offset` as MpcOptions. Throws
  /// std::invalid_argument for an invalid plan or robot.
  ReferenceCom(const dynamics::FootstepPlan& plan, const dynamics::RobotDescription& robot,
               double cop_inward_offset = 0.02);

  double omega() const { return omega_; }
  /// VRP reference at t (the plan's nominal y_s of 2.16; constant before 0 and after the end).
  Eigen::Vector2d vrp(double t) const;
  /// Reverse-time DCM at t (bounded solution of ξ' = ω(ξ − y) resting at the end).
  Eigen::Vector2d dcm(double t) const;
  /// CoM at t, from rest at the start midpoint at t = 0 (t is clamped to >= 0).
  Eigen::Vector2d com(double t) const;

 private:
  // One phase: y(t) = from + (to − from) s((t − begin) / duration), s the minimum-jerk blend
  // (s ≡ 1 when from == to is a hold).
  struct Segment {
    double begin = 0.0, duration = 0.0;
    Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();
    bool blend = false;
    Eigen::Vector2d dcm_end = Eigen::Vector2d::Zero();    // ξ at the end of the phase
    Eigen::Vector2d com_begin = Eigen::Vector2d::Zero();  // x at its start
  };
  std::size_t segment_at(double t) const;
  // k-th time derivative of y on a segment at t (k = 0..5).
  Eigen::Vector2d vrp_derivative(const Segment& s, double t, int k) const;
  // Particular polynomial solutions on a segment: ξ_p = Σ y^(k)/ω^k, x_p = y + y''/ω² + y''''/ω⁴.
  Eigen::Vector2d dcm_particular(const Segment& s, double t) const;
  Eigen::Vector2d com_particular(const Segment& s, double t) const;
  Eigen::Vector2d dcm_on(const Segment& s, double t) const;
  Eigen::Vector2d com_on(const Segment& s, double t) const;

  double omega_ = 0.0;
  Eigen::Vector2d start_ = Eigen::Vector2d::Zero(), rest_ = Eigen::Vector2d::Zero();
  std::vector<Segment> segments_;
};

/// Time of the touchdown of `step` (end of its swing) in the plan's timeline.
double touchdown_time(const dynamics::FootstepPlan& plan, std::size_t step);

}  // namespace fmpc::mpc
