#pragma once
/// @file equilibration.hpp
/// Private: modified Ruiz equilibration of the KKT matrix [P Aᵀ; A 0] (Ruiz 2001, "A scaling
/// algorithm to equilibrate both rows and columns norms in matrices"; as used by OSQP and
/// Clarabel), cone-aware: the rows of one second-order cone share one scaling factor.

#include <Eigen/Dense>
#include <vector>

#include "cones.hpp"
#include "fmpc/miqp/problem.hpp"

namespace fmpc::miqp::detail {

/// Scaled data P̃ = c D P D, q̃ = c D q, Ã = E A D, b̃ = E b; the original variables are
/// x = D x̃, s = E⁻¹ s̃, z = E z̃ / c.
struct Equilibration {
  Eigen::VectorXd D;           ///< n, column scaling
  Eigen::VectorXd E;           ///< m, row scaling
  double c = 1.0;              ///< cost scaling
  Eigen::VectorXd dcol, erow;  ///< one pass's factors (scratch, kept to reuse its storage)
};

/// Scales P (full symmetric), q, A and b in place and writes the scaling into `eq`, whose
/// vectors are reused (no allocation when their sizes are unchanged). With iterations == 0 the
/// scaling is identity.
void ruiz_equilibrate(SparseMatrix& P, Eigen::VectorXd& q, SparseMatrix& A, Eigen::VectorXd& b,
                      const std::vector<ConeBlock>& cones, int iterations, Equilibration& eq);

}  // namespace fmpc::miqp::detail
