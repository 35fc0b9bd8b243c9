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
#include <memory>
#include <vector>

#include "cones.hpp"
#include "fmpc/miqp/problem.hpp"
#include "kkt_supernodal.hpp"

namespace fmpc::miqp::detail {

/// Dense LDLᵀ without pivoting of a small quasi-definite matrix on contiguous column-major
/// storage (any symmetric order of a quasi-definite matrix is strongly factorizable, Vanderbei
/// 1995, Thm 2.1): left-looking, one matrix-vector product per column.
class DenseLdl {
 public:
  void setup(int dim);
  /// dim x dim column-major storage; the caller writes the lower triangle (diagonal included).
  double* matrix() { return L_.data(); }
  /// Factors the lower triangle in place; a pivot with sign·d ≤ reg_eps becomes sign·reg_delta.
  /// Returns the number of such pivots, or -1 on NaN/Inf.
  int factor(const double* sign, double reg_eps, double reg_delta);
  /// Solves L D Lᵀ x = b in place.
  void solve(double* x) const;

 private:
  int n_ = 0;
  Eigen::MatrixXd L_;  ///< strictly lower part holds L
  Eigen::VectorXd d_;
  Eigen::VectorXd w_;
};

/// Sparse LDLᵀ: AMD ordering, elimination tree from ldl_symbolic, own numeric factorization.
class SparseLdl {
 public:
  /// Analyses the pattern (upper triangle CSC, natural order). Returns false if AMD fails.
  /// When the object analysed exactly this pattern before, the analysis (ordering,
  /// elimination tree, storage) is kept as it is: the same ordering and factor follow.
  bool setup(int dim, const std::vector<int>& colptr, const std::vector<int>& rowidx);
  /// Same contract as DenseLdl::factor; returns -2 when `deadline` passes during the factorization
  /// (checked every few hundred columns; a default-constructed deadline means none).
  int factor(const std::vector<double>& val, const std::vector<double>& sign, double reg_eps,
             double reg_delta, std::chrono::steady_clock::time_point deadline);
  void solve(double* x) const;
  /// Two right-hand sides in one pass over the factor.
  void solve2(double* x1, double* x2) const;
  long factor_nnz() const { return static_cast<long>(li_.size()); }
  /// Multiply-adds of one numeric factorization (sum of squared column counts of L).
  double factor_flops() const { return factor_flops_; }

 private:
  int n_ = 0;
  bool analysed_ = false;                   ///< setup() succeeded on in_colptr_, in_rowidx_
  std::vector<int> in_colptr_, in_rowidx_;  ///< the pattern analysed last
  std::vector<int> perm_, pinv_;
  std::vector<int> cp_, ci_;  ///< permuted upper triangle pattern
  std::vector<int> map_;      ///< entry of K (natural CSC order) -> position in cp_/ci_
  std::vector<double> cx_;    ///< permuted values
  std::vector<int> lp_, parent_, lnz_, flag_, pattern_, li_;
  std::vector<int> rowptr_, rowcol_, rowpos_;  ///< row k of L: columns i and positions of L(k, i)
  std::vector<double> lx_, d_, y_;
  std::vector<double> psign_;
  double factor_flops_ = 0.0;
  mutable std::vector<double> work_, work2_;
};

/// The KKT system of one Ipm workspace.
///
/// Dense back end (condensed): the orthant rows (inequalities and bounds), whose NT scaling is
/// diagonal, are eliminated first, as a quasi-definite matrix allows in any order: with
/// h the scaling of row aᵀ, the x block gets a aᵀ / (h + δ), the x right-hand side a r / (h + δ),
/// and Δz = (aᵀΔx - r) / (h + δ) is recovered row by row. The remaining matrix
///
///   F = [ -(H_soc + δI)   A_soc            0    ]     (second-order rows, x, equality rows;
///       [ A_socᵀ          P + δI + Σ aaᵀ/(h+δ)  A_eqᵀ ]   dense LDLᵀ in this order)
///       [ 0               A_eq             -δI  ]
///
/// is small for the problems this path is chosen for; it is built from the sparse rows of A.
///
/// The last `num_bound_rows` rows of A must be single-entry rows of the last (nonnegative) cone
/// block: the variable bounds. Their NT scaling is diagonal, so they are eliminated from the
/// factored matrix: with h_t the (regularized) scaling of bound row t on variable j_t with entry
/// a_t, the x-block diagonal gets a_t² / h_t, the right-hand side of x_{j_t} gets a_t r_t / h_t,
/// and Δz_t = (a_t Δx_{j_t} - r_t) / h_t is recovered elementwise. The interface (dimension,
/// solve, refinement against the unregularized full K) is that of the full system.
/// Whether the dense back end may use its AVX2/FMA kernels (rank update and products with the
/// orthant rows) on a CPU that has them; on by default. Off, Eigen's products run instead; tests
/// switch it to compare the two.
void set_dense_simd(bool enabled);

class KktSystem {
 public:
  /// P: scaled, full symmetric n x n; A: scaled m x n; cones: layout of the m rows. With
  /// pick_cheaper (and dense), the sparse path is used instead when its estimated work per
  /// iteration is clearly smaller.
  /// supernodal: +1 forces the supernodal path on the sparse back end (when the cones allow
  /// it), 0 chooses it by the simplicial factor's fill (kSupernodalFlops), -1 never.
  /// Called again, every buffer keeps its storage: a problem of the same shapes and nonzero
  /// pattern allocates nothing (the supernodal path excepted), and the sparse symbolic analysis
  /// is kept when the reduced KKT pattern is unchanged.
  void setup(const SparseMatrix& P, const SparseMatrix& A, const ConeSet& cones, bool dense,
             double static_reg, double reg_eps, double reg_delta, int max_refine,
             double refine_reltol, bool pick_cheaper = false, int num_bound_rows = 0,
             int supernodal = 0);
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
  /// Two solves; without refinement (max_refine 0) both right-hand sides share one pass over
  /// the factor. Returns the refinement steps of both.
  int solve2(const double* rhs1, double* sol1, const double* rhs2, double* sol2);
  int dim() const { return N_; }
  /// Dimension of the factored matrix (bound rows eliminated; dense: n + equality rows).
  int factored_dim() const { return dense_ ? ddim_ : Nr_; }
  long nnz_kkt() const { return static_cast<long>(rowidx_.size()); }
  /// Entries of L (sparse path) or of its dense lower triangle.
  long nnz_factor() const {
    if (dense_) return static_cast<long>(ddim_) * (ddim_ - 1) / 2;
    return supernodal_ ? supernodal_->factor_nnz() : sparse_ldl_.factor_nnz();
  }
  bool dense() const { return dense_; }
  /// Multiply-adds of one factorization on the sparse path (simplicial or supernodal).
  double factor_flops() const {
    return supernodal_ ? supernodal_->factor_flops() : sparse_ldl_.factor_flops();
  }
  /// Sparse path through CHOLMOD's supernodal Cholesky of the reduced matrix (kkt_supernodal.hpp).
  bool supernodal() const { return supernodal_ != nullptr; }
  /// Multiply-adds of one simplicial LDLᵀ of the quasi-definite matrix (sparse path; 0 if the
  /// symbolic analysis was not run).
  double simplicial_flops() const { return simplicial_flops_; }
  int last_dynamic_regularizations() const { return last_dyn_; }
  /// ∞-norm of the residual of the last solve after refinement, relative to 1 + ‖rhs‖∞ (NaN when
  /// max_refine is 0: the residual is then not computed).
  double last_residual() const { return last_err_; }
  double static_regularization() const { return static_reg_; }

 private:
  /// Sets up the condensed dense back end from P and the rows of A recorded by setup();
  /// returns the estimated multiply-adds of one
  /// factorization plus four solves.
  double setup_dense(const SparseMatrix& P, const ConeSet& cones);
  /// Builds and factors F (dense back end); returns DenseLdl::factor's count.
  int factor_dense();
  /// Dense back end: x = F-based solve of the full system, in place.
  void dense_solve(double* x) const;
  /// y = K0 x with K0 the unregularized full matrix (bound rows included).
  void multiply(const double* x, double* y) const;
  /// x = (K0 + regularization)⁻¹ x in place (full dimension), through the reduced factor.
  void ldl_solve(double* x) const;
  /// ldl_solve of two vectors (one pass over the sparse factor).
  void ldl_solve2(double* x1, double* x2) const;
  /// Sparse path with bound rows: w = x's first Nr_ entries with the bound rows' entries
  /// eliminated into their variables' rows (the reduced right-hand side).
  void fold_bound_rows(const double* x, double* w) const;
  /// From the reduced solution w, the full solution in x (x's bound entries read, then
  /// replaced by the recovered bound-row duals).
  void unfold_bound_rows(const double* w, double* x) const;

  int n_ = 0, m_ = 0, N_ = 0;
  int mr_ = 0, Nr_ = 0;                     ///< rows kept in the factored matrix, its dimension
  int nb_ = 0;                              ///< eliminated bound rows (rows mr_ .. m_ - 1)
  std::vector<int> bvar_;                   ///< bound row t: its variable
  std::vector<double> bval_;                ///< bound row t: its (scaled) entry a_t
  std::vector<double> bh_;                  ///< bound row t: current scaling h_t (unregularized)
  std::vector<double> bhreg_inv_;           ///< 1 / (h_t + δ) of the last factorization
  std::vector<ConeBlock> rblocks_;          ///< cone blocks of the kept rows
  std::vector<int> arp_, arc_;              ///< A by rows at setup: row pointers, columns
  std::vector<double> arv_;                 ///< ... and values
  std::vector<int> afill_, soc_start_;      ///< setup scratch
  mutable std::vector<double> red_, red2_;  ///< reduced right-hand sides / solutions

  /// Dense back end: one orthant row, eliminated through its columns.
  struct Group {
    int row = 0;   ///< row of A
    int cols = 0;  ///< its entries
    int coff = 0;  ///< offset into gcol_ / gA_ / gB_
  };
  /// Dense back end: a second-order block kept as a -(H + δI) block of F.
  struct SocBlock {
    int start = 0;  ///< dense index of its first row
    int dim = 0;
    int blk = 0;  ///< index in ConeSet::blocks()
  };
  std::vector<Group> groups_;
  std::vector<int> gcol_;           ///< columns of each orthant row
  std::vector<double> gA_, gB_;     ///< its entries, and them divided by √(h + δ)
  std::vector<double> gscale_;      ///< 1/√(h + δ) of the last factorization
  mutable std::vector<double> gv_;  ///< r / √(h + δ) during a solve
  /// Dense back end, when the orthant rows fill at least kDenseRowsFill of their n columns: the
  /// rows as one dense matrix (rows in groups_ order), so that Σ a aᵀ/(h + δ) is one symmetric
  /// rank-k update (BLAS-3 in Eigen) and the solve's scatter and gather are two GEMVs.
  bool dense_rows_ = false;
  Eigen::MatrixXd gdense_, gdense_scaled_;
  mutable Eigen::VectorXd gvec_, gvec2_;
  bool dense_p_ = false;  ///< dense_rows_ and P dense enough: P's lower triangle in pdense_
  Eigen::MatrixXd pdense_;
  int ngk_ = 0;                 ///< dense_rows_: orthant rows that are not bound rows (first)
  std::vector<char> orth_col_;  ///< KKT column (dense_rows_): 1 on the orthant rows held densely
  std::vector<SocBlock> socblk_;
  std::vector<int> keep_;         ///< rows kept in F: second-order rows, then equality rows
  std::vector<int> kptr_, kcol_;  ///< their entries of A, by rows
  std::vector<double> kval_;
  int nsoc_ = 0;                  ///< second-order rows (dense indices 0 .. nsoc_ - 1)
  std::vector<int> prow_, pcol_;  ///< lower triangle of P (row ≥ col)
  std::vector<double> pval_;
  std::vector<double> dsign_;       ///< +1 on x, -1 on equality rows
  mutable std::vector<double> dw_;  ///< dense right-hand side
  int ddim_ = 0;                    ///< n + equality rows
  bool identity_ = true;            ///< initial point: W = I
  const ConeSet* cones_ = nullptr;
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
  /// Supernodal path: factor of M = P + δI + (bound terms) + AᵀG⁻¹A over the kept rows.
  std::unique_ptr<NormalCholesky> supernodal_;
  std::vector<double> sn_xdiag_, sn_ginv_;  ///< diagonal added to P, and G⁻¹ per kept row
  mutable std::vector<double> sn_w_;        ///< reduced right-hand side during a solve
  double simplicial_flops_ = 0.0;
  /// Supernodal solve of the reduced (bound rows folded) quasi-definite system, in place.
  void supernodal_solve(double* w) const;
};

}  // namespace fmpc::miqp::detail
