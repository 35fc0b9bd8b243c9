#pragma once
/// @file result.hpp
/// What every convex solver (interior point, active set, Ipopt adapter) returns.

#include <Eigen/Dense>

#include "fmpc/miqp/status.hpp"

namespace fmpc::miqp {

/// Iteration statistics of a convex solve; residuals are measured on the original (unscaled)
/// problem in the infinity norm.
struct SolveInfo {
  int iterations = 0;
  double objective = 0.0;        ///< ½xᵀPx + qᵀx + r at the returned x
  double dual_objective = 0.0;   ///< -½xᵀPx - bᵀz + r (when a dual is available)
  double primal_residual = 0.0;  ///< ‖Ax + s - b‖∞ (bounds included)
  double dual_residual = 0.0;    ///< ‖Px + q + Aᵀz + y‖∞
  double duality_gap = 0.0;      ///< |primal objective - dual objective|
  double setup_time_s = 0.0;
  double solve_time_s = 0.0;
  int refinement_steps = 0;  ///< iterative refinement steps in total (IPM)
  double static_regularization = 0.0;
  int dynamic_regularizations = 0;  ///< pivots bumped by dynamic regularization (IPM)
};

/// Primal-dual solution. Stationarity reads Px + q + Aᵀz + y = 0 with z ∈ K* and y the
/// multipliers of the variable bounds (y_i > 0 at an active upper bound, < 0 at a lower one).
/// For primal_infeasible, z holds the certificate (Aᵀz + y = 0, bᵀz + bound terms < 0);
/// for dual_infeasible, x holds the certificate (Px = 0, qᵀx < 0, Ax ∈ -K direction).
struct Result {
  Status status = Status::numerical_error;
  Eigen::VectorXd x;  ///< n
  Eigen::VectorXd y;  ///< n, bound multipliers (zero when the problem has no bounds)
  Eigen::VectorXd z;  ///< m, cone duals
  Eigen::VectorXd s;  ///< m, slacks b - Ax
  SolveInfo info;
};

}  // namespace fmpc::miqp
