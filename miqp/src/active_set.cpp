// Goldfarb-Idnani dual active-set method (Math. Programming 27 (1983) 1-33).
//
// Notation of the paper: every constraint is written nᵀx ≥ b' (inequality) or nᵀx = b'
// (equality); the working set A has normals N (n x q, linearly independent). With H = LLᵀ and
// the QR factorization L⁻¹N = Q [R; 0], the method keeps J = L⁻ᵀQ = [J1 J2] and R. Then
//   z = J2 J2ᵀ n⁺  is the primal step direction for a new constraint n⁺ (GI eq. 4.3),
//   r = R⁻¹ J1ᵀ n⁺ the negative of the dual step direction (GI eq. 4.4),
// with d = Jᵀn⁺ = [d1; d2], z = J2 d2, r = R⁻¹ d1. Adding n⁺ rotates d2 onto its first entry by
// Givens rotations applied to the columns of J2 (GI section 4.2); dropping a constraint
// deletes a column of R and restores its triangular form by Givens rotations applied to the
// rows of R and the matching columns of J (GI section 4.3).
//
// The working set a solve starts from (the equalities, then a warm set) is built in one pass
// instead: the Householder QR of L⁻¹N_A, column by column with linearly dependent columns
// skipped, and J = L⁻ᵀQ formed once from the compact WY form Q = I - V T Vᵀ. That is the same
// factorization (Q is orthogonal with the QR's first q columns) at a third of the flops of one
// Givens sweep per constraint, and the product with Vᵀ is a matrix-matrix product.
//
// All loops below work on storage allocated in setup(); nothing in solve() allocates.

#include "fmpc/miqp/active_set.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "fmpc/miqp/refuse.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define FMPC_ACTIVE_SET_AVX2 1
#endif

namespace fmpc::miqp {
namespace {

#ifdef FMPC_ACTIVE_SET_AVX2
bool cpu_has_avx2_fma() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}

/// J(:, c) = −Σ_k W(:, k) V(c, k) for c < n (J n × n, W and V n × p, column-major with the
/// given leading dimensions): the rank-p product of form_j with four-wide FMAs, sixteen rows of
/// a column per pass over k. Built for AVX2 + FMA, called only when the CPU has them.
__attribute__((target("avx2,fma"))) void minus_w_vt_avx2(const double* W, Eigen::Index ldw,
                                                         const double* V, Eigen::Index ldv, int n,
                                                         int p, double* J, Eigen::Index ldj) {
  const __m256d zero = _mm256_setzero_pd();
  for (int c = 0; c < n; ++c) {
    double* jc = J + c * ldj;
    int r = 0;
    for (; r + 16 <= n; r += 16) {
      __m256d a0 = zero, a1 = zero, a2 = zero, a3 = zero;
      for (int k = 0; k < p; ++k) {
        const __m256d v = _mm256_set1_pd(V[c + k * ldv]);
        const double* wk = W + k * ldw + r;
        a0 = _mm256_fmadd_pd(_mm256_loadu_pd(wk), v, a0);
        a1 = _mm256_fmadd_pd(_mm256_loadu_pd(wk + 4), v, a1);
        a2 = _mm256_fmadd_pd(_mm256_loadu_pd(wk + 8), v, a2);
        a3 = _mm256_fmadd_pd(_mm256_loadu_pd(wk + 12), v, a3);
      }
      _mm256_storeu_pd(jc + r, _mm256_sub_pd(zero, a0));
      _mm256_storeu_pd(jc + r + 4, _mm256_sub_pd(zero, a1));
      _mm256_storeu_pd(jc + r + 8, _mm256_sub_pd(zero, a2));
      _mm256_storeu_pd(jc + r + 12, _mm256_sub_pd(zero, a3));
    }
    for (; r + 4 <= n; r += 4) {
      __m256d a0 = zero;
      for (int k = 0; k < p; ++k) {
        a0 = _mm256_fmadd_pd(_mm256_loadu_pd(W + k * ldw + r), _mm256_set1_pd(V[c + k * ldv]), a0);
      }
      _mm256_storeu_pd(jc + r, _mm256_sub_pd(zero, a0));
    }
    for (; r < n; ++r) {
      double a = 0.0;
      for (int k = 0; k < p; ++k) a += W[r + k * ldw] * V[c + k * ldv];
      jc[r] = -a;
    }
  }
}
#endif

constexpr double kInf = std::numeric_limits<double>::infinity();
// Variables from which build_working_set factors the starting working set in one pass.
constexpr int kOnePassMinVars = 24;

std::string dims(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + "x" + std::to_string(c);
}

// True when every entry of the column-major block is finite: x·0 is ±0 for finite x and NaN
// for NaN and ±Inf, so the sums stay zero exactly when all are finite. Two partial sums keep the
// loop free of a serial dependence (it runs on every setup, over H and A_in).
bool finite_block(const double* p, Eigen::Index rows, Eigen::Index cols, Eigen::Index ld) {
  double a0 = 0.0, a1 = 0.0;
  for (Eigen::Index j = 0; j < cols; ++j) {
    const double* c = p + j * ld;
    Eigen::Index i = 0;
    for (; i + 1 < rows; i += 2) {
      a0 += c[i] * 0.0;
      a1 += c[i + 1] * 0.0;
    }
    if (i < rows) a0 += c[i] * 0.0;
  }
  return a0 == 0.0 && a1 == 0.0;
}

template <typename Derived>
void require_finite(std::string_view where, std::string_view field,
                    const Eigen::MatrixBase<Derived>& m) {
  const Eigen::Ref<const Eigen::MatrixXd> r(m);
  if (finite_block(r.data(), r.rows(), r.cols(), r.outerStride())) return;
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (!std::isfinite(m(i, j))) {
        fail(where, "expected finite entries in " + std::string(field) + ", got " +
                        std::to_string(m(i, j)) + " at (" + std::to_string(i) + ", " +
                        std::to_string(j) + ")");
      }
    }
  }
}

void require_symmetric(std::string_view where, std::string_view field,
                       const Eigen::Ref<const Eigen::MatrixXd>& H) {
  const double scale = std::max(1.0, H.cwiseAbs().maxCoeff());
  // Largest asymmetry first (a branch-free pass), the offending entry only when it is too large.
  double worst = 0.0;
  for (Eigen::Index j = 0; j < H.cols(); ++j) {
    for (Eigen::Index i = j + 1; i < H.rows(); ++i) {
      worst = std::max(worst, std::abs(H(i, j) - H(j, i)));
    }
  }
  if (worst <= 1e-10 * scale) return;
  for (Eigen::Index j = 0; j < H.cols(); ++j) {
    for (Eigen::Index i = j + 1; i < H.rows(); ++i) {
      const double asym = std::abs(H(i, j) - H(j, i));
      if (asym > 1e-10 * scale) {
        fail(where, "expected symmetric " + std::string(field) + ", got |" + std::string(field) +
                        "(" + std::to_string(i) + "," + std::to_string(j) + ") - " +
                        std::string(field) + "(" + std::to_string(j) + "," + std::to_string(i) +
                        ")| = " + std::to_string(asym));
      }
    }
  }
}

// Throws unless the Cholesky factorization exists with pivots clearly above round-off.
void require_positive_definite(std::string_view where, std::string_view field,
                               const Eigen::LLT<Eigen::MatrixXd>& llt, double scale) {
  if (llt.info() != Eigen::Success) {
    fail(where, "expected " + std::string(field) +
                    " positive definite, got a failed Cholesky factorization");
  }
  const Eigen::Index n = llt.matrixLLT().rows();
  if (n == 0) return;
  const double min_pivot = llt.matrixLLT().diagonal().minCoeff();
  if (!(min_pivot * min_pivot > 1e-14 * std::max(1.0, scale))) {
    fail(where, "expected " + std::string(field) +
                    " positive definite, got smallest squared Cholesky pivot " +
                    std::to_string(min_pivot * min_pivot));
  }
}

// Givens rotation (c, s) with c·a + s·b = h, -s·a + c·b = 0.
inline void givens(double a, double b, double& c, double& s, double& h) {
  // √(a² + b²) directly (std::hypot is several times slower); hypot only where the squares
  // could overflow or underflow.
  h = std::sqrt(a * a + b * b);
  if (!(h > 1e-150 && h < 1e150)) h = std::hypot(a, b);
  if (h == 0.0) {
    c = 1.0;
    s = 0.0;
    return;
  }
  c = a / h;
  s = b / h;
}

// Columns (i, k) of M replaced by (c·M_i + s·M_k, -s·M_i + c·M_k).
inline void rotate_columns(Eigen::MatrixXd& M, Eigen::Index i, Eigen::Index k, double c, double s) {
  double* a = M.col(i).data();
  double* b = M.col(k).data();
  for (Eigen::Index t = 0; t < M.rows(); ++t) {
    const double ai = a[t];
    const double bk = b[t];
    a[t] = c * ai + s * bk;
    b[t] = -s * ai + c * bk;
  }
}

// The Cholesky factorization of the lead block and its inverse (factor_H) on raw column-major
// storage: L holds the lower triangle of H on entry and L (H = LLᵀ) on return; column j of
// X (rows j..n-1) becomes column j of L⁻¹. Every update is y_i -= a·x_i or y_i /= l per entry,
// one rounding per operation (no fused multiply-add) and, per entry, in the order of the
// right-looking algorithm (two columns per pass change the loop, not that order), so the
// vector width the compiler picks changes no bit of the result. Returns false at a pivot that is
// not positive; min_pivot is the smallest diagonal entry of L.
__attribute__((always_inline)) inline bool cholesky_inverse_kernel(double* __restrict L,
                                                                   Eigen::Index ldl,
                                                                   double* __restrict X,
                                                                   Eigen::Index ldx, int n,
                                                                   double& min_pivot) {
  min_pivot = kInf;
  // Columns k and k + 1 are finished first, then each later column takes both updates in one
  // pass (first k's, then k + 1's, as the one-column-at-a-time order gives them).
  const auto finish = [&](int k) {
    double* lk = L + k * ldl;
    const double d = lk[k];
    if (!(d > 0.0)) return false;
    const double l = std::sqrt(d);
    min_pivot = std::min(min_pivot, l);
    lk[k] = l;
    for (int i = k + 1; i < n; ++i) lk[i] /= l;
    return true;
  };
  int k = 0;
  for (; k + 1 < n; k += 2) {
    const double* lk = L + k * ldl;
    const double* lk1 = L + (k + 1) * ldl;
    if (!finish(k)) return false;
    {
      double* lj = L + (k + 1) * ldl;
      const double a = lk[k + 1];
      for (int i = k + 1; i < n; ++i) lj[i] -= a * lk[i];
    }
    if (!finish(k + 1)) return false;
    for (int j = k + 2; j < n; ++j) {
      const double a = lk[j];
      const double b = lk1[j];
      double* lj = L + j * ldl;
      for (int i = j; i < n; ++i) lj[i] = (lj[i] - a * lk[i]) - b * lk1[i];
    }
  }
  if (k < n && !finish(k)) return false;
  for (int j = 0; j < n; ++j) {
    double* x = X + j * ldx;
    for (int i = j; i < n; ++i) x[i] = 0.0;
    x[j] = 1.0;
    int c = j;
    for (; c + 1 < n; c += 2) {
      const double* lc = L + c * ldl;
      const double* lc1 = L + (c + 1) * ldl;
      const double xc = x[c] / lc[c];
      x[c] = xc;
      const double xc1 = (x[c + 1] - xc * lc[c + 1]) / lc1[c + 1];
      x[c + 1] = xc1;
      for (int i = c + 2; i < n; ++i) x[i] = (x[i] - xc * lc[i]) - xc1 * lc1[i];
    }
    if (c < n) x[c] /= L[c * ldl + c];
  }
  return true;
}

bool cholesky_inverse_generic(double* L, Eigen::Index ldl, double* X, Eigen::Index ldx, int n,
                              double& min_pivot) {
  return cholesky_inverse_kernel(L, ldl, X, ldx, n, min_pivot);
}

#ifdef FMPC_ACTIVE_SET_AVX2
// AVX2 without FMA: four-wide multiplies and subtractions, the same roundings.
__attribute__((target("avx2"))) bool cholesky_inverse_avx2(double* L, Eigen::Index ldl, double* X,
                                                           Eigen::Index ldx, int n,
                                                           double& min_pivot) {
  return cholesky_inverse_kernel(L, ldl, X, ldx, n, min_pivot);
}
#endif

// form_j's W = V T and W2 = J0 W on raw column-major storage (V n x p with column i zero above
// row i, T p x p upper triangular, J0 upper triangular in its lead x lead block and diagonal
// after it). Per entry the same multiplies and additions in the same order as one axpy per
// column pair, each rounded on its own, so the vector width changes no bit of the result.
__attribute__((always_inline)) inline void vt_and_j0_kernel(
    const double* __restrict V, Eigen::Index ldv, const double* __restrict T, Eigen::Index ldt,
    const double* __restrict J0, Eigen::Index ldj, int n, int lead, int p, double* __restrict W,
    Eigen::Index ldw, double* __restrict W2, Eigen::Index ldw2) {
  for (int j = 0; j < p; ++j) {
    double* wj = W + j * ldw;
    const double* tj = T + j * ldt;
    const double t0 = tj[0];
    for (int r = 0; r < n; ++r) wj[r] = t0 * V[r];
    for (int i = 1; i <= j; ++i) {
      const double a = tj[i];
      const double* vi = V + i * ldv;
      for (int r = i; r < n; ++r) wj[r] += a * vi[r];
    }
    double* w2 = W2 + j * ldw2;
    if (lead > 0) {
      const double a = wj[lead - 1];
      const double* u = J0 + (lead - 1) * ldj;
      for (int r = 0; r < lead; ++r) w2[r] = a * u[r];
      for (int i = 0; i + 1 < lead; ++i) {
        const double b = wj[i];
        const double* ui = J0 + i * ldj;
        for (int r = 0; r <= i; ++r) w2[r] += b * ui[r];
      }
    }
    for (int r = lead; r < n; ++r) w2[r] = J0[r * ldj + r] * wj[r];
  }
}

void vt_and_j0_generic(const double* V, Eigen::Index ldv, const double* T, Eigen::Index ldt,
                       const double* J0, Eigen::Index ldj, int n, int lead, int p, double* W,
                       Eigen::Index ldw, double* W2, Eigen::Index ldw2) {
  vt_and_j0_kernel(V, ldv, T, ldt, J0, ldj, n, lead, p, W, ldw, W2, ldw2);
}

#ifdef FMPC_ACTIVE_SET_AVX2
__attribute__((target("avx2"))) void vt_and_j0_avx2(const double* V, Eigen::Index ldv,
                                                    const double* T, Eigen::Index ldt,
                                                    const double* J0, Eigen::Index ldj, int n,
                                                    int lead, int p, double* W, Eigen::Index ldw,
                                                    double* W2, Eigen::Index ldw2) {
  vt_and_j0_kernel(V, ldv, T, ldt, J0, ldj, n, lead, p, W, ldw, W2, ldw2);
}
#endif

void vt_and_j0_product(const double* V, Eigen::Index ldv, const double* T, Eigen::Index ldt,
                       const double* J0, Eigen::Index ldj, int n, int lead, int p, double* W,
                       Eigen::Index ldw, double* W2, Eigen::Index ldw2) {
#ifdef FMPC_ACTIVE_SET_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) return vt_and_j0_avx2(V, ldv, T, ldt, J0, ldj, n, lead, p, W, ldw, W2, ldw2);
#endif
  vt_and_j0_generic(V, ldv, T, ldt, J0, ldj, n, lead, p, W, ldw, W2, ldw2);
}

bool cholesky_inverse(double* L, Eigen::Index ldl, double* X, Eigen::Index ldx, int n,
                      double& min_pivot) {
#ifdef FMPC_ACTIVE_SET_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) return cholesky_inverse_avx2(L, ldl, X, ldx, n, min_pivot);
#endif
  return cholesky_inverse_generic(L, ldl, X, ldx, n, min_pivot);
}

}  // namespace

void ActiveSetQp::setup(const Eigen::Ref<const Eigen::MatrixXd>& H,
                        const Eigen::Ref<const Eigen::VectorXd>& g,
                        const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                        const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                        const Eigen::Ref<const Eigen::MatrixXd>& A_in,
                        const Eigen::Ref<const Eigen::VectorXd>& b_in,
                        const ActiveSetSettings& settings) {
  constexpr std::string_view where = "ActiveSetQp::setup";
  if (H.rows() != H.cols()) fail(where, "expected H square, got " + dims(H.rows(), H.cols()));
  const Eigen::Index n = H.rows();
  if (n == 0) fail(where, "expected at least one variable, got H of size 0x0");
  if (g.size() != n) {
    fail(where, "expected g of size " + std::to_string(n) + ", got " + std::to_string(g.size()));
  }
  const bool eq_empty = A_eq.rows() == 0 && b_eq.size() == 0;
  if (!eq_empty && (A_eq.cols() != n || A_eq.rows() != b_eq.size())) {
    fail(where, "expected A_eq of size " + dims(b_eq.size(), n) + " (rows = size of b_eq), got " +
                    dims(A_eq.rows(), A_eq.cols()));
  }
  const bool in_empty = A_in.rows() == 0 && b_in.size() == 0;
  if (!in_empty && (A_in.cols() != n || A_in.rows() != b_in.size())) {
    fail(where, "expected A_in of size " + dims(b_in.size(), n) + " (rows = size of b_in), got " +
                    dims(A_in.rows(), A_in.cols()));
  }
  if (!(settings.feasibility_tol > 0.0) || !std::isfinite(settings.feasibility_tol)) {
    fail(where,
         "expected settings.feasibility_tol > 0, got " + std::to_string(settings.feasibility_tol));
  }
  if (!(settings.dependence_tol > 0.0) || !(settings.dependence_tol < 1.0)) {
    fail(where, "expected settings.dependence_tol in (0, 1), got " +
                    std::to_string(settings.dependence_tol));
  }
  if (settings.max_iterations < 0) {
    fail(where,
         "expected settings.max_iterations >= 0, got " + std::to_string(settings.max_iterations));
  }
  require_finite(where, "A_in", A_in);
  is_setup_ = false;  // until load() has checked and factored the rest
  settings_ = settings;
  m_in_ = static_cast<int>(b_in.size());
  N_in_.resize(n, m_in_);
  if (m_in_ > 0) N_in_ = -A_in.transpose();
  norm_in_ = N_in_.colwise().norm().transpose();
  // Rows with a single nonzero (variable bounds): d = Jᵀn is that coefficient times a row of J
  // and the slack one entry of x, the same numbers the dense products give.
  bound_var_.assign(static_cast<std::size_t>(m_in_), -1);
  bound_coef_.setZero(m_in_);
  all_bounds_ = true;
  for (int i = 0; i < m_in_; ++i) {
    int var = -1, nonzeros = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (N_in_(k, i) != 0.0) {
        var = static_cast<int>(k);
        ++nonzeros;
      }
    }
    if (nonzeros == 1) {
      bound_var_[static_cast<std::size_t>(i)] = var;
      bound_coef_[i] = N_in_(var, i);
    } else {
      all_bounds_ = false;
    }
  }
  n_ = static_cast<int>(n);
  m_eq_ = static_cast<int>(b_eq.size());
  load(H, g, A_eq, b_eq, b_in, where);
}

void ActiveSetQp::update_data(const Eigen::Ref<const Eigen::MatrixXd>& H,
                              const Eigen::Ref<const Eigen::VectorXd>& g,
                              const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                              const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                              const Eigen::Ref<const Eigen::VectorXd>& b_in) {
  constexpr std::string_view where = "ActiveSetQp::update_data";
  if (!is_setup_) fail(where, "expected setup() before update_data(), got no setup");
  if (H.rows() != n_ || H.cols() != n_) {
    fail(where, "expected H of size " + dims(n_, n_) + ", got " + dims(H.rows(), H.cols()));
  }
  if (g.size() != n_) {
    fail(where, "expected g of size " + std::to_string(n_) + ", got " + std::to_string(g.size()));
  }
  const bool eq_empty = m_eq_ == 0 && A_eq.rows() == 0 && b_eq.size() == 0;
  if (!eq_empty && (A_eq.rows() != m_eq_ || A_eq.cols() != n_ || b_eq.size() != m_eq_)) {
    fail(where, "expected A_eq of size " + dims(m_eq_, n_) + " and b_eq of size " +
                    std::to_string(m_eq_) + ", got " + dims(A_eq.rows(), A_eq.cols()) + " and " +
                    std::to_string(b_eq.size()));
  }
  if (b_in.size() != m_in_) {
    fail(where,
         "expected b_in of size " + std::to_string(m_in_) + ", got " + std::to_string(b_in.size()));
  }
  is_setup_ = false;  // stays false if the data are refused
  load(H, g, A_eq, b_eq, b_in, where);
}

// Everything of setup() but A_in: checks, copies, the factorization of H and the buffers.
void ActiveSetQp::load(const Eigen::Ref<const Eigen::MatrixXd>& H,
                       const Eigen::Ref<const Eigen::VectorXd>& g,
                       const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                       const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                       const Eigen::Ref<const Eigen::VectorXd>& b_in, std::string_view where) {
  require_finite(where, "H", H);
  require_finite(where, "g", g);
  require_finite(where, "A_eq", A_eq);
  require_finite(where, "b_eq", b_eq);
  require_finite(where, "b_in", b_in);
  require_symmetric(where, "H", H);
  const Eigen::Index n = n_;
  max_iterations_ =
      settings_.max_iterations > 0 ? settings_.max_iterations : 10 * (n_ + m_eq_ + m_in_) + 20;

  factor_H(H, "H");

  g_ = g;
  N_eq_.resize(n, m_eq_);
  if (m_eq_ > 0) N_eq_ = A_eq.transpose();
  b_eq_ = b_eq;
  b_in_ = b_in;
  norm_eq_ = N_eq_.colwise().norm().transpose();

  J_.resize(n, n);
  // R's strictly lower part is zero and stays zero (adds write a column's head, drops zero the
  // subdiagonal they rotate), so it is cleared only when allocated.
  if (R_.rows() != n) R_.setZero(n, n);
  V_.resize(n, n);
  T_.resize(n, n);
  W_.resize(n, n);
  W2_.resize(n, n);
  tau_.setZero(n);
  c_.setZero(n);
  active_.assign(static_cast<std::size_t>(n), 0);
  in_active_.assign(static_cast<std::size_t>(m_in_), 0);
  eq_in_set_.assign(static_cast<std::size_t>(m_eq_), 0);
  x_.setZero(n);
  u_.setZero(n + 1);
  d_.setZero(n);
  z_.setZero(n);
  r_.setZero(n + 1);
  s_.setZero(m_in_);
  w_.setZero(n);
  v_.setZero(n);
  Hx_.setZero(n);
  q_ = 0;

  result_.status = Status::numerical_error;
  result_.x.setZero(n);
  result_.y_eq.setZero(m_eq_);
  result_.z_in.setZero(m_in_);
  result_.active_set.inequalities.clear();
  result_.active_set.inequalities.reserve(static_cast<std::size_t>(std::min(n_, m_in_)) + 1);
  result_.iterations = 0;
  result_.objective = 0.0;
  is_setup_ = true;
  hot_valid_ = false;
}

void ActiveSetQp::factor_H(const Eigen::Ref<const Eigen::MatrixXd>& H, std::string_view field) {
  constexpr std::string_view where = "ActiveSetQp::setup";
  H_ = H;
  // Trailing variables that couple to nothing and carry only a diagonal Hessian entry (e.g.
  // regularized contact-force magnitudes) have L = diag(√h) there: only the leading block
  // needs a Cholesky factorization, and L⁻ᵀ is block diagonal. Exact zeros are required, so
  // the factor is the one a full factorization would give.
  int lead = n_;
  while (lead > 0) {
    const int c = lead - 1;
    const bool decoupled = H_(c, c) > 0.0 && (H_.col(c).head(c).array() == 0.0).all() &&
                           (H_.row(c).head(c).array() == 0.0).all();
    if (!decoupled) break;
    --lead;
  }
  const double scale = H_.cwiseAbs().maxCoeff();
  // Only the upper triangle of the lead block and the tail's diagonal are written below; the
  // rest of J0 stays zero while n and the lead block keep their sizes.
  if (J0_.rows() != n_ || lead != lead_) J0_.setZero(n_, n_);
  lead_ = lead;
  for (int c = lead; c < n_; ++c) {
    if (!(H_(c, c) > 1e-14 * std::max(1.0, scale))) {
      fail(where, "expected " + std::string(field) +
                      " positive definite, got smallest squared Cholesky pivot " +
                      std::to_string(H_(c, c)));
    }
    J0_(c, c) = 1.0 / std::sqrt(H_(c, c));
  }
  if (lead == 0) return;
  // Right-looking Cholesky of the lead block, H = LLᵀ, on the lower triangle: column k is
  // scaled, then the trailing lower triangle takes the rank-1 update column by column (each a
  // contiguous axpy). Then J0 = L⁻ᵀ: column j of X = L⁻¹ by forward substitution (axpys down
  // the columns of L) is row j of J0; it is computed in the lower triangle's column j of a
  // scratch and transposed.
  L_.resize(lead, lead);
  X_.resize(lead, lead);
  L_.triangularView<Eigen::Lower>() = H_.topLeftCorner(lead, lead).triangularView<Eigen::Lower>();
  double min_pivot = kInf;
  if (!cholesky_inverse(L_.data(), L_.outerStride(), X_.data(), X_.outerStride(), lead,
                        min_pivot)) {
    fail(where, "expected " + std::string(field) +
                    " positive definite, got a failed Cholesky factorization");
  }
  if (!(min_pivot * min_pivot > 1e-14 * std::max(1.0, scale))) {
    fail(where, "expected " + std::string(field) +
                    " positive definite, got smallest squared Cholesky pivot " +
                    std::to_string(min_pivot * min_pivot));
  }
  J0_.topLeftCorner(lead, lead).triangularView<Eigen::Upper>() =
      X_.topLeftCorner(lead, lead).transpose();
}

void ActiveSetQp::update_g(const Eigen::Ref<const Eigen::VectorXd>& g) {
  if (g.size() != n_) {
    fail("ActiveSetQp::update_g",
         "expected g of size " + std::to_string(n_) + ", got " + std::to_string(g.size()));
  }
  require_finite("ActiveSetQp::update_g", "g", g);
  g_ = g;
}

void ActiveSetQp::update_b_in(const Eigen::Ref<const Eigen::VectorXd>& b_in) {
  if (b_in.size() != m_in_) {
    fail("ActiveSetQp::update_b_in",
         "expected b_in of size " + std::to_string(m_in_) + ", got " + std::to_string(b_in.size()));
  }
  require_finite("ActiveSetQp::update_b_in", "b_in", b_in);
  b_in_ = b_in;
}

void ActiveSetQp::update_b_eq(const Eigen::Ref<const Eigen::VectorXd>& b_eq) {
  if (b_eq.size() != m_eq_) {
    fail("ActiveSetQp::update_b_eq",
         "expected b_eq of size " + std::to_string(m_eq_) + ", got " + std::to_string(b_eq.size()));
  }
  require_finite("ActiveSetQp::update_b_eq", "b_eq", b_eq);
  b_eq_ = b_eq;
  // A skipped (linearly dependent) equality was found consistent for the old b_eq only: the
  // next hot start rebuilds the working set to check it again.
  if (std::find(eq_in_set_.begin(), eq_in_set_.end(), 0) != eq_in_set_.end()) hot_valid_ = false;
}

void ActiveSetQp::update_H(const Eigen::Ref<const Eigen::MatrixXd>& H) {
  constexpr std::string_view where = "ActiveSetQp::update_H";
  if (H.rows() != n_ || H.cols() != n_) {
    fail(where, "expected H of size " + dims(n_, n_) + ", got " + dims(H.rows(), H.cols()));
  }
  require_finite(where, "H", H);
  require_symmetric(where, "H", H);
  // Validate on a copy so that a refused H leaves the solver usable with the old one.
  Eigen::LLT<Eigen::MatrixXd> trial(H);
  require_positive_definite(where, "H", trial, H.cwiseAbs().maxCoeff());
  factor_H(H, "H");
  hot_valid_ = false;
}

double ActiveSetQp::normal_dot(int id, const Eigen::VectorXd& v) const {
  if (id < m_eq_) return N_eq_.col(id).dot(v);
  const int i = id - m_eq_;
  const int var = bound_var_[static_cast<std::size_t>(i)];
  return var >= 0 ? bound_coef_[i] * v[var] : N_in_.col(i).dot(v);
}

double ActiveSetQp::rhs(int id) const { return id < m_eq_ ? b_eq_[id] : -b_in_[id - m_eq_]; }

void ActiveSetQp::compute_d(int id) {
  if (id < m_eq_) {
    d_.noalias() = J_.transpose() * N_eq_.col(id);
    return;
  }
  const int i = id - m_eq_;
  const int var = bound_var_[static_cast<std::size_t>(i)];
  if (var >= 0) {
    d_.noalias() = bound_coef_[i] * J_.row(var).transpose();
  } else {
    d_.noalias() = J_.transpose() * N_in_.col(i);
  }
}

// GI section 4.2: with d = Jᵀn, rotate d(q..n-1) onto d(q) by Givens rotations on the columns
// of J2, then append d(0..q) as the new column of R. Returns false (and leaves the working set
// unchanged; J2 rotated within its own span) when n depends linearly on the working set.
bool ActiveSetQp::add_to_factorization(int id) {
  const double dnorm = d_.norm();
  for (int j = n_ - 1; j > q_; --j) {
    double c, s, h;
    givens(d_[j - 1], d_[j], c, s, h);
    if (s == 0.0) continue;
    d_[j - 1] = h;
    d_[j] = 0.0;
    rotate_columns(J_, j - 1, j, c, s);
  }
  if (q_ >= n_ || !(std::abs(d_[q_]) > settings_.dependence_tol * dnorm)) return false;
  R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
  active_[static_cast<std::size_t>(q_)] = id;
  ++q_;
  return true;
}

// GI section 4.3: remove column `position` of R (and the constraint and its multiplier), then
// restore the triangular form by rotating rows (j, j+1) of R and columns (j, j+1) of J.
void ActiveSetQp::drop_from_factorization(int position) {
  const int id = active_[static_cast<std::size_t>(position)];
  if (id >= m_eq_) in_active_[static_cast<std::size_t>(id - m_eq_)] = 0;
  for (int k = position; k < q_ - 1; ++k) {
    R_.col(k).head(q_) = R_.col(k + 1).head(q_);
    active_[static_cast<std::size_t>(k)] = active_[static_cast<std::size_t>(k + 1)];
    u_[k] = u_[k + 1];
  }
  R_.col(q_ - 1).head(q_).setZero();
  --q_;
  for (int j = position; j < q_; ++j) {
    double c, s, h;
    givens(R_(j, j), R_(j + 1, j), c, s, h);
    if (s == 0.0) continue;
    R_(j, j) = h;
    R_(j + 1, j) = 0.0;
    for (int k = j + 1; k < q_; ++k) {
      const double a = R_(j, k);
      const double b = R_(j + 1, k);
      R_(j, k) = c * a + s * b;
      R_(j + 1, k) = -s * a + c * b;
    }
    rotate_columns(J_, j, j + 1, c, s);
  }
}

void ActiveSetQp::reset_working_set() {
  q_ = 0;
  std::fill(in_active_.begin(), in_active_.end(), 0);
  std::fill(eq_in_set_.begin(), eq_in_set_.end(), 0);
}

// c = Qᵀ L⁻¹ n for the normal of constraint id, with Q = H_0 ... H_{q-1} the reflectors of the
// working set built so far (J0 = L⁻ᵀ is upper triangular: the lead block's inverse Cholesky
// factor and the diagonal of a decoupled tail).
void ActiveSetQp::reflected_normal(int id) {
  const int lead = lead_;
  const int tail = n_ - lead;
  auto U = J0_.topLeftCorner(lead, lead);
  const auto D = J0_.diagonal().tail(tail);
  const auto apply = [&](const auto& normal) {
    c_.head(lead).noalias() = U.triangularView<Eigen::Upper>().transpose() * normal.head(lead);
    c_.tail(tail) = D.cwiseProduct(normal.tail(tail));
  };
  if (id < m_eq_) {
    apply(N_eq_.col(id));
  } else {
    const int i = id - m_eq_;
    const int var = bound_var_[static_cast<std::size_t>(i)];
    if (var >= 0) {
      // Row var of J0, scaled: nonzero from column var on in the lead block, one entry in the tail.
      c_.setZero();
      if (var < lead) {
        c_.segment(var, lead - var) = bound_coef_[i] * U.row(var).tail(lead - var).transpose();
      } else {
        c_[var] = bound_coef_[i] * J0_(var, var);
      }
    } else {
      apply(N_in_.col(i));
    }
  }
  for (int k = 0; k < q_; ++k) {
    // Reflector k is zero above row k (it was made when the working set had k members).
    const int len = n_ - k;
    const double t = tau_[k] * V_.col(k).tail(len).dot(c_.tail(len));
    c_.tail(len) -= t * V_.col(k).tail(len);
  }
}

// Appends the constraint whose reflected normal is in c_ to the working set with a Householder
// reflector H_q = I - τ v vᵀ (v_q = 1, zero above q) that maps c(q..n-1) onto its first entry.
// Returns false, changing nothing, when the normal depends linearly on the working set (the
// criterion of add_to_factorization: ‖c(q..n-1)‖ ≤ dependence_tol · ‖c‖).
bool ActiveSetQp::append_reflected(int id, double cnorm) {
  if (q_ >= n_) return false;
  const int len = n_ - q_;
  const double alpha = c_.tail(len).norm();
  if (!(alpha > settings_.dependence_tol * cnorm)) return false;
  const double x0 = c_[q_];
  const double beta = x0 >= 0.0 ? -alpha : alpha;
  auto v = V_.col(q_);
  v.head(q_).setZero();
  v[q_] = 1.0;
  if (len > 1) {
    const double rest = c_.tail(len - 1).squaredNorm();
    if (rest > 0.0) {
      tau_[q_] = (beta - x0) / beta;
      v.tail(len - 1) = c_.tail(len - 1) / (x0 - beta);
    } else {
      tau_[q_] = 0.0;  // already along e_q: the identity
      v.tail(len - 1).setZero();
    }
  } else {
    tau_[q_] = 0.0;
  }
  const double diag = tau_[q_] == 0.0 ? x0 : beta;
  R_.col(q_).head(q_) = c_.head(q_);
  R_(q_, q_) = diag;
  active_[static_cast<std::size_t>(q_)] = id;
  ++q_;
  return true;
}

// J = J0 H_0 ... H_{q-1} = J0 (I - V T Vᵀ) with T upper triangular (the compact WY form,
// Schreiber & Van Loan 1989): T_kk = τ_k, T(0:k, k) = -τ_k T(0:k, 0:k) V(:, 0:k)ᵀ v_k.
void ActiveSetQp::form_j() {
  const int p = q_;
  if (p == 0) {
    J_ = J0_;
    return;
  }
  for (int k = 0; k < p; ++k) {
    T_(k, k) = tau_[k];
    if (k == 0) continue;
    const int len = n_ - k;
    // w = V(:, 0:k)ᵀ v_k (v_k is zero above row k), into the column of T above the diagonal.
    auto t = T_.col(k).head(k);
    t.noalias() = V_.block(k, 0, len, k).transpose() * V_.col(k).tail(len);
    w_.head(k).noalias() = T_.topLeftCorner(k, k).triangularView<Eigen::Upper>() * t;
    t = -tau_[k] * w_.head(k);
  }
  // W = V T (axpys over the columns of V), then W2 = J0 W with J0's blocks: the lead block U is
  // upper triangular (column i of U is nonzero in rows 0..i), the tail diagonal.
  const int lead = lead_;
  const int tail = n_ - lead;
  const Eigen::Index ldv = V_.outerStride(), ldt = T_.outerStride(), ldj = J0_.outerStride();
  vt_and_j0_product(V_.data(), ldv, T_.data(), ldt, J0_.data(), ldj, n_, lead, p, W_.data(),
                    W_.outerStride(), W2_.data(), W2_.outerStride());
  // J = J0 − W2 Vᵀ.
#ifdef FMPC_ACTIVE_SET_AVX2
  if (cpu_has_avx2_fma()) {
    minus_w_vt_avx2(W2_.data(), W2_.outerStride(), V_.data(), V_.outerStride(), n_, p, J_.data(),
                    J_.outerStride());
  } else {
    J_.noalias() = -W2_.leftCols(p) * V_.leftCols(p).transpose();
  }
#else
  J_.noalias() = -W2_.leftCols(p) * V_.leftCols(p).transpose();
#endif
  J_.topLeftCorner(lead, lead).triangularView<Eigen::Upper>() += J0_.topLeftCorner(lead, lead);
  J_.diagonal().tail(tail) += J0_.diagonal().tail(tail);
}

// Equality i was skipped as linearly dependent on the working set: its normal is N_A r with
// R r = coefficients (the first q_ entries of Qᵀn, c_ from the reflections or d_ = Jᵀn from
// the Givens sweep). It is consistent when b_e = rᵀb'_A up to a tolerance relative to the terms;
// otherwise (e, r) is an infeasibility certificate, kept in cert_id_ and cert_sign_.
bool ActiveSetQp::dependent_equality_consistent(int i, const Eigen::VectorXd& coefficients) {
  double residual = b_eq_[i];
  double scale = norm_eq_[i] + std::abs(b_eq_[i]);
  for (int k = q_ - 1; k >= 0; --k) {
    double t = coefficients[k];
    for (int j = k + 1; j < q_; ++j) t -= R_(k, j) * r_[j];
    r_[k] = t / R_(k, k);
  }
  for (int k = 0; k < q_; ++k) {
    const double term = r_[k] * rhs(active_[static_cast<std::size_t>(k)]);
    residual -= term;
    scale += std::abs(term);
  }
  if (std::abs(residual) > 10.0 * settings_.feasibility_tol * scale) {
    cert_id_ = i;
    cert_sign_ = residual > 0.0 ? 1.0 : -1.0;
    return false;
  }
  return true;
}

// Equalities first, then the warm inequalities, by Householder reflections (see the top of the
// file); linearly dependent ones are skipped. A skipped equality a_e = N_A r (r = R⁻¹c₁) must
// have b_e = rᵀb'_A; otherwise the equalities conflict and (e, r) is an infeasibility
// certificate. Returns false in that case (with J and R consistent with the working set).
bool ActiveSetQp::build_working_set(std::span<const int> warm_inequalities) {
  // Small QPs (the ICP feedback QP has a handful of variables) gain nothing from the one-pass
  // factorization and keep the sequential Givens adds.
  if (n_ < kOnePassMinVars) return build_working_set_sequential(warm_inequalities);
  reset_working_set();
  for (int i = 0; i < m_eq_; ++i) {
    reflected_normal(i);
    const double cnorm = c_.norm();
    if (append_reflected(i, cnorm)) {
      eq_in_set_[static_cast<std::size_t>(i)] = 1;
      continue;
    }
    eq_in_set_[static_cast<std::size_t>(i)] = 0;
    if (!dependent_equality_consistent(i, c_)) {
      form_j();
      return false;
    }
  }
  for (const int i : warm_inequalities) {
    if (q_ >= n_) break;
    if (in_active_[static_cast<std::size_t>(i)]) continue;
    reflected_normal(m_eq_ + i);
    if (append_reflected(m_eq_ + i, c_.norm())) {
      in_active_[static_cast<std::size_t>(i)] = 1;
      ++iterations_;
    }
  }
  form_j();
  return true;
}

// The same working set by one Givens sweep per constraint (GI section 4.2), from J = J0.
bool ActiveSetQp::build_working_set_sequential(std::span<const int> warm_inequalities) {
  reset_working_set();
  J_ = J0_;
  for (int i = 0; i < m_eq_; ++i) {
    compute_d(i);
    if (add_to_factorization(i)) {
      eq_in_set_[static_cast<std::size_t>(i)] = 1;
      continue;
    }
    eq_in_set_[static_cast<std::size_t>(i)] = 0;
    if (!dependent_equality_consistent(i, d_)) return false;
  }
  for (const int i : warm_inequalities) {
    if (q_ >= n_) break;
    if (in_active_[static_cast<std::size_t>(i)]) continue;
    compute_d(m_eq_ + i);
    if (add_to_factorization(m_eq_ + i)) {
      in_active_[static_cast<std::size_t>(i)] = 1;
      ++iterations_;
    }
  }
  return true;
}

// Minimizer of the QP restricted to the working set held as equalities, and its multipliers:
//   x = -J2 J2ᵀ g + J1 R⁻ᵀ b_A,   u = R⁻¹ (R⁻ᵀ b_A + J1ᵀ g)   (Hx + g = N u).
void ActiveSetQp::subproblem_point() {
  const int q = q_;
  // v = R⁻ᵀ b_A (forward substitution with Rᵀ).
  for (int i = 0; i < q; ++i) {
    double t = rhs(active_[static_cast<std::size_t>(i)]);
    for (int k = 0; k < i; ++k) t -= R_(k, i) * v_[k];
    v_[i] = t / R_(i, i);
  }
  // w = Jᵀ g (both parts needed).
  w_.noalias() = J_.transpose() * g_;
  // u = R⁻¹ (v + w1) (back substitution).
  for (int i = q - 1; i >= 0; --i) {
    double t = v_[i] + w_[i];
    for (int k = i + 1; k < q; ++k) t -= R_(i, k) * u_[k];
    u_[i] = t / R_(i, i);
  }
  // x = J1 v - J2 w2.
  w_.head(q) = -v_.head(q);
  x_.noalias() = -J_ * w_;
}

// From the current working set, drop inequalities with negative multipliers (most negative
// first) until the pair (x, A) is dual feasible, the starting point the GI iterations need.
bool ActiveSetQp::hot_start_point() {
  for (;;) {
    subproblem_point();
    int worst = -1;
    double worst_u = 0.0;
    double scale = 0.0;
    for (int k = 0; k < q_; ++k) scale = std::max(scale, std::abs(u_[k]));
    const double tol = -1e-14 * (1.0 + scale);
    for (int k = 0; k < q_; ++k) {
      if (active_[static_cast<std::size_t>(k)] >= m_eq_ && u_[k] < tol && u_[k] < worst_u) {
        worst_u = u_[k];
        worst = k;
      }
    }
    if (worst < 0) return true;
    drop_from_factorization(worst);
    if (++iterations_ > max_iterations_) return false;
  }
}

const ActiveSetResult& ActiveSetQp::solve() { return solve(std::span<const int>{}); }

const ActiveSetResult& ActiveSetQp::solve(const ActiveSet& warm) {
  return solve(std::span<const int>(warm.inequalities));
}

const ActiveSetResult& ActiveSetQp::solve(std::span<const int> warm_inequalities) {
  if (!is_setup_) fail("ActiveSetQp::solve", "expected setup() before solve(), got no setup");
  for (const int i : warm_inequalities) {
    if (i < 0 || i >= m_in_) {
      fail("ActiveSetQp::solve", "expected warm inequality indices in [0, " +
                                     std::to_string(m_in_) + "), got " + std::to_string(i));
    }
  }
  iterations_ = 0;
  cert_id_ = -1;
  if (!build_working_set(warm_inequalities)) {
    subproblem_point();
    return finish(Status::primal_infeasible);
  }
  if (!hot_start_point()) return finish(Status::max_iterations);
  return dual_iterations();
}

const ActiveSetResult& ActiveSetQp::solve_hot() {
  if (!is_setup_) fail("ActiveSetQp::solve_hot", "expected setup() before solve(), got no setup");
  if (!hot_valid_) return solve();
  iterations_ = 0;
  cert_id_ = -1;
  if (!hot_start_point()) return finish(Status::max_iterations);
  return dual_iterations();
}

// GI algorithm, steps 1-3: pick the most violated inequality p, then take dual (and primal)
// steps, dropping blocking constraints, until p enters the working set; stop when none is
// violated, or declare infeasibility when p is a combination of working-set normals whose
// multipliers can all grow (no r_j > 0).
const ActiveSetResult& ActiveSetQp::dual_iterations() {
  const double ftol = settings_.feasibility_tol;
  const double dtol = settings_.dependence_tol;
  for (;;) {
    // Step 1: slacks s = N_inᵀ x - b' = b_in - A_in x; choose the largest scaled violation.
    if (all_bounds_) {
      for (int i = 0; i < m_in_; ++i) {
        s_[i] = bound_coef_[i] * x_[bound_var_[static_cast<std::size_t>(i)]];
      }
    } else {
      s_.noalias() = N_in_.transpose() * x_;
    }
    int p = -1;
    double worst = 0.0;
    for (int i = 0; i < m_in_; ++i) {
      if (in_active_[static_cast<std::size_t>(i)]) continue;
      const double si = s_[i] + b_in_[i];
      if (si < -ftol * (norm_in_[i] + std::abs(b_in_[i]))) {
        const double scaled = norm_in_[i] > 0.0 ? si / norm_in_[i] : si;
        if (scaled < worst) {
          worst = scaled;
          p = i;
        }
      }
    }
    if (p < 0) return finish(Status::solved);

    const int idp = m_eq_ + p;
    double u_p = 0.0;
    double s_p = s_[p] + b_in_[p];
    for (;;) {
      // Step 2(a): directions z = J2 d2 (primal) and r = R⁻¹ d1 (dual).
      compute_d(idp);
      const int k2 = n_ - q_;
      const double dnorm = d_.norm();
      double d2sq = 0.0;
      if (k2 > 0) {
        d2sq = d_.tail(k2).squaredNorm();
        z_.noalias() = J_.rightCols(k2) * d_.tail(k2);
      } else {
        z_.setZero();
      }
      for (int i = q_ - 1; i >= 0; --i) {
        double t = d_[i];
        for (int k = i + 1; k < q_; ++k) t -= R_(i, k) * r_[k];
        r_[i] = t / R_(i, i);
      }
      // Step 2(b): partial step t1 (largest dual step keeping inequality multipliers ≥ 0) and
      // full step t2 (makes p active); z = 0 when n_p depends on the working set.
      double t1 = kInf;
      int l = -1;
      for (int k = 0; k < q_; ++k) {
        if (active_[static_cast<std::size_t>(k)] < m_eq_ || !(r_[k] > 0.0)) continue;
        const double ratio = std::max(u_[k], 0.0) / r_[k];
        if (ratio < t1) {
          t1 = ratio;
          l = k;
        }
      }
      const bool has_primal_step = std::sqrt(d2sq) > dtol * dnorm;
      const double t2 = has_primal_step ? -s_p / d2sq : kInf;
      if (!has_primal_step && l < 0) {
        // Step 2(c): n_p = N_A r with r_j ≤ 0 on every active inequality.
        cert_id_ = idp;
        cert_sign_ = 1.0;
        return finish(Status::primal_infeasible);
      }

      if (!has_primal_step) {
        // Dual step only: move the multipliers and drop the blocking constraint.
        u_.head(q_) -= t1 * r_.head(q_);
        u_p += t1;
        drop_from_factorization(l);
        if (++iterations_ > max_iterations_) return finish(Status::max_iterations);
        continue;
      }
      const double t = std::min(t1, t2);
      x_ += t * z_;
      u_.head(q_) -= t * r_.head(q_);
      u_p += t;
      if (t2 <= t1) {
        // Full step: p joins the working set (d still equals Jᵀn_p).
        if (!add_to_factorization(idp)) return finish(Status::numerical_error);
        u_[q_ - 1] = u_p;
        in_active_[static_cast<std::size_t>(p)] = 1;
        if (++iterations_ > max_iterations_) return finish(Status::max_iterations);
        break;
      }
      // Partial step: constraint l leaves; p stays violated (by less).
      drop_from_factorization(l);
      if (++iterations_ > max_iterations_) return finish(Status::max_iterations);
      s_p = normal_dot(idp, x_) - rhs(idp);
    }
  }
}

const ActiveSetResult& ActiveSetQp::finish(Status status) {
  hot_valid_ = true;  // J and R stay consistent with active_ whatever the outcome
  if (status == Status::solved) {
    // An equality skipped as linearly dependent must hold at x (else the equalities conflict).
    for (int i = 0; i < m_eq_; ++i) {
      if (eq_in_set_[static_cast<std::size_t>(i)]) continue;
      const double res = N_eq_.col(i).dot(x_) - b_eq_[i];
      if (std::abs(res) > settings_.feasibility_tol * (norm_eq_[i] + std::abs(b_eq_[i])) * 10.0) {
        status = Status::primal_infeasible;
        break;
      }
    }
    if (!x_.allFinite()) status = Status::numerical_error;
  }
  result_.status = status;
  result_.x = x_;
  result_.y_eq.setZero();
  result_.z_in.setZero();
  result_.active_set.inequalities.clear();
  for (int k = 0; k < q_; ++k) {
    const int id = active_[static_cast<std::size_t>(k)];
    if (id < m_eq_) {
      result_.y_eq[id] = -u_[k];  // Hx + g = a u  =>  Hx + g + aᵀ(-u) = 0
    } else {
      result_.z_in[id - m_eq_] = std::max(u_[k], 0.0);  // n = -a  =>  Hx + g + aᵀu = 0
      result_.active_set.inequalities.push_back(id - m_eq_);
    }
  }
  std::sort(result_.active_set.inequalities.begin(), result_.active_set.inequalities.end());
  if (status == Status::primal_infeasible && cert_id_ >= 0) write_certificate();
  result_.iterations = iterations_;
  Hx_.noalias() = H_ * x_;
  result_.objective = 0.5 * x_.dot(Hx_) + g_.dot(x_);
  if (status == Status::numerical_error) hot_valid_ = false;
  return result_;
}

// Infeasibility certificate in GI form: λ_c = σ for the conflicting constraint c and λ_A = -σr
// for the working set give Σ λ_i n_i = σ(n_c - N_A r) = 0 and Σ λ_i b'_i > 0 (λ ≥ 0 on
// inequalities, since r_j ≤ 0 there). With n = -a, b' = -b for inequalities this reads
// A_inᵀz + A_eqᵀy = 0, z ≥ 0, b_inᵀz + b_eqᵀy < 0 for z = λ_in, y = -λ_eq; scaled to max 1.
void ActiveSetQp::write_certificate() {
  result_.y_eq.setZero();
  result_.z_in.setZero();
  auto put = [&](int id, double lambda) {
    if (id < m_eq_) {
      result_.y_eq[id] = -lambda;
    } else {
      result_.z_in[id - m_eq_] = std::max(lambda, 0.0);
    }
  };
  put(cert_id_, cert_sign_);
  for (int k = 0; k < q_; ++k) put(active_[static_cast<std::size_t>(k)], -cert_sign_ * r_[k]);
  double scale = 0.0;
  if (m_eq_ > 0) scale = result_.y_eq.cwiseAbs().maxCoeff();
  if (m_in_ > 0) scale = std::max(scale, result_.z_in.cwiseAbs().maxCoeff());
  if (scale > 0.0) {
    result_.y_eq /= scale;
    result_.z_in /= scale;
  }
}

Result solve_active_set(const Problem& problem, const ActiveSetSettings& settings) {
  constexpr std::string_view where = "solve_active_set";
  const auto t_start = std::chrono::steady_clock::now();
  problem.validate();
  const int n = problem.num_vars();
  const int m = problem.num_rows();
  // Row classification: zero-cone rows are equalities, nonnegative rows inequalities.
  std::vector<int> eq_rows, in_rows;
  int row = 0;
  for (std::size_t k = 0; k < problem.cones.size(); ++k) {
    const Cone& cone = problem.cones[k];
    if (cone.type == ConeType::second_order) {
      fail(where, "expected only zero and nonnegative cones, got a second_order cone (block " +
                      std::to_string(k) + ", dimension " + std::to_string(cone.dim) + ")");
    }
    for (int i = 0; i < cone.dim; ++i, ++row) {
      (cone.type == ConeType::zero ? eq_rows : in_rows).push_back(row);
    }
  }
  const Eigen::MatrixXd P = Eigen::MatrixXd(problem.P);
  {
    Eigen::LLT<Eigen::MatrixXd> llt(P);
    require_positive_definite(where, "P", llt, n > 0 ? P.cwiseAbs().maxCoeff() : 1.0);
  }
  std::vector<int> ub_vars, lb_vars;
  const bool has_bounds = problem.lb.size() == n && problem.ub.size() == n;
  if (has_bounds) {
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(problem.ub[i])) ub_vars.push_back(i);
      if (std::isfinite(problem.lb[i])) lb_vars.push_back(i);
    }
  }
  const Eigen::MatrixXd A = Eigen::MatrixXd(problem.A);
  const int m_eq = static_cast<int>(eq_rows.size());
  const int m_rows_in = static_cast<int>(in_rows.size());
  const int m_in = m_rows_in + static_cast<int>(ub_vars.size() + lb_vars.size());
  Eigen::MatrixXd A_eq(m_eq, n), A_in = Eigen::MatrixXd::Zero(m_in, n);
  Eigen::VectorXd b_eq(m_eq), b_in(m_in);
  for (int i = 0; i < m_eq; ++i) {
    A_eq.row(i) = A.row(eq_rows[i]);
    b_eq[i] = problem.b[eq_rows[i]];
  }
  for (int i = 0; i < m_rows_in; ++i) {
    A_in.row(i) = A.row(in_rows[i]);
    b_in[i] = problem.b[in_rows[i]];
  }
  int k = m_rows_in;
  for (const int i : ub_vars) {
    A_in(k, i) = 1.0;
    b_in[k++] = problem.ub[i];
  }
  for (const int i : lb_vars) {
    A_in(k, i) = -1.0;
    b_in[k++] = -problem.lb[i];
  }

  ActiveSetQp qp;
  qp.setup(P, problem.q, A_eq, b_eq, A_in, b_in, settings);
  const auto t_setup = std::chrono::steady_clock::now();
  const ActiveSetResult& r = qp.solve();
  const auto t_solve = std::chrono::steady_clock::now();

  Result out;
  out.status = r.status;
  out.x = r.x;
  out.y = Eigen::VectorXd::Zero(n);
  out.z = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < m_eq; ++i) out.z[eq_rows[i]] = r.y_eq[i];
  for (int i = 0; i < m_rows_in; ++i) out.z[in_rows[i]] = r.z_in[i];
  double bound_dual = 0.0;  // bound terms of the dual objective
  k = m_rows_in;
  for (const int i : ub_vars) {
    out.y[i] += r.z_in[k];
    bound_dual -= problem.ub[i] * r.z_in[k++];
  }
  for (const int i : lb_vars) {
    out.y[i] -= r.z_in[k];
    bound_dual += problem.lb[i] * r.z_in[k++];
  }
  const Eigen::VectorXd Ax = A * r.x;
  out.s = problem.b - Ax;
  // Primal residual: distance of b - Ax from the cones, and of x from the bounds.
  double primal = 0.0;
  for (const int i : eq_rows) primal = std::max(primal, std::abs(out.s[i]));
  for (const int i : in_rows) primal = std::max(primal, -out.s[i]);
  for (const int i : ub_vars) primal = std::max(primal, r.x[i] - problem.ub[i]);
  for (const int i : lb_vars) primal = std::max(primal, problem.lb[i] - r.x[i]);
  const Eigen::VectorXd Px = P * r.x;
  const Eigen::VectorXd stationarity = Px + problem.q + problem.A.transpose() * out.z + out.y;
  out.info.iterations = r.iterations;
  out.info.objective = r.objective + problem.r;
  out.info.dual_objective = -0.5 * r.x.dot(Px) - problem.b.dot(out.z) + bound_dual + problem.r;
  out.info.primal_residual = primal;
  out.info.dual_residual = n > 0 ? stationarity.cwiseAbs().maxCoeff() : 0.0;
  out.info.duality_gap = std::abs(out.info.objective - out.info.dual_objective);
  out.info.setup_time_s = std::chrono::duration<double>(t_setup - t_start).count();
  out.info.solve_time_s = std::chrono::duration<double>(t_solve - t_setup).count();
  return out;
}

}  // namespace fmpc::miqp
