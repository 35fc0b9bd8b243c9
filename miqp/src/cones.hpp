#pragma once
/// @file cones.hpp
/// Private: operations of the interior point on the product cone K (zero cone, nonnegative
/// orthant, second-order cones): Nesterov-Todd scaling, Jordan algebra, step lengths.
/// Follows Vandenberghe, "The CVXOPT linear and quadratic cone program solvers" (2010), sec. 4,
/// and Domahidi et al., "ECOS: an SOCP solver for embedded systems" (ECC 2013), sec. III.

#include <vector>

#include "fmpc/miqp/problem.hpp"

namespace fmpc::miqp::detail {

/// One block of K placed at rows [offset, offset + dim) of the slack vector.
struct ConeBlock {
  ConeType type = ConeType::nonnegative;
  int offset = 0;
  int dim = 0;
};

/// The product cone and its current NT scaling W (W z = W⁻ᵀ s = λ, W symmetric).
/// For the zero cone W = 0 (its rows carry no complementarity); for the orthant
/// W = diag(√(s/z)); for a second-order cone W = η [a qᵀ; q I + qqᵀ/(1+a)] with the scaling point
/// w̄ = (a, q), w̄ᵀJw̄ = 1 (CVXOPT eq. 4.10 / ECOS eq. 15), so that WᵀW = η²(2w̄w̄ᵀ - J).
/// All vector arguments are full-length (size()) raw arrays; no method allocates after init().
class ConeSet {
 public:
  void init(const std::vector<Cone>& cones);

  int size() const { return m_; }
  /// Degree ν of the cone: entries of orthants plus number of second-order cones.
  int degree() const { return degree_; }
  const std::vector<ConeBlock>& blocks() const { return blocks_; }
  bool has_soc() const { return has_soc_; }

  /// Computes the NT scaling at (s, z) and λ = Wz. False when a point is not strictly interior.
  bool update_scaling(const double* s, const double* z);
  const double* lambda() const { return lambda_.data(); }

  /// out = W v (out may not alias v).
  void mul_w(const double* v, double* out) const;
  /// out = W⁻¹ v (out may not alias v).
  void mul_winv(const double* v, double* out) const;
  /// Entry (i, j), i ≤ j local to SOC block `blk`, of WᵀW; or the diagonal entry for the orthant.
  double h_soc(int blk, int i, int j) const;
  double h_diag(int row) const { return w_[row] * w_[row]; }

  /// out = u ∘ v (Jordan product; zero on zero-cone rows).
  void circ(const double* u, const double* v, double* out) const;
  /// out = λ \ d, the solution of λ ∘ out = d for the current λ (zero on zero-cone rows).
  void lambda_inv_circ(const double* d, double* out) const;
  /// v += a e (e the identity of K; nothing on zero-cone rows).
  void add_identity(double* v, double a) const;
  /// Largest α in [0, amax] with u + α du ∈ K (u strictly interior); zero-cone rows ignored.
  double step_length(const double* u, const double* du, double amax) const;
  /// Shifts v into the interior: every block whose margin (min entry, or t - ‖u‖) is below
  /// `threshold` gets (1 - margin) e added, so its margin becomes 1 (Clarabel's unit shift).
  void shift_to_interior(double* v, double threshold) const;
  /// True when every block of v is strictly inside K (zero cone ignored).
  bool interior(const double* v) const;
  /// sᵀz summed over the blocks that are not zero cones.
  double complementarity(const double* s, const double* z) const;

 private:
  std::vector<ConeBlock> blocks_;
  std::vector<double> w_;       ///< orthant: √(s/z); SOC: scaling point w̄ (a, q)
  std::vector<double> eta_;     ///< per block (SOC only)
  std::vector<double> lambda_;  ///< λ = Wz
  int m_ = 0;
  int degree_ = 0;
  bool has_soc_ = false;
};

}  // namespace fmpc::miqp::detail
