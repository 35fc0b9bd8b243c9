/// @file fix_variables.cpp
/// Substitution of fixed variables out of a Problem (fix_variables.hpp).

#include "fmpc/miqp/fix_variables.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fmpc::miqp {

Eigen::VectorXd FixedVariables::full_x(const Eigen::Ref<const Eigen::VectorXd>& x_free) const {
  if (x_free.size() != static_cast<Eigen::Index>(free_vars.size()))
    throw std::invalid_argument("FixedVariables::full_x: x_free: expected size " +
                                std::to_string(free_vars.size()) + ", got " +
                                std::to_string(x_free.size()));
  Eigen::VectorXd x = fixed_x;
  for (std::size_t k = 0; k < free_vars.size(); ++k)
    x[free_vars[k]] = x_free[static_cast<Eigen::Index>(k)];
  return x;
}

Eigen::VectorXd FixedVariables::free_part(const Eigen::Ref<const Eigen::VectorXd>& v) const {
  if (v.size() != fixed_x.size())
    throw std::invalid_argument("FixedVariables::free_part: v: expected size " +
                                std::to_string(fixed_x.size()) + ", got " +
                                std::to_string(v.size()));
  Eigen::VectorXd out(static_cast<Eigen::Index>(free_vars.size()));
  // 0.0 + v_j is what the product Sᵀv with the selection matrix gives (a -0 becomes +0), so
  // bounds taken here equal the ones fix_variables derives.
  for (std::size_t k = 0; k < free_vars.size(); ++k)
    out[static_cast<Eigen::Index>(k)] = 0.0 + v[free_vars[k]];
  return out;
}

FixedVariables fix_variables(const Problem& p, const std::vector<int>& vars,
                             const Eigen::Ref<const Eigen::VectorXd>& values) {
  const int n = p.num_vars();
  if (values.size() != static_cast<Eigen::Index>(vars.size()))
    throw std::invalid_argument("fix_variables: values: expected size " +
                                std::to_string(vars.size()) + " (one per fixed variable), got " +
                                std::to_string(values.size()));
  FixedVariables out;
  out.fixed_x = Eigen::VectorXd::Zero(n);
  std::vector<char> fixed(static_cast<std::size_t>(n), 0);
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
  std::vector<int> new_index(static_cast<std::size_t>(n), -1);
  for (int j = 0; j < n; ++j)
    if (!fixed[j]) {
      new_index[j] = static_cast<int>(out.free_vars.size());
      out.free_vars.push_back(j);
    }
  const int nf = static_cast<int>(out.free_vars.size());

  // x = S x_f + x̄ with S the n x nf selection of the free columns.
  SparseMatrix S(n, nf);
  std::vector<Triplet> t;
  t.reserve(out.free_vars.size());
  for (int c = 0; c < nf; ++c) t.emplace_back(out.free_vars[c], c, 1.0);
  S.setFromTriplets(t.begin(), t.end());
  const Eigen::VectorXd& xbar = out.fixed_x;
  Problem& f = out.problem;
  f.P = S.transpose() * p.P * S;
  const Eigen::VectorXd Pxbar = p.P * xbar;
  f.q = S.transpose() * (p.q + Pxbar);
  f.r = p.r + p.q.dot(xbar) + 0.5 * xbar.dot(Pxbar);
  f.A = p.A * S;
  f.b = p.b - p.A * xbar;
  f.cones = p.cones;
  if (p.lb.size() == n) f.lb = S.transpose() * p.lb;
  if (p.ub.size() == n) f.ub = S.transpose() * p.ub;

  for (int j : p.integer_vars)
    if (j >= 0 && j < n && new_index[j] >= 0) f.integer_vars.push_back(new_index[j]);
  for (const std::vector<int>& g : p.sos1_groups) {
    std::vector<int> kept;
    for (int j : g)
      if (j >= 0 && j < n && new_index[j] >= 0) kept.push_back(new_index[j]);
    if (kept.size() >= 2) f.sos1_groups.push_back(std::move(kept));
  }
  if (static_cast<int>(p.var_names.size()) == n)
    for (int j : out.free_vars) f.var_names.push_back(p.var_names[j]);
  f.row_names = p.row_names;
  f.name = p.name;
  return out;
}

}  // namespace fmpc::miqp
