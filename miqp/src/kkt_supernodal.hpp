#pragma once
/// @file kkt_supernodal.hpp
/// Private: the large sparse KKT systems of the interior point through CHOLMOD's supernodal
/// Cholesky factorization of the reduced (normal-equation) matrix.
///
/// The quasi-definite system (bound rows already eliminated, see kkt.hpp)
///
///   [ P + Σ_x      Aᵀ ] [Δx]   [r_x]
///   [ A         -G    ] [Δz] = [r_z],     G = diag(h_i + δ) > 0 (orthant and zero-cone rows),
///
/// is, after eliminating Δz = G⁻¹(AΔx - r_z), the positive definite system
///
///   M Δx = r_x + AᵀG⁻¹ r_z,     M = P + Σ_x + AᵀG⁻¹A,
///
/// the same matrix inverse as the regularized quasi-definite one, so iterative refinement against
/// the unregularized K works unchanged. M is factored by CHOLMOD's supernodal LLᵀ (dense BLAS
/// kernels on the supernodes), which the up-looking simplicial LDLᵀ cannot match on factors with
/// millions of entries. Only diagonal scalings G are supported (no second-order blocks).

#include <memory>
#include <vector>

namespace fmpc::miqp::detail {

class NormalCholesky {
 public:
  NormalCholesky();
  ~NormalCholesky();
  NormalCholesky(const NormalCholesky&) = delete;
  NormalCholesky& operator=(const NormalCholesky&) = delete;

  /// Builds the pattern of M and its symbolic supernodal factorization from the KKT upper
  /// triangle in CSC (columns 0..n-1: P's upper triangle, diagonal last; columns n..n+mr-1: the
  /// entries of row i of A in rows < n, then (2,2) entries, which are ignored). Refuses (false)
  /// when the pattern needs more than `max_pairs` products per factorization or CHOLMOD fails.
  bool setup(int n, int mr, const std::vector<int>& colptr, const std::vector<int>& rowidx,
             double max_pairs);
  /// Multiply-adds of one numeric factorization (CHOLMOD's flop count after analysis).
  double factor_flops() const { return flops_; }
  long factor_nnz() const { return lnz_; }
  /// M = P + diag(xdiag) + Aᵀ diag(g) A with P and A read from `kval` (the KKT values in the
  /// pattern of setup). Returns the number of diagonal shifts needed to make the factorization
  /// succeed (0 normally), or -1 when it fails even with a shift.
  int factor(const std::vector<double>& kval, const double* xdiag, const double* g);
  /// x = M⁻¹ x in place (size n).
  void solve(double* x) const;

 private:
  struct Impl;  ///< CHOLMOD's objects (cholmod.h stays out of this header)
  std::unique_ptr<Impl> impl_;
  int n_ = 0;
  std::vector<int> pmap_, pkpos_;                ///< entry of P (KKT position) -> position in M
  std::vector<int> diagpos_;                     ///< column j -> position of M(j, j)
  std::vector<int> pair_m_, pair_k1_, pair_k2_;  ///< g_r a_rj1 a_rj2 added at M position
  std::vector<int> pair_row_;
  double flops_ = 0.0;
  long lnz_ = 0;
};

}  // namespace fmpc::miqp::detail
