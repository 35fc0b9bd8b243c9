/// @file enumerate_binaries.cpp
/// Enumeration of the binaries of a small mixed-binary problem (enumerate_binaries.hpp).

#include "fmpc/miqp/enumerate_binaries.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "fmpc/miqp/fix_variables.hpp"

namespace fmpc::miqp {
namespace {

using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

// The cone type of every row.
std::vector<ConeType> row_types(const Problem& p) {
  std::vector<ConeType> t;
  t.reserve(static_cast<std::size_t>(p.num_rows()));
  for (const Cone& c : p.cones) t.insert(t.end(), static_cast<std::size_t>(c.dim), c.type);
  return t;
}

// Tidies the rows of a fixed problem `f` for the convex solvers, without changing its feasible
// set (beyond rounding):
// - a row without variables is dropped after its constant is checked against its cone (a
//   linear row holds when b_i = 0, resp. b_i >= 0; a second-order block goes only when all of
//   its rows are empty and (b_t, b_u) lies in the cone);
// - two nonnegative rows a x <= b and -a x <= -b' (coefficients exactly opposite, b' equal to
//   b up to `tol`) become the equality a x = (b + b')/2. A big-M pair around a chord,
//   v - (g θ + h) <= M (1 - z) and (g θ + h) - v <= M (1 - z), is such a pair once z = 1; as
//   two inequalities it leaves the fixed problem without a strict interior, which an interior
//   point needs. The rounding of b - M can leave b' and b apart by about 1e-16.
// Returns false when a constant violates its cone (the assignment is infeasible). The result
// holds the zero rows (the merged pairs after them), then the nonnegative rows, then the
// second-order blocks, each in their original order.
bool tidy_fixed_rows(Problem& f, double tol) {
  const RowMatrix A = f.A;
  const int m = f.num_rows();
  auto nnz = [&](int i) { return A.outerIndexPtr()[i + 1] - A.outerIndexPtr()[i]; };
  std::vector<int> zero_rows, nonneg_rows;
  std::vector<std::pair<int, int>> soc_blocks;  // (first row, dim)
  int row = 0;
  for (const Cone& c : f.cones) {
    if (c.type == ConeType::second_order) {
      bool all_empty = true;
      for (int i = row; i < row + c.dim; ++i) all_empty = all_empty && nnz(i) == 0;
      if (all_empty && c.dim > 0) {
        const double t = f.b[row];
        const double u = c.dim > 1 ? f.b.segment(row + 1, c.dim - 1).norm() : 0.0;
        if (u > t + tol * (1.0 + std::abs(t))) return false;
      } else if (c.dim > 0) {
        soc_blocks.emplace_back(row, c.dim);
      }
    } else {
      for (int i = row; i < row + c.dim; ++i) {
        if (nnz(i) > 0) {
          (c.type == ConeType::zero ? zero_rows : nonneg_rows).push_back(i);
          continue;
        }
        const double b = f.b[i];
        const double bad = c.type == ConeType::zero ? std::abs(b) : -b;
        if (bad > tol * (1.0 + std::abs(b))) return false;
      }
    }
    row += c.dim;
  }
  // Opposite nonnegative pairs.
  auto opposite = [&](int i, int k) {
    if (nnz(i) != nnz(k) || std::abs(f.b[i] + f.b[k]) > tol * (1.0 + std::abs(f.b[i])))
      return false;
    RowMatrix::InnerIterator a(A, i), b(A, k);
    for (; a && b; ++a, ++b)
      if (a.col() != b.col() || a.value() != -b.value()) return false;
    return true;
  };
  std::vector<char> merged(static_cast<std::size_t>(m), 0);
  std::vector<std::pair<int, double>> equalities;  // (row of a, right-hand side)
  std::vector<int> inequalities;
  for (std::size_t u = 0; u < nonneg_rows.size(); ++u) {
    const int i = nonneg_rows[u];
    if (merged[static_cast<std::size_t>(i)]) continue;
    for (std::size_t v = u + 1; v < nonneg_rows.size(); ++v) {
      const int k = nonneg_rows[v];
      if (merged[static_cast<std::size_t>(k)] || !opposite(i, k)) continue;
      merged[static_cast<std::size_t>(i)] = merged[static_cast<std::size_t>(k)] = 1;
      equalities.emplace_back(i, 0.5 * (f.b[i] - f.b[k]));
      break;
    }
    if (!merged[static_cast<std::size_t>(i)]) inequalities.push_back(i);
  }
  // Reassemble: (source row, right-hand side) in the new order.
  std::vector<std::pair<int, double>> rows;
  for (int i : zero_rows) rows.emplace_back(i, f.b[i]);
  rows.insert(rows.end(), equalities.begin(), equalities.end());
  const int num_zero = static_cast<int>(rows.size());
  for (int i : inequalities) rows.emplace_back(i, f.b[i]);
  const int num_nonneg = static_cast<int>(inequalities.size());
  for (const auto& [first, dim] : soc_blocks)
    for (int i = first; i < first + dim; ++i) rows.emplace_back(i, f.b[i]);
  std::vector<Cone> cones;
  if (num_zero > 0) cones.push_back(Cone{ConeType::zero, num_zero});
  if (num_nonneg > 0) cones.push_back(Cone{ConeType::nonnegative, num_nonneg});
  for (const auto& [first, dim] : soc_blocks) cones.push_back(Cone{ConeType::second_order, dim});
  std::vector<Triplet> t;
  Eigen::VectorXd b(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    for (RowMatrix::InnerIterator it(A, rows[k].first); it; ++it)
      t.emplace_back(static_cast<int>(k), it.col(), it.value());
    b[static_cast<Eigen::Index>(k)] = rows[k].second;
  }
  f.A = SparseMatrix(static_cast<int>(rows.size()), f.num_vars());
  f.A.setFromTriplets(t.begin(), t.end());
  f.b = b;
  f.cones = cones;
  f.row_names.clear();  // rows are reordered; the fixed problem's rows are not reported
  return true;
}

}  // namespace

std::vector<int> BinaryEnumeration::choice_of(long code) const {
  std::vector<int> c(families.size(), 0);
  for (std::size_t f = 0; f < families.size(); ++f) {
    const int k = families[f].choices();
    c[f] = static_cast<int>(code % k);
    code /= k;
  }
  return c;
}

std::vector<BinaryFamily> binary_families(const Problem& p) {
  const int n = p.num_vars();
  std::vector<char> integer(static_cast<std::size_t>(n), 0);
  for (int j : p.integer_vars) {
    if (j < 0 || j >= n)
      throw std::invalid_argument("integer_vars: expected indices in [0, " + std::to_string(n) +
                                  "), got " + std::to_string(j));
    integer[static_cast<std::size_t>(j)] = 1;
  }
  const bool bounded = p.lb.size() == n;
  auto lower = [&](int j) { return bounded ? p.lb[j] : -std::numeric_limits<double>::infinity(); };
  auto upper = [&](int j) { return bounded ? p.ub[j] : std::numeric_limits<double>::infinity(); };
  const RowMatrix A = p.A;
  const std::vector<ConeType> types = row_types(p);
  std::vector<int> family_of(static_cast<std::size_t>(n), -1);
  std::vector<BinaryFamily> out;
  for (int i = 0; i < p.num_rows(); ++i) {
    if (types[static_cast<std::size_t>(i)] != ConeType::zero || p.b[i] != 1.0) continue;
    BinaryFamily fam;
    bool one_hot = A.outerIndexPtr()[i + 1] > A.outerIndexPtr()[i];
    for (RowMatrix::InnerIterator it(A, i); it && one_hot; ++it) {
      const int j = it.col();
      one_hot = it.value() == 1.0 && integer[static_cast<std::size_t>(j)] && lower(j) >= 0.0;
      fam.vars.push_back(j);
    }
    if (!one_hot) continue;
    for (int j : fam.vars) {
      if (family_of[static_cast<std::size_t>(j)] >= 0)
        throw std::invalid_argument("integer variable " + std::to_string(j) +
                                    ": expected in at most one row sum = 1, got two (rows " +
                                    std::to_string(family_of[static_cast<std::size_t>(j)]) +
                                    " and " + std::to_string(i) + ")");
      family_of[static_cast<std::size_t>(j)] = i;
    }
    out.push_back(std::move(fam));
  }
  for (int j = 0; j < n; ++j) {
    if (!integer[static_cast<std::size_t>(j)] || family_of[static_cast<std::size_t>(j)] >= 0)
      continue;
    if (!(lower(j) >= 0.0 && upper(j) <= 1.0))
      throw std::invalid_argument("integer variable " + std::to_string(j) +
                                  ": expected a binary (bounds within [0, 1] or a member of a "
                                  "row sum = 1), got bounds [" +
                                  std::to_string(lower(j)) + ", " + std::to_string(upper(j)) + "]");
    out.push_back(BinaryFamily{{j}, false});
  }
  return out;
}

BinaryEnumeration enumerate_binaries(const Problem& p, const ConvexSolver& solver,
                                     const BinaryEnumerationSettings& settings) {
  p.validate();
  if (p.integer_vars.empty())
    throw std::invalid_argument("integer_vars: expected at least one binary, got none");
  BinaryEnumeration e;
  e.families = binary_families(p);
  e.assignments = 1;
  for (const BinaryFamily& f : e.families) {
    e.assignments *= f.choices();
    if (e.assignments > settings.max_assignments)
      throw std::invalid_argument(
          "binaries: expected at most " + std::to_string(settings.max_assignments) +
          " assignments, got more (" + std::to_string(e.families.size()) + " families)");
  }
  std::vector<int> vars;
  for (const BinaryFamily& f : e.families) vars.insert(vars.end(), f.vars.begin(), f.vars.end());
  Eigen::VectorXd values(static_cast<Eigen::Index>(vars.size()));
  e.statuses.assign(static_cast<std::size_t>(e.assignments), Status::numerical_error);
  e.objectives.assign(static_cast<std::size_t>(e.assignments),
                      std::numeric_limits<double>::quiet_NaN());
  for (long code = 0; code < e.assignments; ++code) {
    const std::vector<int> choice = e.choice_of(code);
    if (settings.keep && !settings.keep(choice)) {
      ++e.skipped;
      continue;
    }
    Eigen::Index k = 0;
    for (std::size_t f = 0; f < e.families.size(); ++f) {
      const BinaryFamily& fam = e.families[f];
      for (std::size_t m = 0; m < fam.vars.size(); ++m)
        values[k++] = fam.one_hot ? (static_cast<int>(m) == choice[f] ? 1.0 : 0.0) : choice[f];
    }
    FixedVariables fixed = fix_variables(p, vars, values);
    fixed.problem.integer_vars.clear();
    fixed.problem.sos1_groups.clear();
    Status& status = e.statuses[static_cast<std::size_t>(code)];
    if (!tidy_fixed_rows(fixed.problem, settings.constant_row_tol)) {
      status = Status::primal_infeasible;
      ++e.infeasible;
      continue;
    }
    const Result r = solver(fixed.problem);
    status = r.status;
    if (r.status == Status::primal_infeasible) {
      ++e.infeasible;
    } else if (r.status != Status::solved) {
      ++e.failed;
    } else {
      ++e.solved;
      const Eigen::VectorXd x = fixed.full_x(r.x);
      const double obj = p.objective(x);
      e.objectives[static_cast<std::size_t>(code)] = obj;
      if (obj < e.objective) {
        e.objective = obj;
        e.x = x;
        e.choice = choice;
      }
    }
  }
  return e;
}

}  // namespace fmpc::miqp
