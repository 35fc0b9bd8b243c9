#pragma once
/// @file kkt.hpp
/// Private: the quasi-definite KKT system of the interior point,
///
///   K = [ P + δI      Aᵀ        ]
///       [ A       -(WᵀW + δI)   ]
///
/// stored once as the upper triangle in CSC with a fixed pattern (SOC blocks of WᵀW dense),
/// factored as LDLᵀ with signed static + dynamic regularization, solved with iterative
/// refinement against the unregularized K (Clarabel, Goulart & Chen 2024, sec. 5.2-5.3).
/// Back ends: a dense LDLᵀ without pivoting (no allocation after setup) and a sparse up-looking
/// LDLᵀ over an AMD ordering and the elimination tree of SuiteSparse LDL (ldl_symbolic).

#include <Eigen/Dense>
#include <chrono>
#include <vector>

#include "cones.hpp"
#include "fmpc/miqp/problem.hpp"

namespace fmpc::miqp::detail {

/// Dense LDLᵀ of a quasi-definite matrix, no pivoting, in a fixed symmetric ordering.
///
/// The ordering puts the inequality (nonnegative / SOC) rows of the (2,2) block first, then the
/// x rows, then the equality rows: the (2,2) block of those rows is diagonal or SOC-block
/// diagonal, so eliminating them first creates no fill among them and the factorization costs
/// about m·n²/2 + n³/6 flops instead of (n + m)³/3 (any symmetric ordering of a quasi-definite
/// matrix is strongly factorizable, Vanderbei 1995, Thm 2.1).
class DenseLdl {
 public:
  /// perm[k] = original index of the k-th pivot (size dim); the first `lead` pivots form a
  /// block-diagonal leading block, seg_end[k] (k < lead) is the end of pivot k's diagonal block.
  void setup(int dim, const std::vector<int>& perm, int lead, const std::vector<int>& seg_end);
  /// Factors the symmetric matrix given by its upper-triangle CSC (values already regularized
  /// statically). Returns the number of dynamically regularized pivots, or -1 on NaN/Inf.
  int factor(const std::vector<int>& colptr, const std::vector<int>& rowidx,
             const std::vector<double>& val, const std::vector<double>& sign, double reg_eps,
             double reg_delta);
  /// Solves L D Lᵀ x = b in place.
  void solve(double* x) const;

 private:
  int n_ = 0;
  Eigen::MatrixXd L_;  ///< strictly lower part holds L (permuted indices)
  Eigen::VectorXd d_;
  Eigen::VectorXd w_;
  std::vector<int> perm_, pinv_;
  int lead_ = 0;                ///< size of the block-diagonal leading block
  std::vector<int> seg_end_;    ///< k < lead_: end of the diagonal block holding pivot k
  std::vector<int> seg_start_;  ///< k < lead_: first pivot of that block
  std::vector<double> psign_;
  mutable std::vector<double> xw_;  ///< permuted right-hand side in solve()
};

/// Sparse LDLᵀ: AMD ordering, elimination tree from ldl_symbolic, own numeric factorization.
class SparseLdl {
 public:
  /// Analyses the pattern (upper triangle CSC, natural order). Returns false if AMD fails.
  bool setup(int dim, const std::vector<int>& colptr, const std::vector<int>& rowidx);
  /// Same contract as DenseLdl::factor; returns -2 when `deadline` passes during the factorization
  /// (checked every few hundred columns; a default-constructed deadline means none).
  int factor(const std::vector<double>& val, const std::vector<double>& sign, double reg_eps,
             double reg_delta, std::chrono::steady_clock::time_point deadline);
  void solve(double* x) const;
  long factor_nnz() const { return static_cast<long>(li_.size()); }
  /// Multiply-adds of one numeric factorization (sum of squared column counts of L).
  double factor_flops() const { return factor_flops_; }

 private:
  int n_ = 0;
  std::vector<int> perm_, pinv_;
  std::vector<int> cp_, ci_;  ///< permuted upper triangle pattern
  std::vector<int> map_;      ///< entry of K (natural CSC order) -> position in cp_/ci_
  std::vector<double> cx_;    ///< permuted values
  std::vector<int> lp_, parent_, lnz_, flag_, pattern_, li_;
  std::vector<double> lx_, d_, y_;
  std::vector<double> psign_;
  double factor_flops_ = 0.0;
  mutable std::vector<double> work_;
};

/// The KKT system of one Ipm workspace.
class KktSystem {
 public:
  /// P: scaled, full symmetric n x n; A: scaled m x n; cones: layout of the m rows. With
  /// pick_cheaper (and dense), the sparse path is used instead when its estimated work per
  /// iteration is clearly smaller.
  void setup(const SparseMatrix& P, const SparseMatrix& A, const ConeSet& cones, bool dense,
             double static_reg, double reg_eps, double reg_delta, int max_refine,
             double refine_reltol, bool pick_cheaper = false);
  /// Writes -WᵀW of the current scaling into the (2,2) block.
  void update_scaling(const ConeSet& cones);
  /// Writes -I (0 on zero-cone rows) into the (2,2) block, for the initial point.
  void set_identity_scaling(const ConeSet& cones);
  /// Outcome of a factorization.
  enum class FactorStatus { ok, breakdown, deadline };
  /// Factors K with regularization; breakdown on NaN / Inf pivots, deadline when the time limit
  /// passed during a sparse factorization (default-constructed deadline: none).
  FactorStatus factor(std::chrono::steady_clock::time_point deadline = {});
  /// Changes the static regularization δ used by the next factor().
  void set_static_regularization(double delta) { static_reg_ = delta; }
  /// sol = K⁻¹ rhs with iterative refinement against the unregularized K; returns the number of
  /// refinement steps. rhs and sol have size n + m and must not alias.
  int solve(const double* rhs, double* sol);
  int dim() const { return N_; }
  long nnz_kkt() const { return static_cast<long>(rowidx_.size()); }
  /// Entries of L (sparse path) or of its dense lower triangle.
  long nnz_factor() const {
    return dense_ ? static_cast<long>(N_) * (N_ - 1) / 2 : sparse_ldl_.factor_nnz();
  }
  bool dense() const { return dense_; }
  int last_dynamic_regularizations() const { return last_dyn_; }
  /// ∞-norm of the residual of the last solve after refinement, relative to 1 + ‖rhs‖∞.
  double last_residual() const { return last_err_; }
  double static_regularization() const { return static_reg_; }

 private:
  /// Symmetric pivot order of the dense back end (see DenseLdl).
  /// Returns perm, sets lead (number of leading inequality pivots) and seg_end (their blocks).
  std::vector<int> dense_ordering(const ConeSet& cones, int& lead, std::vector<int>& seg_end) const;
  /// Sets up the dense back end in the order of dense_ordering(); returns the estimated
  /// multiply-adds of one factorization plus four solves.
  double setup_dense(const ConeSet& cones);
  /// y = K0 x with K0 the unregularized matrix.
  void multiply(const double* x, double* y) const;

  int n_ = 0, m_ = 0, N_ = 0;
  bool dense_ = true;
  double static_reg_ = 0.0, reg_eps_ = 0.0, reg_delta_ = 0.0;
  int max_refine_ = 0;
  double refine_reltol_ = 0.0;
  std::vector<int> colptr_, rowidx_;
  std::vector<double> val_;     ///< unregularized values
  std::vector<double> regval_;  ///< values handed to the factorization (diagonal += sign δ)
  std::vector<double> sign_;    ///< +1 for x rows, -1 for z rows
  std::vector<double> r_, dx_, tmp_;
  int last_dyn_ = 0;
  double last_err_ = 0.0;
  DenseLdl dense_ldl_;
  SparseLdl sparse_ldl_;
  const ConeSet* cones_layout_ = nullptr;
};

}  // namespace fmpc::miqp::detail
