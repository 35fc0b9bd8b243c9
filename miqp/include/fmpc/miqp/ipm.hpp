#pragma once
/// @file ipm.hpp
/// Primal-dual interior-point solver for QPs with second-order cones (docs/miqp_ipm.md).

#include <limits>
#include <memory>

#include "fmpc/miqp/problem.hpp"
#include "fmpc/miqp/result.hpp"

namespace fmpc::miqp {

/// How the KKT system is factored.
enum class KktBackend {
  automatic,   ///< dense LDLᵀ for small problems, sparse otherwise (supernodal by the fill)
  dense,       ///< condensed dense LDLᵀ
  sparse,      ///< simplicial sparse LDLᵀ (AMD + up-looking) of the quasi-definite matrix
  supernodal,  ///< CHOLMOD supernodal Cholesky of the reduced matrix (no second-order cones)
};
constexpr std::string_view to_string(KktBackend k) {
  switch (k) {
    case KktBackend::automatic:
      return "automatic";
    case KktBackend::dense:
      return "dense";
    case KktBackend::sparse:
      return "sparse";
    case KktBackend::supernodal:
      return "supernodal";
  }
  return "unknown";
}

struct IpmSettings {
  double eps_abs = 1e-8;          ///< absolute feasibility / gap tolerance
  double eps_rel = 1e-8;          ///< relative feasibility / gap tolerance
  double eps_infeasible = 1e-8;   ///< certificate tolerance
  double reduced_eps_abs = 5e-5;  ///< tolerances for almost_solved
  double reduced_eps_rel = 5e-5;
  int max_iterations = 200;
  double time_limit_s = 0.0;  ///< 0 or negative: no limit
  bool equilibrate = true;    ///< Ruiz equilibration
  int equilibrate_iterations = 10;
  double static_regularization = 1e-8;         ///< δ added to the KKT diagonal (signed)
  double dynamic_regularization_eps = 1e-13;   ///< pivots below this are bumped ...
  double dynamic_regularization_delta = 2e-7;  ///< ... to ±this
  int max_refinement_steps = 10;
  double refinement_reltol = 1e-13;
  KktBackend kkt = KktBackend::automatic;
  int dense_threshold = 300;  ///< automatic: dense when n + m is at most this
  bool verbose = false;
  /// `solved` also requires every row and column of the original problem within tolerance
  /// (docs/miqp_ipm.md, "Termination"). false: only the ∞-norm tests, as before that test
  /// existed (same iterates; for callers whose results must stay bit-identical).
  bool row_termination = true;
  /// Early termination for branch-and-bound nodes: stop with Status::cutoff as soon as an
  /// iterate's dual residual meets the tolerances and its dual objective (incl. r) exceeds
  /// this (weak duality: every feasible point costs at least that much). +inf: never.
  double dual_cutoff = std::numeric_limits<double>::infinity();
};

/// Interior-point solver. setup() validates, scales and allocates; solve() runs the iterations.
/// On the dense KKT path solve() performs no heap allocation.
class Ipm {
 public:
  Ipm();
  ~Ipm();
  Ipm(Ipm&&) noexcept;
  Ipm& operator=(Ipm&&) noexcept;

  /// Throws std::invalid_argument on invalid data or settings.
  void setup(const Problem& problem, const IpmSettings& settings = {});
  /// Replaces q (same size); keeps the factorization's pattern.
  void update_q(const Eigen::Ref<const Eigen::VectorXd>& q);
  /// Replaces b (same size).
  void update_b(const Eigen::Ref<const Eigen::VectorXd>& b);
  /// Replaces the variable bounds (same sizes as at setup; infinite entries must stay infinite
  /// and finite ones finite, so the row structure is kept).
  void update_bounds(const Eigen::Ref<const Eigen::VectorXd>& lb,
                     const Eigen::Ref<const Eigen::VectorXd>& ub);
  const Result& solve();
  /// Changes IpmSettings::dual_cutoff for the following solves.
  void set_dual_cutoff(double cutoff);
  const Result& result() const;
  const IpmSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: setup + solve.
Result solve_ipm(const Problem& problem, const IpmSettings& settings = {});

}  // namespace fmpc::miqp
