#pragma once
/// @file polish.hpp
/// Optional exact-rotation polish of an MPC solution: the MIQCP with the piecewise sin/cos
/// (2.36, 2.37) replaced by the exact c = cos θ, s = sin θ, solved as a small nonlinear program
/// by Ipopt (our own TNLP here: the miqp Ipopt adapter takes convex conic problems only and
/// cannot express the trigonometric equalities), started at the MIQCP solution. Every row of the
/// MIQCP without a binary coefficient is kept (reach cones 2.38, regions, bounds); the rows with
/// binaries (the big-M segment rows) are dropped and the binaries removed. The result says how
/// far the piecewise approximation moved the optimum. Local: Ipopt finds a KKT point near the
/// start, which is the point of a polish.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "fmpc/mpc/mpc_problem.hpp"

namespace fmpc::mpc {

struct PolishSettings {
  double tol = 1e-9;
  int max_iterations = 500;
};

struct PolishResult {
  bool success = false;  ///< Ipopt converged (Solve_Succeeded or Solved_To_Acceptable_Level)
  std::string status;    ///< Ipopt's return status
  int iterations = 0;
  double objective_piecewise = 0.0;  ///< MIQCP objective at its solution
  double objective_exact = 0.0;      ///< objective of the polished point
  std::vector<Eigen::Vector2d> steps;
  std::vector<double> yaws;
  double max_step_change = 0.0;  ///< max over window steps of ‖p_exact − p_piecewise‖ [m]
  double max_yaw_change = 0.0;   ///< [rad]
  double max_trig_error_before = 0.0;  ///< max |c − cos θ|, |s − sin θ| at the MIQCP solution
  double max_trig_error_after = 0.0;
  double max_cone_violation = 0.0;  ///< worst violation of the kept rows at the polished point
  Eigen::VectorXd x;                ///< full decision vector (binaries as in the MIQCP solution)
};

/// Polishes `solution` (an optimal solution of `mpc`). Throws std::invalid_argument when the
/// solution vector does not match the problem.
PolishResult polish_exact_rotation(const MpcProblem& mpc, const MpcSolution& solution,
                                   const PolishSettings& settings = {});

}  // namespace fmpc::mpc
