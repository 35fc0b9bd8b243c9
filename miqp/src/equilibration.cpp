#include "equilibration.hpp"

#include <algorithm>
#include <cmath>

namespace fmpc::miqp::detail {

namespace {

constexpr double kMinScaling = 1e-4;
constexpr double kMaxScaling = 1e4;

/// Clarabel's limit_scaling: tiny norms (empty or zero columns) are left unscaled, huge ones
/// are capped, so one pass never scales by more than 1e4.
double limit(double v) {
  if (!(v >= kMinScaling)) return 1.0;
  return std::min(v, kMaxScaling);
}

void scale_matrix(SparseMatrix& M, const Eigen::VectorXd& left, const Eigen::VectorXd& right) {
  for (int j = 0; j < M.outerSize(); ++j) {
    for (SparseMatrix::InnerIterator it(M, j); it; ++it) {
      it.valueRef() *= left[it.row()] * right[j];
    }
  }
}

}  // namespace

void ruiz_equilibrate(SparseMatrix& P, Eigen::VectorXd& q, SparseMatrix& A, Eigen::VectorXd& b,
                      const std::vector<ConeBlock>& cones, int iterations, Equilibration& eq) {
  const int n = static_cast<int>(q.size());
  const int m = static_cast<int>(b.size());
  eq.D.setOnes(n);
  eq.E.setOnes(m);
  eq.c = 1.0;
  Eigen::VectorXd& dcol = eq.dcol;
  Eigen::VectorXd& erow = eq.erow;
  dcol.resize(n);
  erow.resize(m);
  for (int it = 0; it < iterations; ++it) {
    // Infinity norms of the columns of [P Aᵀ; A 0]: first n from P and A, last m from rows of A.
    dcol.setZero();
    erow.setZero();
    for (int j = 0; j < n; ++j) {
      for (SparseMatrix::InnerIterator e(P, j); e; ++e) {
        dcol[j] = std::max(dcol[j], std::abs(e.value()));
      }
      for (SparseMatrix::InnerIterator e(A, j); e; ++e) {
        const double v = std::abs(e.value());
        dcol[j] = std::max(dcol[j], v);
        erow[e.row()] = std::max(erow[e.row()], v);
      }
    }
    for (int j = 0; j < n; ++j) dcol[j] = 1.0 / std::sqrt(limit(dcol[j]));
    for (int i = 0; i < m; ++i) erow[i] = 1.0 / std::sqrt(limit(erow[i]));
    // Cone-aware: a second-order cone stays a cone only under a uniform scaling of its rows.
    for (const ConeBlock& blk : cones) {
      if (blk.type != ConeType::second_order) continue;
      const double mean = erow.segment(blk.offset, blk.dim).mean();
      erow.segment(blk.offset, blk.dim).setConstant(mean);
    }
    scale_matrix(P, dcol, dcol);
    scale_matrix(A, erow, dcol);
    q.array() *= dcol.array();
    b.array() *= erow.array();
    eq.D.array() *= dcol.array();
    eq.E.array() *= erow.array();
  }
  if (iterations > 0) {
    // Cost scaling (Clarabel): bring the objective's scale near one.
    double pnorm = 0.0;
    if (n > 0) {
      for (int j = 0; j < n; ++j) {
        double cn = 0.0;
        for (SparseMatrix::InnerIterator e(P, j); e; ++e) cn = std::max(cn, std::abs(e.value()));
        pnorm += cn;
      }
      pnorm /= n;
    }
    const double qnorm = (n > 0) ? q.lpNorm<Eigen::Infinity>() : 0.0;
    const double c = 1.0 / limit(std::max(pnorm, qnorm));
    P *= c;
    q *= c;
    eq.c = c;
  }
}

}  // namespace fmpc::miqp::detail
