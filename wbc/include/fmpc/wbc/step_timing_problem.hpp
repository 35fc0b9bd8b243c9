#pragma once
/// @file step_timing_problem.hpp
/// The nonlinear timing problem of one touchdown (4.14-4.21) shared by the QP loop and the
/// NLopt solve: the selected durations, their bounds, the touchdown CoM f(T) (4.15) and its
/// central-difference gradient (4.16), and the regularization J_T + J_α (4.20, 4.21).

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "fmpc/wbc/step_timing.hpp"

namespace fmpc::wbc {

/// One touchdown's timing problem in the offsets ΔT of the selected durations from the initial
/// timing. Evaluations replan `reference` (it must outlive the problem).
class TimingProblem {
 public:
  /// Throws std::invalid_argument for a bad step index or settings.
  TimingProblem(TouchdownReference& reference, const dynamics::FootstepPlan& plan,
                const LegGeometry& leg, std::size_t step, const TimingSettings& settings);

  std::size_t step() const { return step_; }
  int size() const { return static_cast<int>(vars_.size()); }
  const std::vector<int>& variables() const { return vars_; }
  const FeasibilityRegion& region() const { return region_; }
  const Eigen::VectorXd& initial_timing() const { return T0_; }
  /// Bounds of ΔT (the segment bounds minus the initial timing; ΔT = 0 is always inside).
  const Eigen::VectorXd& lower() const { return lo_; }
  const Eigen::VectorXd& upper() const { return hi_; }
  const Eigen::Vector2d& initial_com() const { return f0_; }
  /// Δx∥,r of 4.12 at the initial timing.
  double required() const { return required_; }

  /// Signed move along the axis still needed from a touchdown CoM `f` to the edge the
  /// adjustment aims at, on the line through `f` (the e∥ of 4.24). On flat ground the edge is a
  /// straight line and this is Δx∥,r − ŝᵀ(f − f0); on uneven ground the edge curves, so a CoM
  /// that moved across the axis meets it elsewhere.
  double remaining(const Eigen::Vector2d& f) const;
  /// ∂remaining/∂f (2-vector), for gradients of constraints on `remaining`.
  Eigen::Vector2d remaining_gradient(const Eigen::Vector2d& f) const;
  /// Extended timing for the offsets.
  Eigen::VectorXd timing(const Eigen::VectorXd& dT) const;
  /// f(T0 + ΔT): the CoM at touchdown (replans).
  Eigen::Vector2d com(const Eigen::VectorXd& dT);
  /// ∂f/∂ΔT by central differences (forward next to a zero duration), 2 x size().
  Eigen::Matrix<double, 2, Eigen::Dynamic> gradient(const Eigen::VectorXd& dT);
  /// J_T + J_α = ΔTᵀ W ΔT with W = R_T I + R_α SᵀS (S: ini − end of each phase).
  const Eigen::MatrixXd& regularization() const { return W_; }
  /// Number of f evaluations so far.
  int evaluations() const { return evaluations_; }
  /// Leaves the reference at T0 + ΔT.
  void apply(const Eigen::VectorXd& dT);

 private:
  TouchdownReference* reference_;
  std::size_t step_;
  TimingSettings settings_;
  FeasibilityRegion region_;
  std::vector<int> vars_;
  Eigen::VectorXd T0_, lo_, hi_, work_;
  Eigen::MatrixXd W_;
  Eigen::Vector2d f0_ = Eigen::Vector2d::Zero();
  double required_ = 0.0;
  int evaluations_ = 0;
};

/// A result at ΔT = 0 for the problem (region, timing, CoM, bend, Δx∥,r).
TimingResult start_timing_result(const TimingProblem& problem, const LegGeometry& leg);
/// Fills timing, CoM, achieved adjustment, knee bend, objective and evaluations for ΔT and
/// leaves the planner at T0 + ΔT.
void finish_timing_result(TimingProblem& problem, const LegGeometry& leg,
                          const TimingSettings& settings, const Eigen::VectorXd& dT,
                          TimingResult& out);

}  // namespace fmpc::wbc
