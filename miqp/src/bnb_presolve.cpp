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

void BranchAndBound::Impl::presolve() {
  PresolveReport& rep = res.presolve;
  const int m = prob.num_rows();
  // Row-wise copy of the linear rows (zero and nonnegative cones) for propagation.
  Eigen::SparseMatrix<double, Eigen::RowMajor, int> R = prob.A;
  std::vector<int> kind(m, -1);  // 0 zero, 1 nonnegative, -1 conic
  int row = 0;
  for (const Cone& c : prob.cones) {
    for (int i = 0; i < c.dim; ++i)
      kind[row + i] = c.type == ConeType::zero ? 0 : (c.type == ConeType::nonnegative ? 1 : -1);
    row += c.dim;
  }
  // Which bounds may be tightened: integer variables always, continuous ones only where the
  // original bound is finite (so the relaxation's row pattern stays what the user gave).
  const Eigen::VectorXd lb0 = lb, ub0 = ub;
  auto may_tighten = [&](int j, bool upper) {
    return int_pos[j] >= 0 || std::isfinite(upper ? ub0[j] : lb0[j]);
  };
  auto log = [&rep](const std::string& s) {
    if (rep.log.size() < 200) rep.log.push_back(s);
  };

  // Bound propagation: for a row aᵀx ≤ β, a_j x_j ≤ β - min activity of the other terms.
  auto propagate_row = [&](int i, double sign) -> bool {  // returns change
    const double beta = sign * prob.b[i];
    double minact = 0.0;
    int ninf = 0, inf_j = -1;
    for (decltype(R)::InnerIterator it(R, i); it; ++it) {
      const double a = sign * it.value();
      const double bnd = a > 0 ? lb[it.col()] : ub[it.col()];
      if (!std::isfinite(bnd)) {
        ++ninf;
        inf_j = static_cast<int>(it.col());
      } else {
        minact += a * bnd;
      }
    }
    if (ninf > 1) return false;
    bool changed = false;
    for (decltype(R)::InnerIterator it(R, i); it; ++it) {
      const int j = static_cast<int>(it.col());
      const double a = sign * it.value();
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
    if (lb[j] != lb0[j] || ub[j] != ub0[j]) {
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
  bool modified = false;
  for (int i = 0; i < m; ++i) {
    if (kind[i] != 1) continue;
    for (decltype(R)::InnerIterator it(R, i); it; ++it) {
      const int k = static_cast<int>(it.col());
      if (int_pos[k] < 0 || lb[k] != 0.0 || ub[k] != 1.0) continue;
      const double ak = it.value();
      double U = 0.0;
      bool finite = true;
      for (decltype(R)::InnerIterator jt(R, i); jt; ++jt) {
        if (jt.col() == k) continue;
        const double a = jt.value();
        const double bnd = a > 0 ? ub[jt.col()] : lb[jt.col()];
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
        std::ostringstream os;
        os << "row " << i << ": coefficient of x" << k << " " << ak << " -> " << beta - U;
        log(os.str());
        it.valueRef() = beta - U;
        modified = true;
        ++rep.coefficients_tightened;
      } else if (ak > 0 && U < beta - slack && ak > beta - U + slack) {
        std::ostringstream os;
        os << "row " << i << ": coefficient of x" << k << " " << ak << " -> " << ak - (beta - U)
           << ", rhs " << beta << " -> " << U;
        log(os.str());
        it.valueRef() = ak - (beta - U);
        prob.b[i] = U;
        modified = true;
        ++rep.coefficients_tightened;
      }
    }
  }
  if (modified) {
    prob.A = R;  // back to CSC
    prob.A.makeCompressed();
  }
}

void BranchAndBound::Impl::detect_sos1() {
  for (const auto& g : prob.sos1_groups) {
    std::vector<int> grp;
    for (int v : g)
      if (int_pos[v] >= 0) grp.push_back(int_pos[v]);
    if (grp.size() >= 2) sos1.push_back(grp);
  }
  if (!set.detect_sos1) return;
  // Rows Σ c·y_i = c over binaries (zero cone, one coefficient value) are SOS1 groups.
  Eigen::SparseMatrix<double, Eigen::RowMajor, int> R = prob.A;
  int row = 0;
  for (const Cone& c : prob.cones) {
    if (c.type == ConeType::zero) {
      for (int i = row; i < row + c.dim; ++i) {
        std::vector<int> grp;
        double coef = 0.0;
        bool ok = true;
        for (decltype(R)::InnerIterator it(R, i); it; ++it) {
          const int j = static_cast<int>(it.col());
          if (int_pos[j] < 0 || lb[j] < 0.0 || ub[j] > 1.0) ok = false;
          if (coef == 0.0) coef = it.value();
          if (it.value() != coef) ok = false;
          grp.push_back(int_pos[j]);
        }
        if (!ok || grp.size() < 2 || coef == 0.0 || prob.b[i] != coef) continue;
        std::sort(grp.begin(), grp.end());
        if (std::find(sos1.begin(), sos1.end(), grp) == sos1.end()) {
          sos1.push_back(grp);
          ++res.presolve.sos1_groups_detected;
        }
      }
    }
    row += c.dim;
  }
}

}  // namespace fmpc::miqp
