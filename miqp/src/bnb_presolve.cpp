/// @file bnb_presolve.cpp
/// Presolve of the branch-and-bound at setup: bound propagation over the linear rows, big-M
/// coefficient tightening and detection of SOS1 rows (docs/miqp_bnb.md, "Presolve").

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "bnb_impl.hpp"

namespace fmpc::miqp {

void BranchAndBound::Impl::index_rows() {
  const int m = prob.num_rows();
  std::vector<int>& rp = ps_row_ptr;
  rp.assign(m + 1, 0);
  for (int j = 0; j < prob.A.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(prob.A, j); it; ++it) ++rp[it.row() + 1];
  for (int i = 0; i < m; ++i) rp[i + 1] += rp[i];
  ps_row_col.resize(static_cast<size_t>(rp[m]));
  ps_row_pos.resize(static_cast<size_t>(rp[m]));
  ps_fill.assign(rp.begin(), rp.end() - 1);
  const double* v0 = prob.A.valuePtr();
  for (int j = 0; j < prob.A.outerSize(); ++j) {
    for (SparseMatrix::InnerIterator it(prob.A, j); it; ++it) {
      const int k = ps_fill[it.row()]++;
      ps_row_col[k] = j;
      ps_row_pos[k] = static_cast<int>(&it.valueRef() - v0);
    }
  }
}

void BranchAndBound::Impl::presolve() {
  PresolveReport& rep = res.presolve;
  const int m = prob.num_rows();
  // Row-wise index of A (columns in increasing order within a row, as a row-major copy has
  // them); the values are read and tightened in prob.A itself, through ps_row_pos.
  index_rows();
  const std::vector<int>& rp = ps_row_ptr;
  const std::vector<int>& rc = ps_row_col;
  const std::vector<int>& rpos = ps_row_pos;
  double* av = prob.A.valuePtr();
  std::vector<int>& kind = ps_kind;  // 0 zero, 1 nonnegative, -1 conic
  kind.assign(m, -1);
  int row = 0;
  for (const Cone& c : prob.cones) {
    for (int i = 0; i < c.dim; ++i)
      kind[row + i] = c.type == ConeType::zero ? 0 : (c.type == ConeType::nonnegative ? 1 : -1);
    row += c.dim;
  }
  // Which bounds may be tightened: integer variables always, continuous ones only where the
  // original bound is finite (so the relaxation's row pattern stays what the user gave).
  ps_lb0 = lb;
  ps_ub0 = ub;
  const Eigen::VectorXd& lb0 = ps_lb0;
  const Eigen::VectorXd& ub0 = ps_ub0;
  auto may_tighten = [&](int j, bool upper) {
    return int_pos[j] >= 0 || std::isfinite(upper ? ub0[j] : lb0[j]);
  };
  auto log = [&rep](const std::string& s) {
    if (rep.log.size() < 200) rep.log.push_back(s);
  };
  const bool logging = set.presolve_log;

  // Bound propagation: for a row aᵀx ≤ β, a_j x_j ≤ β - min activity of the other terms.
  auto propagate_row = [&](int i, double sign) -> bool {  // returns change
    const double beta = sign * prob.b[i];
    double minact = 0.0;
    int ninf = 0, inf_j = -1;
    for (int p = rp[i]; p < rp[i + 1]; ++p) {
      const double a = sign * av[rpos[p]];
      const double bnd = a > 0 ? lb[rc[p]] : ub[rc[p]];
      if (!std::isfinite(bnd)) {
        ++ninf;
        inf_j = rc[p];
      } else {
        minact += a * bnd;
      }
    }
    if (ninf > 1) return false;
    bool changed = false;
    for (int p = rp[i]; p < rp[i + 1]; ++p) {
      const int j = rc[p];
      const double a = sign * av[rpos[p]];
      if (std::abs(a) < 1e-12) continue;
      double rest;
      if (ninf == 1) {
        if (j != inf_j) continue;
        rest = minact;
      } else {
        const double bnd = a > 0 ? lb[j] : ub[j];
        rest = minact - a * bnd;
      }
      const double limit = (beta - rest) / a;
      if (!std::isfinite(limit)) continue;
      if (a > 0) {
        double nu = limit;
        if (int_pos[j] >= 0) nu = std::floor(nu + 1e-9);
        if (nu < ub[j] - 1e-7 * std::max(1.0, std::abs(ub[j])) && may_tighten(j, true)) {
          ub[j] = nu;
          changed = true;
          ++rep.bounds_tightened;
        }
      } else {
        double nl = limit;
        if (int_pos[j] >= 0) nl = std::ceil(nl - 1e-9);
        if (nl > lb[j] + 1e-7 * std::max(1.0, std::abs(lb[j])) && may_tighten(j, false)) {
          lb[j] = nl;
          changed = true;
          ++rep.bounds_tightened;
        }
      }
      if (lb[j] > ub[j] + 1e-9 * std::max(1.0, std::abs(ub[j]))) rep.infeasible = true;
    }
    return changed;
  };
  for (int pass = 0; pass < 20 && !rep.infeasible; ++pass) {
    bool changed = false;
    for (int i = 0; i < m && !rep.infeasible; ++i) {
      if (kind[i] < 0) continue;
      changed |= propagate_row(i, 1.0);
      if (kind[i] == 0) changed |= propagate_row(i, -1.0);
    }
    if (!changed) break;
  }
  if (rep.infeasible) {
    log("bound propagation: a variable's bounds crossed: infeasible");
    return;
  }
  for (int j = 0; j < n; ++j) {
    if (lb[j] > ub[j]) lb[j] = ub[j];  // within round-off
    if (logging && (lb[j] != lb0[j] || ub[j] != ub0[j])) {
      std::ostringstream os;
      os << "x" << j << " bounds [" << lb0[j] << ", " << ub0[j] << "] -> [" << lb[j] << ", "
         << ub[j] << "]";
      log(os.str());
    }
  }

  // Big-M (coefficient) tightening on inequality rows aᵀx + a_k y ≤ β with y binary and U the
  // largest activity of the other terms: if a_k < 0 and U > β, a_k may rise to β - U (at y = 1
  // the row then reads aᵀx ≤ U, still redundant); if a_k > 0 and U < β, a_k and β both drop by
  // β - U (same row at y = 1, still redundant at y = 0).
  for (int i = 0; i < m; ++i) {
    if (kind[i] != 1) continue;
    for (int p = rp[i]; p < rp[i + 1]; ++p) {
      const int k = rc[p];
      if (int_pos[k] < 0 || lb[k] != 0.0 || ub[k] != 1.0) continue;
      double& ak_ref = av[rpos[p]];
      const double ak = ak_ref;
      double U = 0.0;
      bool finite = true;
      for (int q = rp[i]; q < rp[i + 1]; ++q) {
        if (rc[q] == k) continue;
        const double a = av[rpos[q]];
        const double bnd = a > 0 ? ub[rc[q]] : lb[rc[q]];
        if (!std::isfinite(bnd)) {
          finite = false;
          break;
        }
        U += a * bnd;
      }
      if (!finite) continue;
      const double beta = prob.b[i];
      const double slack = 1e-9 * std::max(1.0, std::abs(beta));
      if (ak < 0 && U > beta + slack && ak < beta - U - slack) {
        if (logging) {
          std::ostringstream os;
          os << "row " << i << ": coefficient of x" << k << " " << ak << " -> " << beta - U;
          log(os.str());
        }
        ak_ref = beta - U;
        ++rep.coefficients_tightened;
      } else if (ak > 0 && U < beta - slack && ak > beta - U + slack) {
        if (logging) {
          std::ostringstream os;
          os << "row " << i << ": coefficient of x" << k << " " << ak << " -> " << ak - (beta - U)
             << ", rhs " << beta << " -> " << U;
          log(os.str());
        }
        ak_ref = ak - (beta - U);
        prob.b[i] = U;
        ++rep.coefficients_tightened;
      }
    }
  }
}

void BranchAndBound::Impl::push_sos1(const std::vector<int>& grp) {
  if (sos1_count < sos1.size())
    sos1[sos1_count].assign(grp.begin(), grp.end());
  else
    sos1.push_back(grp);
  ++sos1_count;
}

void BranchAndBound::Impl::detect_sos1() {
  // The groups are written over the slots of the last setup's (push_sos1); the unused ones
  // are dropped on every return.
  sos1_count = 0;
  struct Trim {
    BranchAndBound::Impl& d;
    ~Trim() { d.sos1.resize(d.sos1_count); }
  } trim{*this};
  std::vector<int>& grp = ps_group;
  for (const auto& g : prob.sos1_groups) {
    grp.clear();
    for (int v : g)
      if (int_pos[v] >= 0) grp.push_back(int_pos[v]);
    if (grp.size() >= 2) push_sos1(grp);
  }
  if (!set.detect_sos1) return;
  // Rows Σ c·y_i = c over binaries (zero cone, one coefficient value) are SOS1 groups.
  index_rows();
  const double* av = prob.A.valuePtr();
  int row = 0;
  for (const Cone& c : prob.cones) {
    if (c.type == ConeType::zero) {
      for (int i = row; i < row + c.dim; ++i) {
        grp.clear();
        double coef = 0.0;
        bool ok = true;
        for (int p = ps_row_ptr[i]; p < ps_row_ptr[i + 1]; ++p) {
          const int j = ps_row_col[p];
          const double v = av[ps_row_pos[p]];
          if (int_pos[j] < 0 || lb[j] < 0.0 || ub[j] > 1.0) ok = false;
          if (coef == 0.0) coef = v;
          if (v != coef) ok = false;
          grp.push_back(int_pos[j]);
        }
        if (!ok || grp.size() < 2 || coef == 0.0 || prob.b[i] != coef) continue;
        std::sort(grp.begin(), grp.end());
        const auto used = sos1.begin() + static_cast<std::ptrdiff_t>(sos1_count);
        if (std::find(sos1.begin(), used, grp) == used) {
          push_sos1(grp);
          ++res.presolve.sos1_groups_detected;
        }
      }
    }
    row += c.dim;
  }
}

}  // namespace fmpc::miqp
