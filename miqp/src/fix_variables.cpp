/// @file fix_variables.cpp
/// Substitution of fixed variables out of a Problem (fix_variables.hpp), afresh or into a
/// kept workspace that rewrites only the values when the pattern is that of the last call.

#include "fmpc/miqp/fix_variables.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace fmpc::miqp {

void FixedVariables::full_x(const Eigen::Ref<const Eigen::VectorXd>& x_free,
                            Eigen::VectorXd& x) const {
  if (x_free.size() != static_cast<Eigen::Index>(free_vars.size()))
    throw std::invalid_argument("FixedVariables::full_x: x_free: expected size " +
                                std::to_string(free_vars.size()) + ", got " +
                                std::to_string(x_free.size()));
  x = fixed_x;
  for (std::size_t k = 0; k < free_vars.size(); ++k)
    x[free_vars[k]] = x_free[static_cast<Eigen::Index>(k)];
}

Eigen::VectorXd FixedVariables::full_x(const Eigen::Ref<const Eigen::VectorXd>& x_free) const {
  Eigen::VectorXd x;
  full_x(x_free, x);
  return x;
}

void FixedVariables::free_part(const Eigen::Ref<const Eigen::VectorXd>& v,
                               Eigen::VectorXd& out) const {
  if (v.size() != fixed_x.size())
    throw std::invalid_argument("FixedVariables::free_part: v: expected size " +
                                std::to_string(fixed_x.size()) + ", got " +
                                std::to_string(v.size()));
  out.resize(static_cast<Eigen::Index>(free_vars.size()));
  // 0.0 + v_j is what the product Sᵀv with the selection matrix gives (a -0 becomes +0), so
  // bounds taken here equal the ones fix_variables derives.
  for (std::size_t k = 0; k < free_vars.size(); ++k)
    out[static_cast<Eigen::Index>(k)] = 0.0 + v[free_vars[k]];
}

Eigen::VectorXd FixedVariables::free_part(const Eigen::Ref<const Eigen::VectorXd>& v) const {
  Eigen::VectorXd out;
  free_part(v, out);
  return out;
}

namespace {

bool same_pattern(const SparseMatrix& M, const std::vector<int>& outer,
                  const std::vector<int>& inner) {
  if (!M.isCompressed()) return false;
  if (static_cast<std::size_t>(M.outerSize()) + 1 != outer.size() ||
      static_cast<std::size_t>(M.nonZeros()) != inner.size())
    return false;
  return std::equal(outer.begin(), outer.end(), M.outerIndexPtr()) &&
         std::equal(inner.begin(), inner.end(), M.innerIndexPtr());
}

void record_pattern(const SparseMatrix& M, std::vector<int>& outer, std::vector<int>& inner) {
  outer.assign(M.outerIndexPtr(), M.outerIndexPtr() + M.outerSize() + 1);
  inner.assign(M.innerIndexPtr(), M.innerIndexPtr() + M.nonZeros());
}

/// The positions in M (compressed) of the entries that a selection of its columns `cols`
/// (and, with `new_row`, of its rows: those with new_row[i] >= 0, renumbered) keeps, in the
/// order of the selected matrix R. True when they reproduce R exactly: its pattern, and each
/// value bit for bit (the selection's products multiply by 1.0 and add nothing).
bool map_entries(const SparseMatrix& M, const std::vector<int>& cols,
                 const std::vector<int>* new_row, const SparseMatrix& R, std::vector<int>& src) {
  src.clear();
  if (!M.isCompressed() || !R.isCompressed()) return false;
  if (R.outerSize() != static_cast<Eigen::Index>(cols.size())) return false;
  const int* mo = M.outerIndexPtr();
  const int* mi = M.innerIndexPtr();
  const int* ro = R.outerIndexPtr();
  const int* ri = R.innerIndexPtr();
  const double* mv = M.valuePtr();
  const double* rv = R.valuePtr();
  for (std::size_t c = 0; c < cols.size(); ++c) {
    if (ro[c] != static_cast<int>(src.size())) return false;
    for (int pos = mo[cols[c]]; pos < mo[cols[c] + 1]; ++pos) {
      const int row = new_row ? (*new_row)[mi[pos]] : mi[pos];
      if (row < 0) continue;
      const int e = static_cast<int>(src.size());
      if (e >= ro[c + 1] || ri[e] != row || std::memcmp(&rv[e], &mv[pos], sizeof(double)) != 0)
        return false;
      src.push_back(pos);
    }
    if (ro[c + 1] != static_cast<int>(src.size())) return false;
  }
  return static_cast<Eigen::Index>(src.size()) == R.nonZeros();
}

}  // namespace

bool FixedVariablesWorkspace::reusable(const Problem& p, const std::vector<int>& vars_) const {
  const int nv = p.num_vars();
  return valid && nv == n && p.num_rows() == m && p.A.rows() == p.num_rows() &&
         (p.lb.size() == nv) == has_lb && (p.ub.size() == nv) == has_ub && vars_ == vars &&
         same_pattern(p.P, p_outer, p_inner) && same_pattern(p.A, a_outer, a_inner);
}

FixedVariables fix_variables(const Problem& p, const std::vector<int>& vars,
                             const Eigen::Ref<const Eigen::VectorXd>& values) {
  FixedVariablesWorkspace ws;
  fix_variables(p, vars, values, ws);
  return std::move(ws.fixed);
}

FixedVariables& fix_variables(const Problem& p, const std::vector<int>& vars,
                              const Eigen::Ref<const Eigen::VectorXd>& values,
                              FixedVariablesWorkspace& ws) {
  const int n = p.num_vars();
  if (values.size() != static_cast<Eigen::Index>(vars.size()))
    throw std::invalid_argument("fix_variables: values: expected size " +
                                std::to_string(vars.size()) + " (one per fixed variable), got " +
                                std::to_string(values.size()));
  FixedVariables& out = ws.fixed;
  ws.reused = false;
  out.fixed_x.setZero(n);
  std::vector<char>& fixed = ws.mark;
  fixed.assign(static_cast<std::size_t>(n), 0);
  for (std::size_t i = 0; i < vars.size(); ++i) {
    const int j = vars[i];
    if (j < 0 || j >= n)
      throw std::invalid_argument("fix_variables: vars[" + std::to_string(i) +
                                  "]: expected an index in [0, " + std::to_string(n) + "), got " +
                                  std::to_string(j));
    if (fixed[j])
      throw std::invalid_argument("fix_variables: vars[" + std::to_string(i) +
                                  "]: expected each variable once, got " + std::to_string(j) +
                                  " again");
    const double v = values[static_cast<Eigen::Index>(i)];
    if (!std::isfinite(v))
      throw std::invalid_argument("fix_variables: values[" + std::to_string(i) +
                                  "]: expected a finite value, got " + std::to_string(v));
    fixed[j] = 1;
    out.fixed_x[j] = v;
  }
  const bool has_lb = p.lb.size() == n, has_ub = p.ub.size() == n;
  const bool same = ws.reusable(p, vars);
  Problem& f = out.problem;
  // x = S x_f + x̄ with S the n x nf selection of the free columns.
  const SparseMatrix& S = ws.select;
  if (same) {
    // The free set, S and the patterns of SᵀPS and AS are the last call's: their entries
    // are entries of P and A (the products multiply by 1.0 and sum single terms).
    const double* pv = p.P.valuePtr();
    double* fpv = f.P.valuePtr();
    for (std::size_t e = 0; e < ws.p_src.size(); ++e) fpv[e] = pv[ws.p_src[e]];
    const double* av = p.A.valuePtr();
    double* fav = f.A.valuePtr();
    for (std::size_t e = 0; e < ws.a_src.size(); ++e) fav[e] = av[ws.a_src[e]];
    ws.reused = true;
  } else {
    ws.valid = false;
    ws.new_index.assign(static_cast<std::size_t>(n), -1);
    out.free_vars.clear();
    for (int j = 0; j < n; ++j)
      if (!fixed[j]) {
        ws.new_index[j] = static_cast<int>(out.free_vars.size());
        out.free_vars.push_back(j);
      }
    const int nf = static_cast<int>(out.free_vars.size());
    std::vector<Triplet> t;
    t.reserve(out.free_vars.size());
    for (int c = 0; c < nf; ++c) t.emplace_back(out.free_vars[c], c, 1.0);
    ws.select.resize(n, nf);
    ws.select.setFromTriplets(t.begin(), t.end());
    f.P = S.transpose() * p.P * S;
    f.A = p.A * S;
    // The pattern and the entries' origins, for the next call.
    ws.n = n;
    ws.m = p.num_rows();
    ws.has_lb = has_lb;
    ws.has_ub = has_ub;
    ws.vars = vars;
    record_pattern(p.P, ws.p_outer, ws.p_inner);
    record_pattern(p.A, ws.a_outer, ws.a_inner);
    ws.valid = p.A.rows() == p.num_rows() &&
               map_entries(p.P, out.free_vars, &ws.new_index, f.P, ws.p_src) &&
               map_entries(p.A, out.free_vars, nullptr, f.A, ws.a_src);
  }

  // The vectors by the same Eigen products whichever path was taken (into kept storage).
  const Eigen::VectorXd& xbar = out.fixed_x;
  ws.px.noalias() = p.P * xbar;
  ws.w = p.q + ws.px;
  f.q.noalias() = S.transpose() * ws.w;
  f.r = p.r + p.q.dot(xbar) + 0.5 * xbar.dot(ws.px);
  f.b.noalias() = p.b - p.A * xbar;
  f.cones = p.cones;
  if (has_lb)
    f.lb.noalias() = S.transpose() * p.lb;
  else
    f.lb.resize(0);
  if (has_ub)
    f.ub.noalias() = S.transpose() * p.ub;
  else
    f.ub.resize(0);

  const std::vector<int>& new_index = ws.new_index;
  f.integer_vars.clear();
  for (int j : p.integer_vars)
    if (j >= 0 && j < n && new_index[j] >= 0) f.integer_vars.push_back(new_index[j]);
  // SOS1 groups with at least two free members, written over the last result's slots.
  std::size_t groups = 0;
  for (const std::vector<int>& g : p.sos1_groups) {
    const auto kept = std::count_if(g.begin(), g.end(),
                                    [&](int j) { return j >= 0 && j < n && new_index[j] >= 0; });
    if (kept < 2) continue;
    if (f.sos1_groups.size() <= groups) f.sos1_groups.emplace_back();
    std::vector<int>& slot = f.sos1_groups[groups++];
    slot.clear();
    for (int j : g)
      if (j >= 0 && j < n && new_index[j] >= 0) slot.push_back(new_index[j]);
  }
  f.sos1_groups.resize(groups);
  if (static_cast<int>(p.var_names.size()) == n) {
    f.var_names.resize(out.free_vars.size());
    for (std::size_t k = 0; k < out.free_vars.size(); ++k)
      f.var_names[k] = p.var_names[out.free_vars[k]];
  } else {
    f.var_names.clear();
  }
  f.row_names = p.row_names;
  f.name = p.name;
  return out;
}

}  // namespace fmpc::miqp
