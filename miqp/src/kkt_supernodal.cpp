#include "kkt_supernodal.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

extern "C" {
#include <cholmod.h>
}

namespace fmpc::miqp::detail {

namespace {

/// Diagonal shifts tried (relative to the largest diagonal entry of M) when CHOLMOD finds a
/// non-positive pivot, which rounding can produce when G⁻¹ spans many orders of magnitude.
constexpr double kShifts[] = {1e-14, 1e-12, 1e-10};

}  // namespace

struct NormalCholesky::Impl {
  cholmod_common common{};
  cholmod_sparse* M = nullptr;
  cholmod_factor* L = nullptr;
  cholmod_dense* B = nullptr;
  cholmod_dense* X = nullptr;
  cholmod_dense* Y = nullptr;
  cholmod_dense* E = nullptr;
  Impl() { cholmod_start(&common); }
  ~Impl() {
    if (L) cholmod_free_factor(&L, &common);
    if (M) cholmod_free_sparse(&M, &common);
    if (B) cholmod_free_dense(&B, &common);
    if (X) cholmod_free_dense(&X, &common);
    if (Y) cholmod_free_dense(&Y, &common);
    if (E) cholmod_free_dense(&E, &common);
    cholmod_finish(&common);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

NormalCholesky::NormalCholesky() = default;

NormalCholesky::~NormalCholesky() = default;

bool NormalCholesky::setup(int n, int mr, const std::vector<int>& colptr,
                           const std::vector<int>& rowidx, double max_pairs) {
  impl_.reset();
  n_ = n;
  // Rows of A (kept rows) by rows: entries and their KKT positions.
  std::vector<int> aptr(mr + 1, 0), acol, apos;
  for (int i = 0; i < mr; ++i) {
    for (int p = colptr[n + i]; p < colptr[n + i + 1]; ++p) {
      if (rowidx[p] < n) {
        acol.push_back(rowidx[p]);
        apos.push_back(p);
      }
    }
    aptr[i + 1] = static_cast<int>(acol.size());
  }
  double pairs = 0.0;
  for (int i = 0; i < mr; ++i) {
    const double c = aptr[i + 1] - aptr[i];
    pairs += c * (c + 1) / 2.0;
  }
  if (pairs > max_pairs) return false;
  // The same entries by columns of A (column j: rows r and the index of the entry in acol).
  std::vector<int> cptr(n + 1, 0), crow(acol.size()), cidx(acol.size());
  for (int c : acol) cptr[c + 1]++;
  for (int j = 0; j < n; ++j) cptr[j + 1] += cptr[j];
  {
    std::vector<int> next(cptr.begin(), cptr.end() - 1);
    for (int i = 0; i < mr; ++i) {
      for (int q = aptr[i]; q < aptr[i + 1]; ++q) {
        const int at = next[acol[q]]++;
        crow[at] = i;
        cidx[at] = q;
      }
    }
  }
  // Upper pattern of M, column by column: P's entries, the diagonal, and for every row r of A
  // holding column j the columns j' ≤ j of that row.
  std::vector<int> mp(n + 1, 0), mi;
  std::vector<int> mark(n, -1), where(n, -1);
  std::vector<int> col;
  pmap_.clear();
  pkpos_.clear();
  pair_m_.clear();
  pair_k1_.clear();
  pair_k2_.clear();
  pair_row_.clear();
  diagpos_.assign(n, 0);
  for (int j = 0; j < n; ++j) {
    col.clear();
    auto add = [&](int i) {
      if (mark[i] != j) {
        mark[i] = j;
        col.push_back(i);
      }
    };
    for (int p = colptr[j]; p < colptr[j + 1]; ++p) add(rowidx[p]);
    add(j);
    for (int t = cptr[j]; t < cptr[j + 1]; ++t) {
      const int r = crow[t];
      for (int q = aptr[r]; q < aptr[r + 1]; ++q) {
        if (acol[q] <= j) add(acol[q]);
      }
    }
    std::sort(col.begin(), col.end());
    const int base = static_cast<int>(mi.size());
    for (size_t k = 0; k < col.size(); ++k) {
      where[col[k]] = base + static_cast<int>(k);
      mi.push_back(col[k]);
    }
    mp[j + 1] = static_cast<int>(mi.size());
    diagpos_[j] = where[j];
    for (int p = colptr[j]; p < colptr[j + 1]; ++p) {
      pmap_.push_back(where[rowidx[p]]);
      pkpos_.push_back(p);
    }
    for (int t = cptr[j]; t < cptr[j + 1]; ++t) {
      const int r = crow[t];
      const int kj = apos[cidx[t]];
      for (int q = aptr[r]; q < aptr[r + 1]; ++q) {
        if (acol[q] > j) continue;
        pair_m_.push_back(where[acol[q]]);
        pair_k1_.push_back(apos[q]);
        pair_k2_.push_back(kj);
        pair_row_.push_back(r);
      }
    }
  }

  impl_ = std::make_unique<Impl>();
  cholmod_common& cc = impl_->common;
  cc.print = 0;
  cc.supernodal = CHOLMOD_SUPERNODAL;
  cc.quick_return_if_not_posdef = 1;
  cholmod_sparse* M = cholmod_allocate_sparse(n, n, mi.size(), /*sorted=*/1, /*packed=*/1,
                                              /*stype=*/1, CHOLMOD_REAL, &cc);
  if (!M) return false;
  impl_->M = M;
  std::memcpy(M->p, mp.data(), sizeof(int) * mp.size());
  std::memcpy(M->i, mi.data(), sizeof(int) * mi.size());
  std::fill_n(static_cast<double*>(M->x), mi.size(), 0.0);
  for (int j = 0; j < n; ++j) static_cast<double*>(M->x)[diagpos_[j]] = 1.0;
  impl_->L = cholmod_analyze(M, &cc);
  if (!impl_->L || cc.status < CHOLMOD_OK) return false;
  flops_ = cc.fl;
  lnz_ = static_cast<long>(cc.lnz);
  impl_->B = cholmod_allocate_dense(n, 1, n, CHOLMOD_REAL, &cc);
  return impl_->B != nullptr;
}

int NormalCholesky::factor(const std::vector<double>& kval, const double* xdiag, const double* g) {
  cholmod_common& cc = impl_->common;
  cholmod_sparse* M = impl_->M;
  double* mx = static_cast<double*>(M->x);
  std::fill_n(mx, M->nzmax, 0.0);
  for (size_t t = 0; t < pmap_.size(); ++t) mx[pmap_[t]] += kval[pkpos_[t]];
  for (int j = 0; j < n_; ++j) mx[diagpos_[j]] += xdiag[j];
  for (size_t t = 0; t < pair_m_.size(); ++t) {
    mx[pair_m_[t]] += g[pair_row_[t]] * kval[pair_k1_[t]] * kval[pair_k2_[t]];
  }
  double dmax = 0.0;
  for (int j = 0; j < n_; ++j) {
    const double d = mx[diagpos_[j]];
    if (!std::isfinite(d)) return -1;
    dmax = std::max(dmax, std::abs(d));
  }
  cholmod_factorize(M, impl_->L, &cc);
  if (cc.status == CHOLMOD_OK) return 0;
  int shifts = 0;
  for (double rel : kShifts) {
    ++shifts;
    double beta[2] = {rel * dmax, 0.0};
    cholmod_factorize_p(M, beta, nullptr, 0, impl_->L, &cc);
    if (cc.status == CHOLMOD_OK) return shifts;
  }
  return -1;
}

void NormalCholesky::solve(double* x) const {
  Impl& im = *impl_;
  std::memcpy(im.B->x, x, sizeof(double) * n_);
  cholmod_solve2(CHOLMOD_A, im.L, im.B, nullptr, &im.X, nullptr, &im.Y, &im.E, &im.common);
  std::memcpy(x, im.X->x, sizeof(double) * n_);
}

}  // namespace fmpc::miqp::detail
