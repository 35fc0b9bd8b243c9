#pragma once
// Internal: the DCM accelerations of the chapter 2 MPC minimized out of the cost by a backward
// square-root Riccati sweep (orthogonal transformations only), so the cost over the steps comes
// out as weighted residuals ½‖R p + g‖² + ½ρ² per axis instead of an expanded quadratic.

#include <Eigen/Dense>

#include "fmpc/dynamics/time_varying_dcm.hpp"

namespace fmpc::mpc::detail {

/// Triangularizes `a` in place by Householder reflections from the left (a = Q R, R kept, Q
/// dropped). Every column's norm and every inner product of columns is preserved, so for a
/// stacked residual matrix the minimum over leading columns is read off the triangle.
/// Allocates nothing.
void triangularize(Eigen::Ref<Eigen::MatrixXd> a);

/// Data of one axis-independent sweep: the per-sample cost of 2.35 (Appendix B reading, ERRATA
/// 2.25 vs 2.50) with square-root weights.
struct SweepData {
  int samples = 0;                      ///< N
  int steps = 0;                        ///< m
  double dt = 0.0;                      ///< Δt of the zero-order hold (2.17)
  const dynamics::OmegaSamples* omega;  ///< k = 0..N read (C_k of 2.18); may be longer
  const Eigen::MatrixXd* vrp_steps;     ///< rows k = 0..N read, m columns (2.16)
  const Eigen::MatrixXd* vrp_const;     ///< rows k = 0..N read, 2 columns
  Eigen::Vector2d dcm_final = Eigen::Vector2d::Zero();
  /// ξ_f's dependence on the steps (m entries, both axes; PreviewWindow::sliding), or null.
  const Eigen::VectorXd* dcm_final_steps = nullptr;
  double sqrt_q_f = 0.0;   ///< √Q_f
  double sqrt_q_v = 0.0;   ///< √(Q_v, times Δt for the integral reading)
  double sqrt_q_xi = 0.0;  ///< √Q_ξ (same)
  double sqrt_r_xi = 0.0;  ///< √R_ξ (same)
};

/// Result of the sweep. Column layout of the value factor and of the gains: [ξ, ξ', p_1..p_m,
/// c_x, c_y] where c_x, c_y are the constant columns of the x and y axes (an axis uses its own
/// constant column with coefficient 1 and the other with 0).
struct SweepResult {
  /// Row k: [r_uu, r_u(ξ), r_u(ξ'), r_u(p), r_u(c_x), r_u(c_y)], the optimal acceleration is
  /// u_k = −(r_u · [s_k; p; e_axis]) / r_uu.
  Eigen::MatrixXd feedback;  ///< rows 0..N-1 written (kept when it has more), m + 5 columns
  /// V_0(s_0, p) = ½‖value0 · [s_0; p; e_axis]‖²: the minimum over every acceleration.
  Eigen::MatrixXd value0;  ///< (m + 4) x (m + 4), upper triangular
};

/// Backward sweep k = N-1..0 of V_k(s) = stage_k(s) + min_u [½R_ξu² + V_{k+1}(A s + B u)],
/// V_N = terminal (Q_f) + stage N, each V_k kept as a triangular factor. Workspace `stage` of
/// (m + 7) x (m + 5) is reused (no allocation once sized). Returns false when an acceleration
/// has no positive weight (r_uu = 0).
bool square_root_sweep(const SweepData& data, SweepResult& out, Eigen::MatrixXd& stage);

}  // namespace fmpc::mpc::detail
