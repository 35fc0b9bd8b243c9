#pragma once
/// @file active_set.hpp
/// Dual active-set solver for small dense strictly convex QPs (Goldfarb & Idnani 1983, "A
/// numerically stable dual method for solving strictly convex quadratic programs", Math.
/// Programming 27, 1-33):
///
///   minimize    ½ xᵀHx + gᵀx
///   subject to  A_eq x = b_eq,  A_in x ≤ b_in,        H symmetric positive definite.
///
/// setup() validates, allocates every buffer and factors H = LLᵀ; solve() performs no heap
/// allocation. The method keeps J = L⁻ᵀQ and the upper-triangular R of the QR factorization of
/// L⁻¹N (N: normals of the working set), updated by Givens rotations when a constraint enters or
/// leaves the working set (GI section 4). See docs/miqp_active_set.md.

#include <Eigen/Dense>
#include <span>
#include <string_view>
#include <vector>

#include "fmpc/miqp/problem.hpp"
#include "fmpc/miqp/result.hpp"
#include "fmpc/miqp/status.hpp"

namespace fmpc::miqp {

/// Tolerances and limits of the active-set solver.
struct ActiveSetSettings {
  /// An inequality counts as violated when a_iᵀx - b_i > feasibility_tol · (‖a_i‖ + |b_i|).
  double feasibility_tol = 1e-11;
  /// A normal n is linearly dependent on the working set when the part of L⁻¹n orthogonal to
  /// it has norm ≤ dependence_tol · ‖L⁻¹n‖.
  double dependence_tol = 1e-11;
  /// Limit on working-set changes (adds + drops); 0 selects 10·(n + m_eq + m_in) + 20. Guards
  /// against cycling on degenerate problems.
  int max_iterations = 0;
};

/// Working set of a solve: indices into the rows of A_in that are held active.
struct ActiveSet {
  std::vector<int> inequalities;
};

/// Outcome of ActiveSetQp::solve(). Stationarity reads Hx + g + A_eqᵀ y_eq + A_inᵀ z_in = 0
/// with z_in ≥ 0 and z_in zero off the active set. For primal_infeasible, (y_eq, z_in) is a
/// certificate: A_eqᵀ y_eq + A_inᵀ z_in = 0, z_in ≥ 0, b_eqᵀ y_eq + b_inᵀ z_in < 0 (max entry 1).
struct ActiveSetResult {
  Status status = Status::numerical_error;
  Eigen::VectorXd x;       ///< n
  Eigen::VectorXd y_eq;    ///< m_eq, multipliers of the equalities
  Eigen::VectorXd z_in;    ///< m_in, multipliers of the inequalities (≥ 0)
  ActiveSet active_set;    ///< active inequalities at the returned point (capacity kept)
  int iterations = 0;      ///< working-set changes (constraints added plus dropped)
  double objective = 0.0;  ///< ½xᵀHx + gᵀx
};

/// Goldfarb-Idnani dual active-set QP solver with warm and hot starts.
class ActiveSetQp {
 public:
  /// Validates the data (sizes, finiteness, symmetry and positive definiteness of H), allocates
  /// all storage and factors H. Throws std::invalid_argument ("expected ..., got ...").
  void setup(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
             const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
             const Eigen::Ref<const Eigen::VectorXd>& b_eq,
             const Eigen::Ref<const Eigen::MatrixXd>& A_in,
             const Eigen::Ref<const Eigen::VectorXd>& b_in, const ActiveSetSettings& settings = {});

  /// Replaces g (same size, finite).
  void update_g(const Eigen::Ref<const Eigen::VectorXd>& g);
  /// Replaces b_in (same size, finite).
  void update_b_in(const Eigen::Ref<const Eigen::VectorXd>& b_in);
  /// Replaces b_eq (same size, finite).
  void update_b_eq(const Eigen::Ref<const Eigen::VectorXd>& b_eq);
  /// Replaces H (same size, symmetric positive definite) and refactors; drops the hot state.
  void update_H(const Eigen::Ref<const Eigen::MatrixXd>& H);
  /// Replaces everything but A_in (and the settings): the same checks and factorization as
  /// setup() without copying, checking and classifying A_in again, for a QP whose inequality
  /// normals stay while H, g and the equalities change (the whole-body QP from tick to tick).
  /// Drops the hot state. Throws std::invalid_argument like setup(); the solver then needs a new
  /// setup().
  void update_data(const Eigen::Ref<const Eigen::MatrixXd>& H,
                   const Eigen::Ref<const Eigen::VectorXd>& g,
                   const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                   const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                   const Eigen::Ref<const Eigen::VectorXd>& b_in);

  /// Cold start from the unconstrained minimum (equalities first). No heap allocation.
  const ActiveSetResult& solve();
  /// Warm start: the listed inequalities (rows of A_in) are put in the working set first; those
  /// linearly dependent on it are skipped, those with negative multipliers dropped. No heap
  /// allocation. Throws std::invalid_argument for an index outside [0, m_in).
  const ActiveSetResult& solve(std::span<const int> warm_inequalities);
  /// Warm start from an ActiveSet (as solve(std::span)).
  const ActiveSetResult& solve(const ActiveSet& warm);
  /// Hot start: starts from the previous solve's final working set and reuses its factorization
  /// (valid after update_g / update_b_*, not after update_H); a cold start when there is none.
  const ActiveSetResult& solve_hot();

  /// Result of the last solve.
  const ActiveSetResult& result() const { return result_; }
  /// Settings given at setup.
  const ActiveSetSettings& settings() const { return settings_; }
  /// Number of variables.
  int num_vars() const { return n_; }
  /// Number of equality rows.
  int num_eq() const { return m_eq_; }
  /// Number of inequality rows.
  int num_in() const { return m_in_; }

 private:
  void load(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
            const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
            const Eigen::Ref<const Eigen::VectorXd>& b_eq,
            const Eigen::Ref<const Eigen::VectorXd>& b_in, std::string_view where);
  void factor_H(const Eigen::Ref<const Eigen::MatrixXd>& H, std::string_view field);
  void reset_working_set();
  void reflected_normal(int id);
  bool append_reflected(int id, double cnorm);
  void form_j();
  bool add_to_factorization(int id);  // uses d_ = Jᵀn already computed
  void drop_from_factorization(int position);
  void compute_d(int id);
  double normal_dot(int id, const Eigen::VectorXd& v) const;
  double rhs(int id) const;
  bool dependent_equality_consistent(int i, const Eigen::VectorXd& coefficients);
  bool build_working_set(std::span<const int> warm_inequalities);
  bool build_working_set_sequential(std::span<const int> warm_inequalities);
  void write_certificate();
  bool equality_start();
  bool hot_start_point();
  void subproblem_point();
  const ActiveSetResult& dual_iterations();
  const ActiveSetResult& finish(Status status);

  ActiveSetSettings settings_;
  int n_ = 0, m_eq_ = 0, m_in_ = 0;
  int max_iterations_ = 0;
  bool is_setup_ = false;
  bool hot_valid_ = false;

  // Problem data. GI form: every constraint reads nᵀx ≥ b' (inequalities) or nᵀx = b'
  // (equalities); equality normals are A_eqᵀ columns, inequality normals -A_inᵀ columns so that
  // each normal is a contiguous column.
  Eigen::MatrixXd H_;
  Eigen::VectorXd g_;
  Eigen::MatrixXd N_eq_;  // n x m_eq, = A_eqᵀ
  Eigen::VectorXd b_eq_;
  Eigen::MatrixXd N_in_;     // n x m_in, = -A_inᵀ
  Eigen::VectorXd b_in_;     // = b_in (the GI right-hand side is -b_in)
  Eigen::VectorXd norm_in_;  // ‖a_i‖₂
  Eigen::VectorXd norm_eq_;
  // Rows of A_in with a single nonzero (variable bounds): its column and coefficient in N_in
  // (-1 and 0 for other rows). d = Jᵀn is then a scaled row of J, the slack one entry of x.
  std::vector<int> bound_var_;
  Eigen::VectorXd bound_coef_;
  bool all_bounds_ = false;

  // Factorization.
  Eigen::MatrixXd L_;   // Cholesky factor of the lead block (lower triangle)
  Eigen::MatrixXd X_;   // L⁻¹ of the lead block (lower triangle), transposed into J0
  Eigen::MatrixXd J0_;  // L⁻ᵀ: upper triangular lead block, diagonal tail
  int lead_ = -1;       // variables before the decoupled diagonal tail (-1: not factored)
  Eigen::MatrixXd J_;   // L⁻ᵀQ
  Eigen::MatrixXd R_;   // n x n, upper-triangular leading q x q block
  int q_ = 0;           // working-set size
  // Building a working set from scratch (build_working_set): Householder vectors V (column k
  // zero above row k) and factors τ, the compact WY factor T, products W = J0 V and W T, and the
  // reflected normal c.
  Eigen::MatrixXd V_, T_, W_, W2_;
  Eigen::VectorXd tau_, c_;

  // Working set: ids < m_eq are equalities, m_eq + i is inequality i.
  std::vector<int> active_;      // capacity n
  std::vector<char> in_active_;  // m_in flags
  std::vector<char> eq_in_set_;  // m_eq flags (false: skipped as dependent)

  // Workspace.
  Eigen::VectorXd x_, u_, d_, z_, r_, s_, w_, v_, Hx_;
  int iterations_ = 0;
  int cert_id_ = -1;  // constraint whose conflict proved infeasibility (-1: none)
  double cert_sign_ = 1.0;

  ActiveSetResult result_;
};

/// Solves a Problem whose cones are only zero and nonnegative (bounds allowed) and whose P is
/// positive definite; returns y (bound multipliers), z (row multipliers, ≥ 0 on nonnegative rows)
/// and s = b - Ax in the convention of result.hpp. Throws std::invalid_argument otherwise.
Result solve_active_set(const Problem& problem, const ActiveSetSettings& settings = {});

}  // namespace fmpc::miqp
