#include "fmpc/miqp/problem.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fmpc/miqp/refuse.hpp"

namespace fmpc::miqp {
namespace {

std::string dims(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + "x" + std::to_string(c);
}

void check_finite(const SparseMatrix& M, const std::string& field) {
  for (int k = 0; k < M.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(M, k); it; ++it)
      if (!std::isfinite(it.value()))
        refuse(field, "finite entries",
               std::to_string(it.value()) + " at (" + std::to_string(it.row()) + ", " +
                   std::to_string(it.col()) + ")");
}

void check_finite(const Eigen::VectorXd& v, const std::string& field) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      refuse(field, "finite entries", std::to_string(v[i]) + " at " + std::to_string(i));
}

}  // namespace

double Problem::objective(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Eigen::VectorXd work;
  return objective(x, work);
}

double Problem::objective(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd& work) const {
  work.resize(P.rows());
  work.noalias() = P * x;
  return 0.5 * x.dot(work) + q.dot(x) + r;
}

void Problem::validate() const {
  const Eigen::Index n = q.size();
  const Eigen::Index m = b.size();
  if (P.rows() != n || P.cols() != n) refuse("P", "size " + dims(n, n), dims(P.rows(), P.cols()));
  if (A.rows() != m || A.cols() != n) refuse("A", "size " + dims(m, n), dims(A.rows(), A.cols()));
  check_finite(P, "P");
  check_finite(A, "A");
  check_finite(q, "q");
  check_finite(b, "b");
  if (!std::isfinite(r)) refuse("r", "a finite constant", std::to_string(r));

  long total = 0;
  for (std::size_t i = 0; i < cones.size(); ++i) {
    const Cone& c = cones[i];
    if (c.dim < 1)
      refuse("cones[" + std::to_string(i) + "].dim", "at least 1", std::to_string(c.dim));
    total += c.dim;
  }
  if (total != m)
    refuse("cones", "dimensions summing to " + std::to_string(m) + " (rows of A)",
           std::to_string(total));

  if (lb.size() != 0 && lb.size() != n)
    refuse("lb", "size 0 or " + std::to_string(n), std::to_string(lb.size()));
  if (ub.size() != 0 && ub.size() != n)
    refuse("ub", "size 0 or " + std::to_string(n), std::to_string(ub.size()));
  for (Eigen::Index i = 0; i < lb.size(); ++i) {
    if (std::isnan(lb[i]) || lb[i] == std::numeric_limits<double>::infinity())
      refuse("lb[" + std::to_string(i) + "]", "a number or -inf", std::to_string(lb[i]));
  }
  for (Eigen::Index i = 0; i < ub.size(); ++i) {
    if (std::isnan(ub[i]) || ub[i] == -std::numeric_limits<double>::infinity())
      refuse("ub[" + std::to_string(i) + "]", "a number or +inf", std::to_string(ub[i]));
    if (lb.size() == n && lb[i] > ub[i])
      refuse("lb[" + std::to_string(i) + "]", "lb <= ub = " + std::to_string(ub[i]),
             std::to_string(lb[i]));
  }
  for (int v : integer_vars)
    if (v < 0 || v >= n)
      refuse("integer_vars", "indices in [0, " + std::to_string(n) + ")", std::to_string(v));
  for (const auto& g : sos1_groups)
    for (int v : g)
      if (v < 0 || v >= n)
        refuse("sos1_groups", "indices in [0, " + std::to_string(n) + ")", std::to_string(v));
  if (!var_names.empty() && static_cast<Eigen::Index>(var_names.size()) != n)
    refuse("var_names", "size 0 or " + std::to_string(n), std::to_string(var_names.size()));
  if (!row_names.empty() && static_cast<Eigen::Index>(row_names.size()) != m)
    refuse("row_names", "size 0 or " + std::to_string(m), std::to_string(row_names.size()));

  // Symmetry: P - Pᵀ must vanish relative to the magnitude of P. Each stored entry P_ij is
  // compared with P_ji looked up in column i (zero when absent), which covers every entry of
  // P - Pᵀ without forming it: validation runs at every MPC solve and allocates nothing.
  if (n > 0) {
    double max_abs = 0.0, max_diff = 0.0;
    for (int k = 0; k < P.outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(P, k); it; ++it) {
        max_abs = std::max(max_abs, std::abs(it.value()));
        const double d = std::abs(it.value() - P.coeff(it.col(), it.row()));
        if (d > max_diff) max_diff = d;
      }
    if (max_diff > 1e-12 * std::max(1.0, max_abs))
      refuse("P", "a symmetric matrix (both triangles stored)",
             "max |P - Pᵀ| = " + std::to_string(max_diff));

    // Clearly indefinite: a negative diagonal entry, or a 2x2 principal minor
    // P_ii P_jj - P_ij² that is negative beyond round-off.
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d = P.coeff(i, i);
      if (d < -1e-12 * std::max(1.0, max_abs))
        refuse("P", "a positive semidefinite matrix",
               "diagonal entry " + std::to_string(d) + " at " + std::to_string(i));
    }
    for (int k = 0; k < P.outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(P, k); it; ++it) {
        const Eigen::Index i = it.row(), j = it.col();
        if (i >= j) continue;
        const double minor = P.coeff(i, i) * P.coeff(j, j) - it.value() * it.value();
        if (minor < -1e-9 * std::max(1.0, max_abs * max_abs))
          refuse("P", "a positive semidefinite matrix",
                 "negative 2x2 principal minor " + std::to_string(minor) + " at (" +
                     std::to_string(i) + ", " + std::to_string(j) + ")");
      }
  }
}

Problem::Violation Problem::constraint_violation(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Eigen::VectorXd work;
  return constraint_violation(x, work);
}

Problem::Violation Problem::constraint_violation(const Eigen::Ref<const Eigen::VectorXd>& x,
                                                 Eigen::VectorXd& work) const {
  Violation v;
  work.resize(b.size());
  work.noalias() = b - A * x;  // must lie in K
  const Eigen::VectorXd& s = work;
  auto record = [&v](double viol, double rhs) {
    if (viol <= 0.0) return;
    v.absolute = std::max(v.absolute, viol);
    v.scaled = std::max(v.scaled, viol / (1.0 + std::abs(rhs)));
  };
  int row = 0;
  for (const Cone& c : cones) {
    switch (c.type) {
      case ConeType::zero:
        for (int i = 0; i < c.dim; ++i) record(std::abs(s[row + i]), b[row + i]);
        break;
      case ConeType::nonnegative:
        for (int i = 0; i < c.dim; ++i) record(-s[row + i], b[row + i]);
        break;
      case ConeType::second_order: {
        const double t = s[row];
        const double nu = s.segment(row + 1, c.dim - 1).norm();
        record(nu - t, b.segment(row, c.dim).cwiseAbs().maxCoeff());
        break;
      }
    }
    row += c.dim;
  }
  for (Eigen::Index i = 0; i < lb.size(); ++i)
    if (std::isfinite(lb[i])) record(lb[i] - x[i], lb[i]);
  for (Eigen::Index i = 0; i < ub.size(); ++i)
    if (std::isfinite(ub[i])) record(x[i] - ub[i], ub[i]);
  return v;
}

Problem DenseProblem::to_sparse() const {
  Problem p;
  p.P = P.sparseView(0.0, 0.0);
  p.q = q;
  p.r = r;
  p.A = A.sparseView(0.0, 0.0);
  p.b = b;
  p.cones = cones;
  p.lb = lb;
  p.ub = ub;
  p.integer_vars = integer_vars;
  p.P.makeCompressed();
  p.A.makeCompressed();
  return p;
}

ProblemBuilder::ProblemBuilder(int num_vars) : n_(num_vars) {
  if (num_vars < 0) refuse("num_vars", "a nonnegative count", std::to_string(num_vars));
  p_.P.resize(n_, n_);
  p_.q = Eigen::VectorXd::Zero(n_);
}

void ProblemBuilder::set_objective(const SparseMatrix& P, const Eigen::VectorXd& q, double r) {
  if (P.rows() != n_ || P.cols() != n_)
    refuse("P", "size " + dims(n_, n_), dims(P.rows(), P.cols()));
  if (q.size() != n_) refuse("q", "size " + std::to_string(n_), std::to_string(q.size()));
  p_.P = P;
  p_.q = q;
  p_.r = r;
}

void ProblemBuilder::add_rows(ConeType type, const SparseMatrix& A_blk,
                              const Eigen::VectorXd& b_blk) {
  if (A_blk.cols() != n_)
    refuse("A_blk", std::to_string(n_) + " columns", std::to_string(A_blk.cols()));
  if (A_blk.rows() != b_blk.size())
    refuse("b_blk", "size " + std::to_string(A_blk.rows()) + " (rows of A_blk)",
           std::to_string(b_blk.size()));
  if (A_blk.rows() == 0) return;
  for (int k = 0; k < A_blk.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(A_blk, k); it; ++it)
      a_triplets_.emplace_back(m_ + static_cast<int>(it.row()), static_cast<int>(it.col()),
                               it.value());
  for (Eigen::Index i = 0; i < b_blk.size(); ++i) b_.push_back(b_blk[i]);
  const int rows = static_cast<int>(A_blk.rows());
  // Adjacent zero / nonnegative blocks merge into one cone entry; an SOC is always its own.
  if (type != ConeType::second_order && !p_.cones.empty() && p_.cones.back().type == type)
    p_.cones.back().dim += rows;
  else
    p_.cones.push_back({type, rows});
  m_ += rows;
}

void ProblemBuilder::add_rotated_soc(const SparseMatrix& A_blk, const Eigen::VectorXd& b_blk) {
  if (A_blk.rows() < 2)
    refuse("A_blk", "at least 2 rows for a rotated cone", std::to_string(A_blk.rows()));
  // s = b - Ax = (u, v, w); 2uv ≥ ‖w‖² ⇔ ‖((u - v)/√2, w)‖ ≤ (u + v)/√2.
  const double h = 1.0 / std::sqrt(2.0);
  SparseMatrix T(A_blk.rows(), A_blk.rows());
  std::vector<Triplet> t;
  t.emplace_back(0, 0, h);
  t.emplace_back(0, 1, h);
  t.emplace_back(1, 0, h);
  t.emplace_back(1, 1, -h);
  for (int i = 2; i < A_blk.rows(); ++i) t.emplace_back(i, i, 1.0);
  T.setFromTriplets(t.begin(), t.end());
  const SparseMatrix TA = T * A_blk;
  add_rows(ConeType::second_order, TA, T * b_blk);
}

void ProblemBuilder::set_bounds(const Eigen::VectorXd& lb, const Eigen::VectorXd& ub) {
  if (lb.size() != n_) refuse("lb", "size " + std::to_string(n_), std::to_string(lb.size()));
  if (ub.size() != n_) refuse("ub", "size " + std::to_string(n_), std::to_string(ub.size()));
  p_.lb = lb;
  p_.ub = ub;
}

void ProblemBuilder::set_integer(int var) {
  if (var < 0 || var >= n_)
    refuse("var", "an index in [0, " + std::to_string(n_) + ")", std::to_string(var));
  p_.integer_vars.push_back(var);
}

Problem ProblemBuilder::build() const {
  Problem p = p_;
  p.A.resize(m_, n_);
  p.A.setFromTriplets(a_triplets_.begin(), a_triplets_.end());
  p.A.makeCompressed();
  p.b = Eigen::Map<const Eigen::VectorXd>(b_.data(), static_cast<Eigen::Index>(b_.size()));
  p.P.makeCompressed();
  return p;
}

}  // namespace fmpc::miqp
