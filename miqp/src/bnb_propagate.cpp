#include "bnb_propagate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fmpc::miqp::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Derived bounds beyond this magnitude are not used (they only add ill-conditioned rows).
constexpr double kMaxDerivedBound = 1e6;
/// A bound moves only when it improves by more than this (relative), so sweeps end.
constexpr double kMinImprovement = 1e-7;
/// Derived continuous bounds are widened by this (relative) against round-off.
constexpr double kWiden = 1e-9;

}  // namespace

void Propagator::setup(const Problem& p, const std::vector<char>& is_int) {
  // Every buffer keeps its storage: set up again on a problem of the same shapes and pattern,
  // nothing is allocated.
  n_ = p.num_vars();
  is_int_ = is_int;
  // A by rows (columns in increasing order within a row, explicit zeros kept here and skipped
  // below): arp_ / arc_ / arv_.
  const int m = p.num_rows();
  arp_.assign(m + 1, 0);
  for (int j = 0; j < p.A.outerSize(); ++j) {
    for (SparseMatrix::InnerIterator it(p.A, j); it; ++it) ++arp_[it.row() + 1];
  }
  for (int i = 0; i < m; ++i) arp_[i + 1] += arp_[i];
  arc_.resize(static_cast<size_t>(arp_[m]));
  arv_.resize(static_cast<size_t>(arp_[m]));
  fill_.assign(arp_.begin(), arp_.end() - 1);
  for (int j = 0; j < p.A.outerSize(); ++j) {
    for (SparseMatrix::InnerIterator it(p.A, j); it; ++it) {
      const int pos = fill_[it.row()]++;
      arc_[pos] = j;
      arv_[pos] = it.value();
    }
  }
  rp_.assign(1, 0);
  ci_.clear();
  val_.clear();
  rhs_.clear();
  two_sided_.clear();
  int row = 0;
  for (const Cone& c : p.cones) {
    for (int i = row; i < row + c.dim; ++i) {
      if (c.type == ConeType::second_order) continue;
      for (int q = arp_[i]; q < arp_[i + 1]; ++q) {
        if (arv_[q] == 0.0) continue;
        ci_.push_back(arc_[q]);
        val_.push_back(arv_[q]);
      }
      rp_.push_back(static_cast<int>(ci_.size()));
      rhs_.push_back(p.b[i]);
      two_sided_.push_back(c.type == ConeType::zero ? 1 : 0);
    }
    row += c.dim;
  }
  pl_.assign(n_, 0.0);
  pu_.assign(n_, 0.0);
  ul_.assign(n_, 0.0);
  uu_.assign(n_, 0.0);
  // Column structure.
  const int rows = static_cast<int>(rhs_.size());
  cp_.assign(n_ + 1, 0);
  for (int j : ci_) ++cp_[j + 1];
  for (int j = 0; j < n_; ++j) cp_[j + 1] += cp_[j];
  ri_.assign(ci_.size(), 0);
  fill_.assign(cp_.begin(), cp_.end() - 1);
  for (int r = 0; r < rows; ++r)
    for (int q = rp_[r]; q < rp_[r + 1]; ++q) ri_[fill_[ci_[q]]++] = r;
  dirty_.assign(rows, 0);
  pending_.assign(rows, 0);
  last_valid_ = false;
}

bool Propagator::row_pass(int r, double sign, std::vector<double>& l, std::vector<double>& u,
                          bool& changed) const {
  const double beta = sign * rhs_[r];
  double minact = 0.0;
  int ninf = 0, inf_j = -1;
  for (int p = rp_[r]; p < rp_[r + 1]; ++p) {
    const double a = sign * val_[p];
    const double bnd = a > 0 ? l[ci_[p]] : u[ci_[p]];
    if (!std::isfinite(bnd)) {
      if (++ninf > 1) return true;
      inf_j = ci_[p];
    } else {
      minact += a * bnd;
    }
  }
  const double slack = 1e-9 * (1.0 + std::abs(beta));
  if (ninf == 0 && minact > beta + slack * 10.0 + 1e-9 * std::abs(minact)) return false;
  for (int p = rp_[r]; p < rp_[r + 1]; ++p) {
    const int j = ci_[p];
    const double a = sign * val_[p];
    if (std::abs(a) < 1e-9) continue;
    double rest;
    if (ninf == 1) {
      if (j != inf_j) continue;
      rest = minact;
    } else {
      rest = minact - a * (a > 0 ? l[j] : u[j]);
    }
    double limit = (beta - rest) / a;
    if (!std::isfinite(limit)) continue;
    if (a > 0) {
      if (is_int_[j])
        limit = std::floor(limit + 1e-6);
      else
        limit += kWiden * (1.0 + std::abs(limit));
      if (std::abs(limit) > kMaxDerivedBound && !is_int_[j]) continue;
      // (From an infinite bound the improvement test would read inf - inf: always improve.)
      if (!std::isfinite(u[j]) || limit < u[j] - kMinImprovement * (1.0 + std::abs(u[j]))) {
        u[j] = limit;
        changed = true;
        mark_var(j);
      }
    } else {
      if (is_int_[j])
        limit = std::ceil(limit - 1e-6);
      else
        limit -= kWiden * (1.0 + std::abs(limit));
      if (std::abs(limit) > kMaxDerivedBound && !is_int_[j]) continue;
      if (!std::isfinite(l[j]) || limit > l[j] + kMinImprovement * (1.0 + std::abs(l[j]))) {
        l[j] = limit;
        changed = true;
        mark_var(j);
      }
    }
    if (l[j] > u[j]) {
      if (is_int_[j] || l[j] > u[j] + 1e-9 * (1.0 + std::abs(u[j]))) return false;
      const double mid = 0.5 * (l[j] + u[j]);
      l[j] = u[j] = mid;
    }
  }
  return true;
}

bool Propagator::run(std::vector<double>& l, std::vector<double>& u, int passes) const {
  const int rows = static_cast<int>(rhs_.size());
  for (int pass = 0; pass < passes; ++pass) {
    bool any = false;
    for (int r = 0; r < rows; ++r) {
      if (!dirty_[r]) continue;
      dirty_[r] = 0;
      any = true;
      bool changed = false;
      if (!row_pass(r, 1.0, l, u, changed)) return false;
      if (two_sided_[r] && !row_pass(r, -1.0, l, u, changed)) return false;
    }
    if (!any) break;
  }
  return true;
}

bool Propagator::propagate(std::vector<double>& l, std::vector<double>& u, int passes) const {
  std::fill(dirty_.begin(), dirty_.end(), 1);
  const bool ok = run(l, u, passes);
  last_valid_ = ok;
  if (ok) {
    pending_ = dirty_;
    last_l_ = l;
    last_u_ = u;
  }
  std::fill(dirty_.begin(), dirty_.end(), 0);
  return ok;
}

bool Propagator::probe_sos1(std::vector<double>& l, std::vector<double>& u,
                            const std::vector<std::vector<int>>& groups, int passes) const {
  // Rows that a probe must visit besides those of the group's members: the ones propagate()
  // left unvisited for exactly these bounds, else all; plus those of variables moved since.
  if (last_valid_ && l == last_l_ && u == last_u_)
    base_ = pending_;
  else
    base_.assign(rhs_.size(), 1);
  last_valid_ = false;
  for (const std::vector<int>& g : groups) {
    int free_members = 0;
    for (int k : g)
      if (u[k] > 0.5) ++free_members;
    if (free_members == 0) return false;
    if (free_members == 1) continue;
    bool any = false;
    for (int k : g) {
      if (u[k] <= 0.5) continue;
      pl_ = l;
      pu_ = u;
      pl_[k] = std::max(pl_[k], 1.0);
      for (int o : g)
        if (o != k) pu_[o] = std::min(pu_[o], 0.0);
      dirty_ = base_;
      for (int o : g) mark_var(o);
      const bool ok = run(pl_, pu_, passes);
      std::fill(dirty_.begin(), dirty_.end(), 0);
      if (!ok) {
        u[k] = 0.0;  // this member cannot be the one: fixed to zero
        mark_rows(k, base_);
        if (l[k] > 0.5) return false;
        continue;
      }
      if (!any) {
        ul_ = pl_;
        uu_ = pu_;
        any = true;
      } else {
        for (int j = 0; j < n_; ++j) {
          ul_[j] = std::min(ul_[j], pl_[j]);
          uu_[j] = std::max(uu_[j], pu_[j]);
        }
      }
    }
    if (!any) return false;
    for (int j = 0; j < n_; ++j) {
      const double nl = std::max(l[j], ul_[j]), nu = std::min(u[j], uu_[j]);
      if (nl != l[j] || nu != u[j]) mark_rows(j, base_);
      l[j] = nl;
      u[j] = nu;
    }
  }
  return true;
}

}  // namespace fmpc::miqp::detail
