// Square-root Riccati elimination of the DCM accelerations (dissertation 2.17-2.18, 2.35 with
// Appendix B's reading): a least-squares problem in (u, p) reduced to one in p by Householder
// transformations, one small block per sample.
#include "square_root_cost.hpp"

#include <array>
#include <cmath>

namespace fmpc::mpc::detail {

void triangularize(Eigen::Ref<Eigen::MatrixXd> a) {
  const Eigen::Index rows = a.rows();
  const Eigen::Index cols = a.cols();
  const Eigen::Index pivots = std::min(rows, cols);
  // Rows below the pivot that are nonzero in the pivot column: the reflection touches only
  // those (the sweep's blocks are mostly triangular already, so most columns have two or three).
  constexpr int kMaxRows = 64;
  if (rows > kMaxRows) {
    for (Eigen::Index j = 0; j < pivots; ++j) {
      const double norm = a.col(j).tail(rows - j).norm();
      if (norm == 0.0) continue;
      // v = x − α e_1 with α = −sign(x_0)‖x‖ (no cancellation in v_0), kept in the column.
      const double alpha = a(j, j) > 0.0 ? -norm : norm;
      a(j, j) -= alpha;
      const double vv = a.col(j).tail(rows - j).squaredNorm();
      for (Eigen::Index c = j + 1; c < cols; ++c) {
        const double d = a.col(j).tail(rows - j).dot(a.col(c).tail(rows - j));
        a.col(c).tail(rows - j) -= (2.0 * d / vv) * a.col(j).tail(rows - j);
      }
      a(j, j) = alpha;
      a.col(j).tail(rows - j - 1).setZero();
    }
    return;
  }
  std::array<Eigen::Index, kMaxRows> idx{};
  for (Eigen::Index j = 0; j < pivots; ++j) {
    int k = 0;
    idx[k++] = j;
    double sq = a(j, j) * a(j, j);
    for (Eigen::Index i = j + 1; i < rows; ++i) {
      if (a(i, j) != 0.0) {
        idx[k++] = i;
        sq += a(i, j) * a(i, j);
      }
    }
    if (k == 1) continue;  // nothing below the pivot
    const double norm = std::sqrt(sq);
    const double alpha = a(j, j) > 0.0 ? -norm : norm;
    a(j, j) -= alpha;
    double vv = 0.0;
    for (int r = 0; r < k; ++r) vv += a(idx[r], j) * a(idx[r], j);
    for (Eigen::Index c = j + 1; c < cols; ++c) {
      double d = 0.0;
      for (int r = 0; r < k; ++r) d += a(idx[r], j) * a(idx[r], c);
      const double f = 2.0 * d / vv;
      for (int r = 0; r < k; ++r) a(idx[r], c) -= f * a(idx[r], j);
    }
    a(j, j) = alpha;
    for (int r = 1; r < k; ++r) a(idx[r], j) = 0.0;
  }
}

bool square_root_sweep(const SweepData& d, SweepResult& out, Eigen::MatrixXd& stage) {
  const int N = d.samples;
  const int m = d.steps;
  const int nv = m + 4;  // value factor columns [ξ, ξ', p, c_x, c_y]
  const int nc = m + 5;  // stage columns [u, ξ, ξ', p, c_x, c_y]
  const int nr = m + 7;  // u row, value rows, VRP row, DCM velocity row
  // Rows past N (kept from a larger window) keep their storage and are not written.
  if (out.feedback.rows() < N || out.feedback.cols() != nc) out.feedback.resize(N, nc);
  out.value0.setZero(nv, nv);
  stage.resize(nr, nc);
  const Eigen::MatrixXd& a_steps = *d.vrp_steps;
  const Eigen::MatrixXd& a_const = *d.vrp_const;
  // Residual rows of sample k on [ξ, ξ', p, c_x, c_y] written into `dst` (a row block of width
  // nv): the VRP against the step reference (2.16, 2.18) and the DCM velocity.
  auto stage_rows = [&](int k, Eigen::Ref<Eigen::MatrixXd> dst) {
    const double w = d.omega->omega[k];
    const double cv = -w / (w * w - d.omega->omega_dot[k]);  // C_k = [1, cv] (2.18)
    dst.setZero();
    dst(0, 0) = d.sqrt_q_v;
    dst(0, 1) = d.sqrt_q_v * cv;
    dst.row(0).segment(2, m) = -d.sqrt_q_v * a_steps.row(k);
    dst(0, 2 + m) = -d.sqrt_q_v * a_const(k, 0);
    dst(0, 3 + m) = -d.sqrt_q_v * a_const(k, 1);
    dst(1, 1) = d.sqrt_q_xi;
  };
  // V_N: the terminal DCM against ξ_f (Q_f) and the sample-N residuals; the value factor is
  // kept in rows 1..nv of the stage workspace, columns 1..nv.
  stage.setZero();
  Eigen::Block<Eigen::MatrixXd> value = stage.block(1, 1, nv, nv);
  value(0, 0) = d.sqrt_q_f;
  value(0, 2 + m) = -d.sqrt_q_f * d.dcm_final.x();
  value(0, 3 + m) = -d.sqrt_q_f * d.dcm_final.y();
  if (d.dcm_final_steps != nullptr)
    value.row(0).segment(2, m) = -d.sqrt_q_f * d.dcm_final_steps->transpose();
  stage_rows(N, value.middleRows(1, 2));
  const double dt = d.dt;
  for (int k = N - 1; k >= 0; --k) {
    // V_{k+1}(A s + B u) with A = [1 Δt; 0 1], B = [Δt²/2; Δt] (2.17): the value factor's
    // state columns F = [f_ξ, f_ξ'] become F B on u and F A on s.
    for (int r = 1; r <= nv; ++r) {
      const double f0 = stage(r, 1);
      const double f1 = stage(r, 2);
      stage(r, 0) = 0.5 * dt * dt * f0 + dt * f1;
      stage(r, 2) = dt * f0 + f1;
    }
    stage.row(0).setZero();
    stage(0, 0) = d.sqrt_r_xi;
    if (k >= 1) {
      stage_rows(k, stage.block(nv + 1, 1, 2, nv));
      stage.block(nv + 1, 0, 2, 1).setZero();
    } else {
      stage.bottomRows(2).setZero();
    }
    triangularize(stage);
    if (!(std::abs(stage(0, 0)) > 0.0)) return false;
    out.feedback.row(k) = stage.row(0);
    // Rows 1..nv (now upper triangular in columns 1..nv) are V_k; the rows below are zero.
  }
  out.value0 = stage.block(1, 1, nv, nv);
  return true;
}

}  // namespace fmpc::mpc::detail
