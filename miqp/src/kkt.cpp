#include "kkt.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define FMPC_KKT_AVX2_SYRK 1
#endif

extern "C" {
#include <amd.h>
#include <ldl.h>
}

namespace fmpc::miqp::detail {

namespace {

/// Dynamic regularization (Clarabel, sec. 5.2): a pivot that is tiny or has the wrong sign for
/// the quasi-definite structure is replaced by sign·delta.
inline bool regularize_pivot(double& d, double sign, double eps, double delta) {
  if (sign * d <= eps) {
    d = sign * delta;
    return true;
  }
  return false;
}

/// Cost of a sparse multiply-add relative to a dense one (indirect addressing), used by the
/// automatic choice of the KKT back end.
constexpr double kSparseOverhead = 1.5;

/// The supernodal path is chosen when one simplicial LDLᵀ of the quasi-definite matrix takes at
/// least this many multiply-adds (about 0.1 s on this machine's cores) and CHOLMOD's analysis of
/// the reduced matrix does not predict more than kSupernodalFlopRatio times as many: below it
/// the simplicial factor is fast enough, and the reduced matrix may fill more.
constexpr double kSupernodalFlops = 1e8;
constexpr double kSupernodalFlopRatio = 4.0;
/// Largest number of products a_rj a_rk (entries of the reduced matrix) per factorization.
constexpr double kSupernodalMaxPairs = 2e7;

/// Dense back end: the orthant rows are kept as one dense matrix when their entries fill at
/// least this fraction of (rows x n).
constexpr double kDenseRowsFill = 0.25;

/// Refinement stops when a step improves the residual by less than this factor.
constexpr double kStopRatio = 2.0;

double inf_norm(const double* v, int n) {
  double r = 0.0;
  for (int i = 0; i < n; ++i) r = std::max(r, std::abs(v[i]));
  return r;
}

#ifdef FMPC_KKT_AVX2_SYRK
/// True when the running CPU has AVX2 and FMA (checked once) and set_dense_simd has not turned
/// the kernels off.
bool simd_enabled = true;

bool cpu_has_avx2_fma() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has && simd_enabled;
}

/// Sum of the four lanes of v.
__attribute__((target("avx2,fma"))) inline double hsum(__m256d v) {
  const __m128d lo = _mm256_castpd256_pd128(v), hi = _mm256_extractf128_pd(v, 1);
  const __m128d s = _mm_add_pd(lo, hi);
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

/// y[i] += Σ_k B(k, i) v[k] for i < n (B m x n column-major, leading dimension ldb): the
/// products with the transposed orthant rows, four columns against v at a time.
__attribute__((target("avx2,fma"))) void gemv_t_avx2(const double* B, int ldb, int m, int n,
                                                     const double* v, double* y) {
  const int m4 = m & ~3;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    const double* b0 = B + static_cast<size_t>(i) * ldb;
    const double* b1 = b0 + ldb;
    const double* b2 = b1 + ldb;
    const double* b3 = b2 + ldb;
    __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd();
    __m256d a2 = _mm256_setzero_pd(), a3 = _mm256_setzero_pd();
    for (int k = 0; k < m4; k += 4) {
      const __m256d w = _mm256_loadu_pd(v + k);
      a0 = _mm256_fmadd_pd(_mm256_loadu_pd(b0 + k), w, a0);
      a1 = _mm256_fmadd_pd(_mm256_loadu_pd(b1 + k), w, a1);
      a2 = _mm256_fmadd_pd(_mm256_loadu_pd(b2 + k), w, a2);
      a3 = _mm256_fmadd_pd(_mm256_loadu_pd(b3 + k), w, a3);
    }
    double s0 = hsum(a0), s1 = hsum(a1), s2 = hsum(a2), s3 = hsum(a3);
    for (int k = m4; k < m; ++k) {
      s0 += b0[k] * v[k];
      s1 += b1[k] * v[k];
      s2 += b2[k] * v[k];
      s3 += b3[k] * v[k];
    }
    y[i] += s0;
    y[i + 1] += s1;
    y[i + 2] += s2;
    y[i + 3] += s3;
  }
  for (; i < n; ++i) {
    const double* bi = B + static_cast<size_t>(i) * ldb;
    __m256d a = _mm256_setzero_pd();
    for (int k = 0; k < m4; k += 4) {
      a = _mm256_fmadd_pd(_mm256_loadu_pd(bi + k), _mm256_loadu_pd(v + k), a);
    }
    double sum = hsum(a);
    for (int k = m4; k < m; ++k) sum += bi[k] * v[k];
    y[i] += sum;
  }
}

/// F's lower triangle += Bᵀ B, with B m x n column-major (leading dimension m) and F n x n
/// column-major with leading dimension ldf: each entry F(i, j), i >= j, is the dot product of
/// the contiguous columns i and j of B, four i at a time against one j (five loads per four
/// fused multiply-adds). The build targets baseline x86-64 (two-wide SSE2 without FMA), where
/// Eigen's triangular product of the same size takes about 2.5 times as many instructions; this
/// kernel is compiled for AVX2 + FMA and used only when the CPU has them.
__attribute__((target("avx2,fma"))) void syrk_lower_avx2(const double* B, int m, int n, double* F,
                                                         int ldf) {
  // Column j of the lower triangle, F(j..n-1, j), is the transposed product of B's columns
  // j..n-1 with column j.
  for (int j = 0; j < n; ++j) {
    const double* bj = B + static_cast<size_t>(j) * m;
    gemv_t_avx2(bj, m, m, n - j, bj, F + static_cast<size_t>(j) * ldf + j);
  }
}

/// y[k] += Σ_i B(k, i) x[i] for k < m (B as in gemv_t_avx2): four columns per pass over y.
__attribute__((target("avx2,fma"))) void gemv_n_avx2(const double* B, int ldb, int m, int n,
                                                     const double* x, double* y) {
  const int m4 = m & ~3;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    const double* b0 = B + static_cast<size_t>(i) * ldb;
    const double* b1 = b0 + ldb;
    const double* b2 = b1 + ldb;
    const double* b3 = b2 + ldb;
    const __m256d x0 = _mm256_set1_pd(x[i]), x1 = _mm256_set1_pd(x[i + 1]);
    const __m256d x2 = _mm256_set1_pd(x[i + 2]), x3 = _mm256_set1_pd(x[i + 3]);
    for (int k = 0; k < m4; k += 4) {
      __m256d a = _mm256_loadu_pd(y + k);
      a = _mm256_fmadd_pd(_mm256_loadu_pd(b0 + k), x0, a);
      a = _mm256_fmadd_pd(_mm256_loadu_pd(b1 + k), x1, a);
      a = _mm256_fmadd_pd(_mm256_loadu_pd(b2 + k), x2, a);
      a = _mm256_fmadd_pd(_mm256_loadu_pd(b3 + k), x3, a);
      _mm256_storeu_pd(y + k, a);
    }
    for (int k = m4; k < m; ++k) {
      y[k] += b0[k] * x[i] + b1[k] * x[i + 1] + b2[k] * x[i + 2] + b3[k] * x[i + 3];
    }
  }
  for (; i < n; ++i) {
    const double* bi = B + static_cast<size_t>(i) * ldb;
    const __m256d xi = _mm256_set1_pd(x[i]);
    for (int k = 0; k < m4; k += 4) {
      _mm256_storeu_pd(y + k, _mm256_fmadd_pd(_mm256_loadu_pd(bi + k), xi, _mm256_loadu_pd(y + k)));
    }
    for (int k = m4; k < m; ++k) y[k] += bi[k] * x[i];
  }
}
#endif

}  // namespace

#ifdef FMPC_KKT_AVX2_SYRK
void set_dense_simd(bool enabled) { simd_enabled = enabled; }
#else
void set_dense_simd(bool /*enabled*/) {}
#endif

// ---------------------------------------------------------------------------------------------
// Dense LDLᵀ
// ---------------------------------------------------------------------------------------------

void DenseLdl::setup(int dim) {
  n_ = dim;
  L_.setZero(dim, dim);
  d_.setZero(dim);
  w_.setZero(dim);
}

int DenseLdl::factor(const double* sign, double reg_eps, double reg_delta) {
  const int n = n_;
  double* L = L_.data();
  double* w = w_.data();
  double* d = d_.data();
  int bumped = 0;
  // Left-looking column LDLᵀ: column j of L from the columns k < j (one matrix-vector product).
  for (int j = 0; j < n; ++j) {
    double* colj = L + static_cast<size_t>(j) * n;
    double dj = colj[j];
    for (int k = 0; k < j; ++k) {
      const double ljk = L[static_cast<size_t>(k) * n + j];
      w[k] = ljk * d[k];
      dj -= ljk * w[k];
    }
    if (j > 0 && j + 1 < n) {
      const int rows = n - j - 1;
      Eigen::Map<Eigen::VectorXd> tail(colj + j + 1, rows);
      const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> left(
          L + j + 1, rows, j, Eigen::OuterStride<>(n));
      tail.noalias() -= left * Eigen::Map<const Eigen::VectorXd>(w, j);
    }
    if (!std::isfinite(dj)) return -1;
    if (regularize_pivot(dj, sign[j], reg_eps, reg_delta)) ++bumped;
    d[j] = dj;
    const double inv = 1.0 / dj;
    for (int i = j + 1; i < n; ++i) colj[i] *= inv;
  }
  return bumped;
}

void DenseLdl::solve(double* x) const {
  // Unit lower triangular solves on the strict lower part (Eigen's blocked TRSV), then D.
  Eigen::Map<Eigen::VectorXd> v(x, n_);
  L_.triangularView<Eigen::UnitLower>().solveInPlace(v);
  v.array() /= d_.array();
  L_.triangularView<Eigen::UnitLower>().transpose().solveInPlace(v);
}

// ---------------------------------------------------------------------------------------------
// Sparse LDLᵀ
// ---------------------------------------------------------------------------------------------

bool SparseLdl::setup(int dim, const std::vector<int>& colptr, const std::vector<int>& rowidx) {
  // The same pattern as the last analysis: AMD, the elimination tree and the row patterns of
  // L are functions of the pattern alone, so they are kept (a B&B set up again every MPC tick
  // on a problem of the same structure).
  if (analysed_ && dim == n_ && colptr == in_colptr_ && rowidx == in_rowidx_) return true;
  analysed_ = false;
  n_ = dim;
  const int n = dim;
  const int nnz = colptr[n];
  perm_.assign(n, 0);
  pinv_.assign(n, 0);
  if (n > 0) {
    double control[AMD_CONTROL];
    double info[AMD_INFO];
    amd_defaults(control);
    const int status = amd_order(n, colptr.data(), rowidx.data(), perm_.data(), control, info);
    if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED) return false;
  }
  for (int k = 0; k < n; ++k) pinv_[perm_[k]] = k;
  // Permuted upper triangle C = K(perm, perm) and the map from K's entries to C's.
  cp_.assign(n + 1, 0);
  for (int j = 0; j < n; ++j) {
    for (int p = colptr[j]; p < colptr[j + 1]; ++p) {
      const int a = pinv_[rowidx[p]], b = pinv_[j];
      cp_[std::max(a, b) + 1]++;
    }
  }
  for (int j = 0; j < n; ++j) cp_[j + 1] += cp_[j];
  ci_.assign(nnz, 0);
  map_.assign(nnz, 0);
  std::vector<int> next(cp_.begin(), cp_.end() - 1);
  for (int j = 0; j < n; ++j) {
    for (int p = colptr[j]; p < colptr[j + 1]; ++p) {
      const int a = pinv_[rowidx[p]], b = pinv_[j];
      const int col = std::max(a, b);
      const int pos = next[col]++;
      ci_[pos] = std::min(a, b);
      map_[p] = pos;
    }
  }
  cx_.assign(nnz, 0.0);
  lp_.assign(n + 1, 0);
  parent_.assign(n, 0);
  lnz_.assign(n, 0);
  flag_.assign(n, 0);
  pattern_.assign(n, 0);
  ldl_symbolic(n, cp_.data(), ci_.data(), lp_.data(), parent_.data(), lnz_.data(), flag_.data(),
               nullptr, nullptr);
  factor_flops_ = 0.0;
  for (int j = 0; j < n; ++j) factor_flops_ += static_cast<double>(lnz_[j]) * lnz_[j];
  li_.assign(lp_[n], 0);
  lx_.assign(lp_[n], 0.0);
  d_.assign(n, 0.0);
  y_.assign(n, 0.0);
  // The nonzero pattern of every row of L is fixed by the elimination tree: record it once (in
  // the topological order the up-looking factorization needs) together with the position of
  // the entry L(k, i) in column i, so the numeric factorization does no tree walk.
  rowptr_.assign(n + 1, 0);
  rowcol_.clear();
  rowpos_.clear();
  rowcol_.reserve(lp_[n]);
  rowpos_.reserve(lp_[n]);
  std::vector<int> filled(n, 0);
  for (int k = 0; k < n; ++k) {
    int top = n;
    flag_[k] = k;
    for (int p = cp_[k]; p < cp_[k + 1]; ++p) {
      int i = ci_[p];
      int len = 0;
      for (; flag_[i] != k; i = parent_[i]) {
        pattern_[len++] = i;
        flag_[i] = k;
      }
      while (len > 0) pattern_[--top] = pattern_[--len];
    }
    for (; top < n; ++top) {
      const int i = pattern_[top];
      const int pos = lp_[i] + filled[i]++;
      li_[pos] = k;
      rowcol_.push_back(i);
      rowpos_.push_back(pos);
    }
    rowptr_[k + 1] = static_cast<int>(rowcol_.size());
  }
  psign_.assign(n, 1.0);
  work_.assign(n, 0.0);
  work2_.assign(n, 0.0);
  in_colptr_ = colptr;
  in_rowidx_ = rowidx;
  analysed_ = true;
  return true;
}

int SparseLdl::factor(const std::vector<double>& val, const std::vector<double>& sign,
                      double reg_eps, double reg_delta,
                      std::chrono::steady_clock::time_point deadline) {
  const bool timed = deadline != std::chrono::steady_clock::time_point{};
  const int n = n_;
  for (size_t p = 0; p < map_.size(); ++p) cx_[map_[p]] = val[p];
  for (int k = 0; k < n; ++k) psign_[k] = sign[perm_[k]];
  int bumped = 0;
  // Up-looking LDLᵀ (row k of L by a sparse triangular solve over the precomputed row pattern),
  // the algorithm of Davis' LDL (ldl_numeric) with the pivot regularized before it is used.
  double* y = y_.data();
  std::fill(y_.begin(), y_.end(), 0.0);  // an aborted factorization may have left entries
  const int* li = li_.data();
  double* lx = lx_.data();
  for (int k = 0; k < n; ++k) {
    if (timed && (k & 255) == 255 && std::chrono::steady_clock::now() > deadline) return -2;
    for (int p = cp_[k]; p < cp_[k + 1]; ++p) y[ci_[p]] += cx_[p];
    double dk = y[k];
    y[k] = 0.0;
    for (int r = rowptr_[k]; r < rowptr_[k + 1]; ++r) {
      const int i = rowcol_[r];
      const int pos = rowpos_[r];
      const double yi = y[i];
      y[i] = 0.0;
      for (int p = lp_[i]; p < pos; ++p) y[li[p]] -= lx[p] * yi;
      const double lki = yi / d_[i];
      dk -= lki * yi;
      lx[pos] = lki;
    }
    if (!std::isfinite(dk)) return -1;
    if (regularize_pivot(dk, psign_[k], reg_eps, reg_delta)) ++bumped;
    d_[k] = dk;
  }
  return bumped;
}

void SparseLdl::solve(double* x) const {
  const int n = n_;
  double* w = work_.data();
  for (int k = 0; k < n; ++k) w[k] = x[perm_[k]];
  for (int j = 0; j < n; ++j) {
    const double wj = w[j];
    if (wj == 0.0) continue;
    for (int p = lp_[j]; p < lp_[j + 1]; ++p) w[li_[p]] -= lx_[p] * wj;
  }
  for (int j = 0; j < n; ++j) w[j] /= d_[j];
  for (int j = n - 1; j >= 0; --j) {
    double acc = w[j];
    for (int p = lp_[j]; p < lp_[j + 1]; ++p) acc -= lx_[p] * w[li_[p]];
    w[j] = acc;
  }
  for (int k = 0; k < n; ++k) x[perm_[k]] = w[k];
}

void SparseLdl::solve2(double* x1, double* x2) const {
  const int n = n_;
  double* w = work_.data();
  double* v = work2_.data();
  for (int k = 0; k < n; ++k) {
    w[k] = x1[perm_[k]];
    v[k] = x2[perm_[k]];
  }
  for (int j = 0; j < n; ++j) {
    const double wj = w[j], vj = v[j];
    for (int p = lp_[j]; p < lp_[j + 1]; ++p) {
      const int i = li_[p];
      w[i] -= lx_[p] * wj;
      v[i] -= lx_[p] * vj;
    }
  }
  for (int j = 0; j < n; ++j) {
    w[j] /= d_[j];
    v[j] /= d_[j];
  }
  for (int j = n - 1; j >= 0; --j) {
    double a = w[j], b = v[j];
    for (int p = lp_[j]; p < lp_[j + 1]; ++p) {
      const int i = li_[p];
      a -= lx_[p] * w[i];
      b -= lx_[p] * v[i];
    }
    w[j] = a;
    v[j] = b;
  }
  for (int k = 0; k < n; ++k) {
    x1[perm_[k]] = w[k];
    x2[perm_[k]] = v[k];
  }
}

// ---------------------------------------------------------------------------------------------
// KKT system
// ---------------------------------------------------------------------------------------------

void KktSystem::setup(const SparseMatrix& P, const SparseMatrix& A, const ConeSet& cones,
                      bool dense, double static_reg, double reg_eps, double reg_delta,
                      int max_refine, double refine_reltol, bool pick_cheaper, int num_bound_rows,
                      int supernodal) {
  n_ = static_cast<int>(P.cols());
  m_ = static_cast<int>(A.rows());
  N_ = n_ + m_;
  // The bound rows are eliminated only when they form the last (nonnegative) cone block.
  nb_ = std::clamp(num_bound_rows, 0, m_);
  if (nb_ > 0) {
    const auto& blocks = cones.blocks();
    if (blocks.empty() || blocks.back().type != ConeType::nonnegative ||
        blocks.back().offset != m_ - nb_ || blocks.back().dim != nb_) {
      nb_ = 0;
    }
  }
  mr_ = m_ - nb_;
  Nr_ = n_ + mr_;
  dense_ = dense;
  static_reg_ = static_reg;
  reg_eps_ = reg_eps;
  reg_delta_ = reg_delta;
  max_refine_ = max_refine;
  refine_reltol_ = refine_reltol;
  cones_ = &cones;
  identity_ = true;
  // The state of a fresh object (a workspace set up again keeps only the storage, and the
  // sparse symbolic analysis for an unchanged pattern): no dense back end until setup_dense.
  groups_.clear();
  gA_.clear();
  gB_.clear();
  socblk_.clear();
  keep_.clear();
  dense_rows_ = false;
  dense_p_ = false;
  last_dyn_ = 0;
  last_err_ = 0.0;
  rblocks_.clear();
  for (const ConeBlock& blk : cones.blocks()) {
    if (blk.offset < mr_) rblocks_.push_back(blk);
  }

  // A by rows (the transpose's CSC, columns in increasing order within a row), in kept
  // storage: row i holds the entries [arp_[i], arp_[i + 1]) of arc_ / arv_.
  arp_.assign(m_ + 1, 0);
  for (int j = 0; j < n_; ++j) {
    for (SparseMatrix::InnerIterator it(A, j); it; ++it) ++arp_[it.row() + 1];
  }
  for (int i = 0; i < m_; ++i) arp_[i + 1] += arp_[i];
  arc_.resize(static_cast<size_t>(arp_[m_]));
  arv_.resize(static_cast<size_t>(arp_[m_]));
  afill_.assign(arp_.begin(), arp_.end() - 1);
  for (int j = 0; j < n_; ++j) {
    for (SparseMatrix::InnerIterator it(A, j); it; ++it) {
      const int pos = afill_[it.row()]++;
      arc_[pos] = j;
      arv_[pos] = it.value();
    }
  }
  // Bound rows: one entry each (checked; a row with another pattern is a caller's bug).
  bvar_.assign(nb_, 0);
  bval_.assign(nb_, 0.0);
  bh_.assign(nb_, 1.0);
  bhreg_inv_.assign(nb_, 0.0);
  for (int t = 0; t < nb_; ++t) {
    const int p = arp_[mr_ + t];
    if (p < arp_[mr_ + t + 1]) {
      bvar_[t] = arc_[p];
      bval_[t] = arv_[p];
    }
  }
  colptr_.assign(Nr_ + 1, 0);
  rowidx_.clear();
  val_.clear();
  // Columns of x: strict upper part of P, then the diagonal (always present, last).
  for (int j = 0; j < n_; ++j) {
    double diag = 0.0;
    for (SparseMatrix::InnerIterator it(P, j); it; ++it) {
      if (it.row() < j) {
        rowidx_.push_back(it.row());
        val_.push_back(it.value());
      } else if (it.row() == j) {
        diag = it.value();
      }
    }
    rowidx_.push_back(j);
    val_.push_back(diag);
    colptr_[j + 1] = static_cast<int>(rowidx_.size());
  }
  // Columns of z: Aᵀ entries, then the upper part of the (2,2) block, diagonal last.
  std::vector<int>& soc_start = soc_start_;  // row -> offset of its SOC block, -1 otherwise
  soc_start.assign(mr_, -1);
  for (const ConeBlock& blk : rblocks_) {
    if (blk.type != ConeType::second_order) continue;
    for (int i = 0; i < blk.dim; ++i) soc_start[blk.offset + i] = blk.offset;
  }
  for (int i = 0; i < mr_; ++i) {
    for (int p = arp_[i]; p < arp_[i + 1]; ++p) {
      rowidx_.push_back(arc_[p]);
      val_.push_back(arv_[p]);
    }
    const int first = (soc_start[i] >= 0) ? soc_start[i] : i;
    for (int r = first; r <= i; ++r) {
      rowidx_.push_back(n_ + r);
      val_.push_back(0.0);
    }
    colptr_[n_ + i + 1] = static_cast<int>(rowidx_.size());
  }
  regval_ = val_;
  sign_.assign(Nr_, 1.0);
  for (int i = n_; i < Nr_; ++i) sign_[i] = -1.0;
  r_.assign(N_, 0.0);
  dx_.assign(N_, 0.0);
  tmp_.assign(N_, 0.0);
  red_.assign(Nr_, 0.0);
  red2_.assign(Nr_, 0.0);
  if (dense_ && pick_cheaper) {
    const double dense_work = setup_dense(P, cones);
    if (sparse_ldl_.setup(Nr_, colptr_, rowidx_)) {
      const double sparse_work =
          sparse_ldl_.factor_flops() + 8.0 * static_cast<double>(sparse_ldl_.factor_nnz());
      if (kSparseOverhead * sparse_work < dense_work) {
        // The dense storage (at most dense_threshold squared) is kept for a following setup.
        dense_ = false;
        groups_.clear();
        gA_.clear();
        gB_.clear();
        // The multiply must not take the dense back end's shortcuts on the sparse path.
        dense_rows_ = false;
        dense_p_ = false;
      }
    }
  } else if (dense_) {
    setup_dense(P, cones);
  } else if (!sparse_ldl_.setup(Nr_, colptr_, rowidx_)) {
    // AMD refused the pattern (cannot happen for a valid CSC); fall back to the dense path.
    dense_ = true;
    setup_dense(P, cones);
  }
  supernodal_.reset();
  simplicial_flops_ = dense_ ? 0.0 : sparse_ldl_.factor_flops();
  bool soc = false;
  for (const ConeBlock& blk : rblocks_) soc = soc || blk.type == ConeType::second_order;
  if (!dense_ && !soc && supernodal >= 0 &&
      (supernodal > 0 || simplicial_flops_ >= kSupernodalFlops)) {
    auto sn = std::make_unique<NormalCholesky>();
    if (sn->setup(n_, mr_, colptr_, rowidx_, kSupernodalMaxPairs) &&
        (supernodal > 0 || sn->factor_flops() <= kSupernodalFlopRatio * simplicial_flops_)) {
      supernodal_ = std::move(sn);
      sn_xdiag_.assign(n_, 0.0);
      sn_ginv_.assign(mr_, 0.0);
      sn_w_.assign(Nr_, 0.0);
      sparse_ldl_ = SparseLdl();  // release the simplicial structure
    }
  }
}

double KktSystem::setup_dense(const SparseMatrix& P, const ConeSet& cones) {
  groups_.clear();
  gcol_.clear();
  gA_.clear();
  socblk_.clear();
  keep_.clear();
  kptr_.assign(1, 0);
  kcol_.clear();
  kval_.clear();
  // Rows kept in F: second-order rows (pivoted first, as -(H + δI) blocks) and equality rows.
  auto keep_row = [&](int r) {
    keep_.push_back(r);
    for (int p = arp_[r]; p < arp_[r + 1]; ++p) {
      kcol_.push_back(arc_[p]);
      kval_.push_back(arv_[p]);
    }
    kptr_.push_back(static_cast<int>(kcol_.size()));
  };
  const auto& blocks = cones.blocks();
  for (size_t b = 0; b < blocks.size(); ++b) {
    const ConeBlock& blk = blocks[b];
    if (blk.type != ConeType::second_order) continue;
    socblk_.push_back({static_cast<int>(keep_.size()), blk.dim, static_cast<int>(b)});
    for (int r = blk.offset; r < blk.offset + blk.dim; ++r) keep_row(r);
  }
  nsoc_ = static_cast<int>(keep_.size());
  for (const ConeBlock& blk : blocks) {
    if (blk.type != ConeType::zero) continue;
    for (int r = blk.offset; r < blk.offset + blk.dim; ++r) keep_row(r);
  }
  const int neq = static_cast<int>(keep_.size()) - nsoc_;
  // Orthant rows: eliminated through their columns.
  for (const ConeBlock& blk : blocks) {
    if (blk.type != ConeType::nonnegative) continue;
    for (int r = blk.offset; r < blk.offset + blk.dim; ++r) {
      Group g;
      g.row = r;
      g.coff = static_cast<int>(gcol_.size());
      for (int p = arp_[r]; p < arp_[r + 1]; ++p) {
        gcol_.push_back(arc_[p]);
        gA_.push_back(arv_[p]);
      }
      g.cols = static_cast<int>(gcol_.size()) - g.coff;
      groups_.push_back(g);
    }
  }
  gB_ = gA_;
  gscale_.assign(groups_.size(), 1.0);
  gv_.assign(groups_.size(), 0.0);
  const int ng = static_cast<int>(groups_.size());
  dense_rows_ = ng > 0 && n_ > 0 &&
                static_cast<double>(gcol_.size()) >= kDenseRowsFill * ng * static_cast<double>(n_);
  if (dense_rows_) {
    gdense_.setZero(ng, n_);
    for (int gi = 0; gi < ng; ++gi) {
      const Group& g = groups_[gi];
      for (int c = 0; c < g.cols; ++c) gdense_(gi, gcol_[g.coff + c]) += gA_[g.coff + c];
    }
    gdense_scaled_.setZero(ng, n_);
    gvec_.setZero(ng);
    gvec2_.setZero(ng);
    // The kept orthant rows come first (bound rows are the last cone block); the multiply
    // treats the bound rows apart.
    // P held densely too when it is dense enough (its lower triangle, as in prow_/pcol_).
    dense_p_ = static_cast<double>(P.nonZeros()) >= kDenseRowsFill * n_ * static_cast<double>(n_);
    pdense_.setZero(dense_p_ ? n_ : 0, dense_p_ ? n_ : 0);
    orth_col_.assign(Nr_, 0);
    ngk_ = 0;
    for (const Group& g : groups_) {
      if (g.row < mr_) {
        orth_col_[n_ + g.row] = 1;
        ++ngk_;
      }
    }
  } else {
    dense_p_ = false;
    gdense_.resize(0, 0);
    gdense_scaled_.resize(0, 0);
    gvec_.resize(0);
  }
  prow_.clear();
  pcol_.clear();
  pval_.clear();
  for (int j = 0; j < n_; ++j) {
    for (SparseMatrix::InnerIterator it(P, j); it; ++it) {
      if (it.row() >= j) {
        prow_.push_back(static_cast<int>(it.row()));
        pcol_.push_back(j);
        pval_.push_back(it.value());
      }
    }
  }
  if (dense_p_) {
    for (size_t t = 0; t < prow_.size(); ++t) pdense_(prow_[t], pcol_[t]) = pval_[t];
  }
  ddim_ = nsoc_ + n_ + neq;
  dsign_.assign(ddim_, 1.0);
  for (int k = 0; k < nsoc_; ++k) dsign_[k] = -1.0;
  for (int e = 0; e < neq; ++e) dsign_[nsoc_ + n_ + e] = -1.0;
  dw_.assign(ddim_, 0.0);
  dense_ldl_.setup(ddim_);
  // Work: the orthant rows' outer products, the dense factorization, four solve pairs.
  double gram = 0.0, apply = 0.0;
  for (const Group& g : groups_) {
    apply += g.cols;
    gram += static_cast<double>(g.cols) * (g.cols + 1) / 2.0;
  }
  double fac = 0.0;
  for (int j = 0; j < ddim_; ++j) fac += static_cast<double>(j) * (ddim_ - j);
  const double D = ddim_;
  return apply + gram + fac + 8.0 * (D * D / 2.0 + 2.0 * apply);
}

int KktSystem::factor_dense() {
  const int D = ddim_;
  const int xo = nsoc_;  // dense index of x_0
  double* F = dense_ldl_.matrix();
  std::fill(F, F + static_cast<size_t>(D) * D, 0.0);
  auto at = [&](int row, int col) -> double& { return F[static_cast<size_t>(col) * D + row]; };
  Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> Fxx(F + static_cast<size_t>(xo) * D + xo, n_,
                                                           n_, Eigen::OuterStride<>(D));
  if (dense_p_) {
    Fxx = pdense_;  // its lower triangle holds P, the rest is zero
  } else {
    for (size_t p = 0; p < prow_.size(); ++p) at(xo + prow_[p], xo + pcol_[p]) = pval_[p];
  }
  for (int j = 0; j < n_; ++j) at(xo + j, xo + j) += static_reg_;
  // Orthant rows: F_xx += a aᵀ / (h + δ).
  if (dense_rows_) {
    const int ng = static_cast<int>(groups_.size());
    for (int gi = 0; gi < ng; ++gi) {
      const double h = identity_ ? 1.0 : cones_->h_diag(groups_[gi].row);
      gscale_[gi] = 1.0 / std::sqrt(h + static_reg_);
    }
    const Eigen::Map<const Eigen::VectorXd> sc(gscale_.data(), ng);
    gdense_scaled_.noalias() = sc.asDiagonal() * gdense_;
#ifdef FMPC_KKT_AVX2_SYRK
    if (cpu_has_avx2_fma()) {
      syrk_lower_avx2(gdense_scaled_.data(), ng, n_, Fxx.data(), D);
    } else {
      Fxx.selfadjointView<Eigen::Lower>().rankUpdate(gdense_scaled_.transpose());
    }
#else
    Fxx.selfadjointView<Eigen::Lower>().rankUpdate(gdense_scaled_.transpose());
#endif
  }
  for (size_t gi = 0; !dense_rows_ && gi < groups_.size(); ++gi) {
    const Group& g = groups_[gi];
    const double h = identity_ ? 1.0 : cones_->h_diag(g.row);
    const double sc = 1.0 / std::sqrt(h + static_reg_);
    gscale_[gi] = sc;
    const double* a = gA_.data() + g.coff;
    double* bm = gB_.data() + g.coff;
    const int* cols = gcol_.data() + g.coff;
    const int u = g.cols;
    for (int c = 0; c < u; ++c) bm[c] = sc * a[c];
    for (int c1 = 0; c1 < u; ++c1) {
      for (int c2 = 0; c2 < u; ++c2) {
        if (cols[c2] >= cols[c1]) at(xo + cols[c2], xo + cols[c1]) += bm[c1] * bm[c2];
      }
    }
  }
  // Second-order blocks: -(H + δI), lower triangle.
  for (const SocBlock& sb : socblk_) {
    for (int i = 0; i < sb.dim; ++i) {
      for (int j = i; j < sb.dim; ++j) {
        const double h = identity_ ? (i == j ? 1.0 : 0.0) : cones_->h_soc(sb.blk, i, j);
        at(sb.start + j, sb.start + i) = -h - (i == j ? static_reg_ : 0.0);
      }
    }
  }
  // Kept rows' entries of A (second-order rows before x, equality rows after).
  const int nk = static_cast<int>(keep_.size());
  for (int k = 0; k < nk; ++k) {
    const int kd = k < nsoc_ ? k : n_ + k;
    if (k >= nsoc_) at(kd, kd) = -static_reg_;
    for (int p = kptr_[k]; p < kptr_[k + 1]; ++p) {
      if (k < nsoc_) {
        at(xo + kcol_[p], kd) += kval_[p];
      } else {
        at(kd, xo + kcol_[p]) += kval_[p];
      }
    }
  }
  return dense_ldl_.factor(dsign_.data(), reg_eps_, reg_delta_);
}

void KktSystem::dense_solve(double* x) const {
  double* w = dw_.data();
  const int xo = nsoc_;
  std::copy(x, x + n_, w + xo);
  const double* z = x + n_;
  Eigen::Map<Eigen::VectorXd> wx(w + xo, n_);
  if (dense_rows_) {
    for (size_t gi = 0; gi < groups_.size(); ++gi) gvec_[gi] = gscale_[gi] * z[groups_[gi].row];
#ifdef FMPC_KKT_AVX2_SYRK
    if (cpu_has_avx2_fma()) {
      gemv_t_avx2(gdense_scaled_.data(), static_cast<int>(gdense_scaled_.rows()),
                  static_cast<int>(gvec_.size()), n_, gvec_.data(), wx.data());
    } else {
      wx.noalias() += gdense_scaled_.transpose() * gvec_;
    }
#else
    wx.noalias() += gdense_scaled_.transpose() * gvec_;
#endif
  }
  for (size_t gi = 0; !dense_rows_ && gi < groups_.size(); ++gi) {
    const Group& g = groups_[gi];
    const double* bm = gB_.data() + g.coff;
    const int* cols = gcol_.data() + g.coff;
    const double v = gscale_[gi] * z[g.row];
    gv_[gi] = v;
    for (int c = 0; c < g.cols; ++c) w[xo + cols[c]] += bm[c] * v;
  }
  const int nk = static_cast<int>(keep_.size());
  for (int k = 0; k < nk; ++k) w[k < nsoc_ ? k : n_ + k] = z[keep_[k]];
  dense_ldl_.solve(w);
  double* zo = x + n_;
  for (int k = 0; k < nk; ++k) zo[keep_[k]] = w[k < nsoc_ ? k : n_ + k];
  if (dense_rows_) {
    // Δz = (aᵀΔx - r) / (h + δ) = scale · (scaled row · Δx - scale · r).
    gvec_ = -gvec_;
#ifdef FMPC_KKT_AVX2_SYRK
    if (cpu_has_avx2_fma()) {
      gemv_n_avx2(gdense_scaled_.data(), static_cast<int>(gdense_scaled_.rows()),
                  static_cast<int>(gvec_.size()), n_, wx.data(), gvec_.data());
    } else {
      gvec_.noalias() += gdense_scaled_ * wx;
    }
#else
    gvec_.noalias() += gdense_scaled_ * wx;
#endif
    for (size_t gi = 0; gi < groups_.size(); ++gi) zo[groups_[gi].row] = gscale_[gi] * gvec_[gi];
  }
  for (size_t gi = 0; !dense_rows_ && gi < groups_.size(); ++gi) {
    const Group& g = groups_[gi];
    const double* bm = gB_.data() + g.coff;
    const int* cols = gcol_.data() + g.coff;
    double acc = -gv_[gi];  // Δz = (aᵀΔx - r) / (h + δ)
    for (int c = 0; c < g.cols; ++c) acc += bm[c] * w[xo + cols[c]];
    zo[g.row] = gscale_[gi] * acc;
  }
  std::copy(w + xo, w + xo + n_, x);
}

void KktSystem::update_scaling(const ConeSet& cones) {
  for (size_t b = 0; b < rblocks_.size(); ++b) {
    const ConeBlock& blk = rblocks_[b];
    for (int k = 0; k < blk.dim; ++k) {
      const int row = blk.offset + k;
      const int end = colptr_[n_ + row + 1];
      switch (blk.type) {
        case ConeType::zero:
          val_[end - 1] = 0.0;
          break;
        case ConeType::nonnegative:
          val_[end - 1] = -cones.h_diag(row);
          break;
        case ConeType::second_order: {
          const int base = end - (k + 1);
          for (int l = 0; l <= k; ++l) {
            val_[base + l] = -cones.h_soc(static_cast<int>(b), l, k);
          }
          break;
        }
      }
    }
  }
  for (int t = 0; t < nb_; ++t) bh_[t] = cones.h_diag(mr_ + t);
  identity_ = false;
}

void KktSystem::set_identity_scaling(const ConeSet& /*cones*/) {
  for (const ConeBlock& blk : rblocks_) {
    for (int k = 0; k < blk.dim; ++k) {
      const int end = colptr_[n_ + blk.offset + k + 1];
      const int count = (blk.type == ConeType::second_order) ? k + 1 : 1;
      for (int p = end - count; p < end - 1; ++p) val_[p] = 0.0;
      val_[end - 1] = (blk.type == ConeType::zero) ? 0.0 : -1.0;
    }
  }
  std::fill(bh_.begin(), bh_.end(), 1.0);
  identity_ = true;
}

KktSystem::FactorStatus KktSystem::factor(std::chrono::steady_clock::time_point deadline) {
  if (dense_) {
    const int bumped = factor_dense();
    if (bumped < 0) return FactorStatus::breakdown;
    last_dyn_ = bumped;
    return FactorStatus::ok;
  }
  if (supernodal_) {
    // M = P + δI + Σ_bounds a_t² / (h_t + δ) e_j e_jᵀ + AᵀG⁻¹A, G = diag(h_i + δ) (kept rows;
    // h_i = 0 on zero-cone rows): the Schur complement of the regularized -G block.
    std::fill(sn_xdiag_.begin(), sn_xdiag_.end(), static_reg_);
    for (int t = 0; t < nb_; ++t) {
      const double inv = 1.0 / (bh_[t] + static_reg_);
      bhreg_inv_[t] = inv;
      sn_xdiag_[bvar_[t]] += bval_[t] * bval_[t] * inv;
    }
    for (int i = 0; i < mr_; ++i)
      sn_ginv_[i] = 1.0 / (-val_[colptr_[n_ + i + 1] - 1] + static_reg_);
    const int shifts = supernodal_->factor(val_, sn_xdiag_.data(), sn_ginv_.data());
    if (shifts < 0) return FactorStatus::breakdown;
    last_dyn_ = shifts;
    return FactorStatus::ok;
  }
  std::copy(val_.begin(), val_.end(), regval_.begin());
  for (int j = 0; j < Nr_; ++j) regval_[colptr_[j + 1] - 1] += sign_[j] * static_reg_;
  // Eliminated bound rows: -(h_t + δ) pivots folded into the x diagonal.
  for (int t = 0; t < nb_; ++t) {
    const double inv = 1.0 / (bh_[t] + static_reg_);
    bhreg_inv_[t] = inv;
    regval_[colptr_[bvar_[t] + 1] - 1] += bval_[t] * bval_[t] * inv;
  }
  const int bumped = sparse_ldl_.factor(regval_, sign_, reg_eps_, reg_delta_, deadline);
  if (bumped == -2) return FactorStatus::deadline;
  if (bumped < 0) return FactorStatus::breakdown;
  last_dyn_ = bumped;
  return FactorStatus::ok;
}

void KktSystem::multiply(const double* x, double* y) const {
  std::fill(y, y + N_, 0.0);
  // Every column of the upper triangle ends with its (always stored) diagonal entry.
  for (int j = 0; j < Nr_; ++j) {
    if (dense_rows_ && (orth_col_[j] || (j < n_ && dense_p_))) continue;  // below, as GEMVs
    const double xj = x[j];
    const int last = colptr_[j + 1] - 1;
    double acc = 0.0;
    for (int p = colptr_[j]; p < last; ++p) {
      const int i = rowidx_[p];
      const double v = val_[p];
      y[i] += v * xj;
      acc += v * x[i];
    }
    y[j] += acc + val_[last] * xj;
  }
  if (dense_rows_) {
    // Orthant rows held densely: y_x += Gᵀ z_G, y_G = G x - h z_G.
    const int ng = ngk_;
    if (dense_p_) {
      Eigen::Map<Eigen::VectorXd>(y, n_).noalias() +=
          pdense_.selfadjointView<Eigen::Lower>() * Eigen::Map<const Eigen::VectorXd>(x, n_);
    }
    for (int gi = 0; gi < ng; ++gi) gvec_[gi] = x[n_ + groups_[gi].row];
#ifdef FMPC_KKT_AVX2_SYRK
    if (cpu_has_avx2_fma()) {
      const int ld = static_cast<int>(gdense_.rows());
      gemv_t_avx2(gdense_.data(), ld, ng, n_, gvec_.data(), y);
      gvec2_.head(ng).setZero();
      gemv_n_avx2(gdense_.data(), ld, ng, n_, x, gvec2_.data());
    } else {
      Eigen::Map<Eigen::VectorXd>(y, n_).noalias() +=
          gdense_.topRows(ng).transpose() * gvec_.head(ng);
      gvec2_.head(ng).noalias() = gdense_.topRows(ng) * Eigen::Map<const Eigen::VectorXd>(x, n_);
    }
#else
    Eigen::Map<Eigen::VectorXd>(y, n_).noalias() +=
        gdense_.topRows(ng).transpose() * gvec_.head(ng);
    gvec2_.head(ng).noalias() = gdense_.topRows(ng) * Eigen::Map<const Eigen::VectorXd>(x, n_);
#endif
    for (int gi = 0; gi < ng; ++gi) {
      const int j = n_ + groups_[gi].row;
      y[j] = gvec2_[gi] + val_[colptr_[j + 1] - 1] * x[j];
    }
  }
  // Bound rows: a_t x_{j_t} - h_t z_t, and their a_t z_t in the x rows.
  for (int t = 0; t < nb_; ++t) {
    const int j = bvar_[t];
    const double zt = x[Nr_ + t];
    y[j] += bval_[t] * zt;
    y[Nr_ + t] = bval_[t] * x[j] - bh_[t] * zt;
  }
}

void KktSystem::fold_bound_rows(const double* x, double* w) const {
  std::copy(x, x + Nr_, w);
  for (int t = 0; t < nb_; ++t) w[bvar_[t]] += bval_[t] * bhreg_inv_[t] * x[Nr_ + t];
}

void KktSystem::unfold_bound_rows(const double* w, double* x) const {
  for (int t = 0; t < nb_; ++t) {
    x[Nr_ + t] = (bval_[t] * w[bvar_[t]] - x[Nr_ + t]) * bhreg_inv_[t];
  }
  std::copy(w, w + Nr_, x);
}

void KktSystem::supernodal_solve(double* w) const {
  // Δx = M⁻¹(r_x + AᵀG⁻¹r_z), then Δz = G⁻¹(AΔx - r_z), with A read from the KKT columns.
  double* gz = sn_w_.data() + n_;
  for (int i = 0; i < mr_; ++i) gz[i] = sn_ginv_[i] * w[n_ + i];
  for (int i = 0; i < mr_; ++i) {
    const int last = colptr_[n_ + i + 1] - 1;
    for (int p = colptr_[n_ + i]; p < last; ++p) {
      if (rowidx_[p] < n_) w[rowidx_[p]] += val_[p] * gz[i];
    }
  }
  supernodal_->solve(w);
  for (int i = 0; i < mr_; ++i) {
    const int last = colptr_[n_ + i + 1] - 1;
    double acc = -w[n_ + i];
    for (int p = colptr_[n_ + i]; p < last; ++p) {
      if (rowidx_[p] < n_) acc += val_[p] * w[rowidx_[p]];
    }
    w[n_ + i] = sn_ginv_[i] * acc;
  }
}

void KktSystem::ldl_solve(double* x) const {
  if (dense_) {
    dense_solve(x);
    return;
  }
  if (supernodal_) {
    double* w = red_.data();
    fold_bound_rows(x, w);
    supernodal_solve(w);
    unfold_bound_rows(w, x);
    return;
  }
  if (nb_ == 0) {
    sparse_ldl_.solve(x);
    return;
  }
  double* w = red_.data();
  fold_bound_rows(x, w);
  sparse_ldl_.solve(w);
  unfold_bound_rows(w, x);
}

void KktSystem::ldl_solve2(double* x1, double* x2) const {
  if (dense_ || supernodal_) {
    ldl_solve(x1);
    ldl_solve(x2);
    return;
  }
  if (dense_) {
    dense_solve(x1);
    dense_solve(x2);
    return;
  }
  if (nb_ == 0) {
    sparse_ldl_.solve2(x1, x2);
    return;
  }
  double* w = red_.data();
  double* v = red2_.data();
  fold_bound_rows(x1, w);
  fold_bound_rows(x2, v);
  sparse_ldl_.solve2(w, v);
  unfold_bound_rows(w, x1);
  unfold_bound_rows(v, x2);
}

int KktSystem::solve2(const double* rhs1, double* sol1, const double* rhs2, double* sol2) {
  if (max_refine_ > 0) return solve(rhs1, sol1) + solve(rhs2, sol2);
  std::copy(rhs1, rhs1 + N_, sol1);
  std::copy(rhs2, rhs2 + N_, sol2);
  ldl_solve2(sol1, sol2);
  last_err_ = std::numeric_limits<double>::quiet_NaN();
  return 0;
}

int KktSystem::solve(const double* rhs, double* sol) {
  std::copy(rhs, rhs + N_, sol);
  ldl_solve(sol);
  if (max_refine_ == 0) {
    // No refinement: the residual would only be reported, not used; skip the multiply.
    last_err_ = std::numeric_limits<double>::quiet_NaN();
    return 0;
  }
  const double normb = inf_norm(rhs, N_);
  const double tol = 1e-12 + refine_reltol_ * normb;
  multiply(sol, r_.data());
  for (int i = 0; i < N_; ++i) r_[i] = rhs[i] - r_[i];
  double err = inf_norm(r_.data(), N_);
  int steps = 0;
  // Iterative refinement against the unregularized K (stop when the error stops halving).
  for (int k = 0; k < max_refine_ && err > tol && std::isfinite(err); ++k) {
    std::copy(r_.begin(), r_.end(), dx_.begin());
    ldl_solve(dx_.data());
    for (int i = 0; i < N_; ++i) tmp_[i] = sol[i] + dx_[i];
    multiply(tmp_.data(), dx_.data());
    double new_err = 0.0;
    for (int i = 0; i < N_; ++i) {
      dx_[i] = rhs[i] - dx_[i];
      new_err = std::max(new_err, std::abs(dx_[i]));
    }
    if (!(new_err < err)) break;
    std::copy(tmp_.begin(), tmp_.end(), sol);
    std::swap(r_, dx_);
    ++steps;
    const double ratio = err / new_err;
    err = new_err;
    if (ratio < kStopRatio) break;
  }
  last_err_ = err / (1.0 + normb);
  return steps;
}

}  // namespace fmpc::miqp::detail
