#include "kkt.hpp"

#include <algorithm>
#include <cmath>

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

/// Refinement stops when a step improves the residual by less than this factor.
constexpr double kStopRatio = 2.0;

double inf_norm(const double* v, int n) {
  double r = 0.0;
  for (int i = 0; i < n; ++i) r = std::max(r, std::abs(v[i]));
  return r;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Dense LDLᵀ
// ---------------------------------------------------------------------------------------------

void DenseLdl::setup(int dim, const std::vector<int>& perm, int lead,
                     const std::vector<int>& seg_end) {
  n_ = dim;
  lead_ = lead;
  seg_end_ = seg_end;
  seg_start_.assign(dim, 0);
  for (int k = 0; k < lead; ++k)
    seg_start_[k] = (k > 0 && seg_end_[k - 1] == seg_end_[k]) ? seg_start_[k - 1] : k;
  L_.setZero(dim, dim);
  d_.setZero(dim);
  w_.setZero(dim);
  perm_ = perm;
  pinv_.assign(dim, 0);
  for (int k = 0; k < dim; ++k) pinv_[perm_[k]] = k;
  psign_.assign(dim, 1.0);
  xw_.assign(dim, 0.0);
}

int DenseLdl::factor(const std::vector<int>& colptr, const std::vector<int>& rowidx,
                     const std::vector<double>& val, const std::vector<double>& sign,
                     double reg_eps, double reg_delta) {
  const int n = n_;
  double* L = L_.data();
  L_.setZero();
  for (int j = 0; j < n; ++j) {
    const int b = pinv_[j];
    for (int p = colptr[j]; p < colptr[j + 1]; ++p) {
      const int a = pinv_[rowidx[p]];
      // Permuted entry (a, b) of the symmetric matrix, stored in the lower triangle.
      L[static_cast<size_t>(std::min(a, b)) * n + std::max(a, b)] = val[p];
    }
  }
  for (int k = 0; k < n; ++k) psign_[k] = sign[perm_[k]];
  int bumped = 0;
  double* w = w_.data();
  double* d = d_.data();
  // Left-looking column LDLᵀ: column j of L from the columns k < j. In the leading block the
  // row j of L is zero outside j's cone block, so the zero multipliers are skipped; after it
  // the update of column j is one dense matrix-vector product.
  for (int j = 0; j < n; ++j) {
    double* colj = L + static_cast<size_t>(j) * n;
    double dj = colj[j];
    // In the leading block, row j of L is zero left of its cone block's first pivot.
    const int k0 = j < lead_ ? seg_start_[j] : 0;
    for (int k = k0; k < j; ++k) {
      const double ljk = L[static_cast<size_t>(k) * n + j];
      w[k] = ljk * d[k];
      dj -= ljk * w[k];
    }
    if (j < lead_) {
      for (int k = k0; k < j; ++k) {
        const double wk = w[k];
        if (wk == 0.0) continue;
        const double* colk = L + static_cast<size_t>(k) * n;
        for (int i = j + 1; i < n; ++i) colj[i] -= colk[i] * wk;
      }
    } else if (j > 0 && j + 1 < n) {
      const int rows = n - j - 1;
      Eigen::Map<Eigen::VectorXd> tail(colj + j + 1, rows);
      const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> left(
          L + j + 1, rows, j, Eigen::OuterStride<>(n));
      tail.noalias() -= left * Eigen::Map<const Eigen::VectorXd>(w, j);
    }
    if (!std::isfinite(dj)) return -1;
    if (regularize_pivot(dj, psign_[j], reg_eps, reg_delta)) ++bumped;
    d[j] = dj;
    const double inv = 1.0 / dj;
    for (int i = j + 1; i < n; ++i) colj[i] *= inv;
  }
  return bumped;
}

void DenseLdl::solve(double* xo) const {
  const int n = n_;
  const double* L = L_.data();
  double* x = xw_.data();
  for (int k = 0; k < n; ++k) x[k] = xo[perm_[k]];
  // Column j < lead_ of L is nonzero only on rows (j, seg_end_[j]) and [lead_, n).
  for (int j = 0; j < n; ++j) {
    const double xj = x[j];
    if (xj == 0.0) continue;
    const double* col = L + static_cast<size_t>(j) * n;
    if (j < lead_) {
      for (int i = j + 1; i < seg_end_[j]; ++i) x[i] -= col[i] * xj;
      for (int i = lead_; i < n; ++i) x[i] -= col[i] * xj;
    } else {
      for (int i = j + 1; i < n; ++i) x[i] -= col[i] * xj;
    }
  }
  for (int j = 0; j < n; ++j) x[j] /= d_[j];
  for (int j = n - 1; j >= 0; --j) {
    const double* col = L + static_cast<size_t>(j) * n;
    double acc = x[j];
    if (j < lead_) {
      for (int i = j + 1; i < seg_end_[j]; ++i) acc -= col[i] * x[i];
      for (int i = lead_; i < n; ++i) acc -= col[i] * x[i];
    } else {
      for (int i = j + 1; i < n; ++i) acc -= col[i] * x[i];
    }
    x[j] = acc;
  }
  for (int k = 0; k < n; ++k) xo[perm_[k]] = x[k];
}

// ---------------------------------------------------------------------------------------------
// Sparse LDLᵀ
// ---------------------------------------------------------------------------------------------

bool SparseLdl::setup(int dim, const std::vector<int>& colptr, const std::vector<int>& rowidx) {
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
  psign_.assign(n, 1.0);
  work_.assign(n, 0.0);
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
  // Up-looking LDLᵀ (row k of L by a sparse triangular solve along the elimination tree), the
  // algorithm of Davis' LDL (ldl_numeric) with the pivot regularized before it is used.
  for (int k = 0; k < n; ++k) {
    if (timed && (k & 255) == 255 && std::chrono::steady_clock::now() > deadline) return -2;
    y_[k] = 0.0;
    int top = n;
    flag_[k] = k;
    lnz_[k] = 0;
    for (int p = cp_[k]; p < cp_[k + 1]; ++p) {
      int i = ci_[p];
      y_[i] += cx_[p];
      int len = 0;
      for (; flag_[i] != k; i = parent_[i]) {
        pattern_[len++] = i;
        flag_[i] = k;
      }
      while (len > 0) pattern_[--top] = pattern_[--len];
    }
    double dk = y_[k];
    y_[k] = 0.0;
    for (; top < n; ++top) {
      const int i = pattern_[top];
      const double yi = y_[i];
      y_[i] = 0.0;
      const int p2 = lp_[i] + lnz_[i];
      for (int p = lp_[i]; p < p2; ++p) y_[li_[p]] -= lx_[p] * yi;
      const double lki = yi / d_[i];
      dk -= lki * yi;
      li_[p2] = k;
      lx_[p2] = lki;
      ++lnz_[i];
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
    for (int p = lp_[j]; p < lp_[j] + lnz_[j]; ++p) w[li_[p]] -= lx_[p] * wj;
  }
  for (int j = 0; j < n; ++j) w[j] /= d_[j];
  for (int j = n - 1; j >= 0; --j) {
    double acc = w[j];
    for (int p = lp_[j]; p < lp_[j] + lnz_[j]; ++p) acc -= lx_[p] * w[li_[p]];
    w[j] = acc;
  }
  for (int k = 0; k < n; ++k) x[perm_[k]] = w[k];
}

// ---------------------------------------------------------------------------------------------
// KKT system
// ---------------------------------------------------------------------------------------------

void KktSystem::setup(const SparseMatrix& P, const SparseMatrix& A, const ConeSet& cones,
                      bool dense, double static_reg, double reg_eps, double reg_delta,
                      int max_refine, double refine_reltol, bool pick_cheaper) {
  n_ = static_cast<int>(P.cols());
  m_ = static_cast<int>(A.rows());
  N_ = n_ + m_;
  dense_ = dense;
  static_reg_ = static_reg;
  reg_eps_ = reg_eps;
  reg_delta_ = reg_delta;
  max_refine_ = max_refine;
  refine_reltol_ = refine_reltol;
  cones_layout_ = &cones;

  const SparseMatrix At = A.transpose();  // column i = row i of A
  colptr_.assign(N_ + 1, 0);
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
  std::vector<int> soc_start(m_, -1);  // row -> offset of its SOC block, -1 otherwise
  for (const ConeBlock& blk : cones.blocks()) {
    if (blk.type != ConeType::second_order) continue;
    for (int i = 0; i < blk.dim; ++i) soc_start[blk.offset + i] = blk.offset;
  }
  for (int i = 0; i < m_; ++i) {
    for (SparseMatrix::InnerIterator it(At, i); it; ++it) {
      rowidx_.push_back(it.row());
      val_.push_back(it.value());
    }
    const int first = (soc_start[i] >= 0) ? soc_start[i] : i;
    for (int r = first; r <= i; ++r) {
      rowidx_.push_back(n_ + r);
      val_.push_back(0.0);
    }
    colptr_[n_ + i + 1] = static_cast<int>(rowidx_.size());
  }
  regval_ = val_;
  sign_.assign(N_, 1.0);
  for (int i = n_; i < N_; ++i) sign_[i] = -1.0;
  r_.assign(N_, 0.0);
  dx_.assign(N_, 0.0);
  tmp_.assign(N_, 0.0);
  if (dense_ && pick_cheaper) {
    const double dense_work = setup_dense(cones);
    if (sparse_ldl_.setup(N_, colptr_, rowidx_)) {
      const double sparse_work =
          sparse_ldl_.factor_flops() + 8.0 * static_cast<double>(sparse_ldl_.factor_nnz());
      if (kSparseOverhead * sparse_work < dense_work) {
        dense_ = false;
        dense_ldl_ = DenseLdl();  // release the dense storage
      }
    }
  } else if (dense_) {
    setup_dense(cones);
  } else if (!sparse_ldl_.setup(N_, colptr_, rowidx_)) {
    // AMD refused the pattern (cannot happen for a valid CSC); fall back to the dense path.
    dense_ = true;
    setup_dense(cones);
  }
}

std::vector<int> KktSystem::dense_ordering(const ConeSet& cones, int& lead,
                                           std::vector<int>& seg_end) const {
  // Inequality rows of the (2,2) block (block diagonal: no fill among them), then x, then the
  // equality (zero-cone) rows, whose (2,2) diagonal is only the static regularization.
  std::vector<int> perm;
  perm.reserve(N_);
  seg_end.assign(N_, N_);
  for (const ConeBlock& blk : cones.blocks()) {
    if (blk.type == ConeType::zero) continue;
    const int start = static_cast<int>(perm.size());
    for (int i = 0; i < blk.dim; ++i) perm.push_back(n_ + blk.offset + i);
    const int one_block_end = blk.type == ConeType::second_order ? start + blk.dim : -1;
    for (int i = 0; i < blk.dim; ++i) {
      seg_end[start + i] = one_block_end >= 0 ? one_block_end : start + i + 1;
    }
  }
  lead = static_cast<int>(perm.size());
  for (int j = 0; j < n_; ++j) perm.push_back(j);
  for (const ConeBlock& blk : cones.blocks()) {
    if (blk.type != ConeType::zero) continue;
    for (int i = 0; i < blk.dim; ++i) perm.push_back(n_ + blk.offset + i);
  }
  return perm;
}

double KktSystem::setup_dense(const ConeSet& cones) {
  int lead = 0;
  std::vector<int> seg_end;
  const std::vector<int> perm = dense_ordering(cones, lead, seg_end);
  dense_ldl_.setup(N_, perm, lead, seg_end);
  // Work of DenseLdl: column updates after the leading block, the leading block's columns, and
  // four triangular solve pairs.
  const double N = N_, r = N_ - lead;
  double work = lead * r;
  for (int j = lead; j < N_; ++j) work += static_cast<double>(j) * (N - j);
  work += 8.0 * (lead * r + r * r / 2.0);
  return work;
}

void KktSystem::update_scaling(const ConeSet& cones) {
  const auto& blocks = cones.blocks();
  for (size_t b = 0; b < blocks.size(); ++b) {
    const ConeBlock& blk = blocks[b];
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
}

void KktSystem::set_identity_scaling(const ConeSet& cones) {
  for (const ConeBlock& blk : cones.blocks()) {
    for (int k = 0; k < blk.dim; ++k) {
      const int end = colptr_[n_ + blk.offset + k + 1];
      const int count = (blk.type == ConeType::second_order) ? k + 1 : 1;
      for (int p = end - count; p < end - 1; ++p) val_[p] = 0.0;
      val_[end - 1] = (blk.type == ConeType::zero) ? 0.0 : -1.0;
    }
  }
}

KktSystem::FactorStatus KktSystem::factor(std::chrono::steady_clock::time_point deadline) {
  std::copy(val_.begin(), val_.end(), regval_.begin());
  for (int j = 0; j < N_; ++j) regval_[colptr_[j + 1] - 1] += sign_[j] * static_reg_;
  const int bumped = dense_
                         ? dense_ldl_.factor(colptr_, rowidx_, regval_, sign_, reg_eps_, reg_delta_)
                         : sparse_ldl_.factor(regval_, sign_, reg_eps_, reg_delta_, deadline);
  if (bumped == -2) return FactorStatus::deadline;
  if (bumped < 0) return FactorStatus::breakdown;
  last_dyn_ = bumped;
  return FactorStatus::ok;
}

void KktSystem::multiply(const double* x, double* y) const {
  std::fill(y, y + N_, 0.0);
  // Every column of the upper triangle ends with its (always stored) diagonal entry.
  for (int j = 0; j < N_; ++j) {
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
}

int KktSystem::solve(const double* rhs, double* sol) {
  std::copy(rhs, rhs + N_, sol);
  if (dense_) {
    dense_ldl_.solve(sol);
  } else {
    sparse_ldl_.solve(sol);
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
    if (dense_) {
      dense_ldl_.solve(dx_.data());
    } else {
      sparse_ldl_.solve(dx_.data());
    }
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
