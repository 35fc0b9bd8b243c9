/// @file test_problems.cpp
/// Seeded problem generators (see test_problems.hpp). The planted-KKT construction follows the
/// random feasible conic instances of O'Donoghue et al., "Conic optimization via operator
/// splitting and homogeneous self-dual embedding" (JOTA 2016, section 7) and SCS's
/// gen_random_cone_prob: choose the optimum first, then the data that makes it optimal.

#include "fmpc/miqp/test_problems.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace fmpc::miqp::test_problems {
namespace {

using Rng = std::mt19937_64;
constexpr double kInf = std::numeric_limits<double>::infinity();

double uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
double normal(Rng& rng) { return std::normal_distribution<double>(0.0, 1.0)(rng); }
bool coin(Rng& rng, double p) { return std::bernoulli_distribution(p)(rng); }

Eigen::VectorXd normal_vector(Rng& rng, int n) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = normal(rng);
  return v;
}

void check_spec(bool ok, const std::string& field, const std::string& expected, int got) {
  if (!ok)
    throw std::invalid_argument(field + ": expected " + expected + ", got " + std::to_string(got));
}

/// rows x cols with N(0, 1) entries present with probability `density`; every row gets at least
/// one entry so that no constraint is empty.
SparseMatrix random_sparse(Rng& rng, int rows, int cols, double density) {
  std::vector<Triplet> t;
  for (int i = 0; i < rows; ++i) {
    bool any = false;
    for (int j = 0; j < cols; ++j) {
      if (coin(rng, density)) {
        t.emplace_back(i, j, normal(rng));
        any = true;
      }
    }
    if (!any && cols > 0)
      t.emplace_back(i, std::uniform_int_distribution<int>(0, cols - 1)(rng), normal(rng));
  }
  SparseMatrix M(rows, cols);
  M.setFromTriplets(t.begin(), t.end());
  return M;
}

/// MᵀM + shift·I, symmetrized so that P equals Pᵀ bit for bit.
SparseMatrix gram(const SparseMatrix& M, int n, double shift) {
  SparseMatrix P = (M.transpose() * M).pruned();
  if (shift != 0.0) {
    SparseMatrix I(n, n);
    I.setIdentity();
    P += shift * I;
  }
  SparseMatrix Pt = P.transpose();
  SparseMatrix S = 0.5 * (P + Pt);
  S.makeCompressed();
  return S;
}

SparseMatrix zeros(int n) {
  SparseMatrix Z(n, n);
  Z.makeCompressed();
  return Z;
}

/// Stacks row blocks vertically.
SparseMatrix vstack(const std::vector<SparseMatrix>& blocks, int cols) {
  std::vector<Triplet> t;
  int row = 0;
  for (const SparseMatrix& B : blocks) {
    for (int k = 0; k < B.outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(B, k); it; ++it)
        t.emplace_back(row + it.row(), it.col(), it.value());
    row += static_cast<int>(B.rows());
  }
  SparseMatrix A(row, cols);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

/// Plants (x*, y*, z*, s*) on a problem whose P, A, cones (zero rows then nonnegative rows)
/// are set, then completes b, q and the bounds. Active constraints (equalities, active rows,
/// active bounds) are kept at most n so that generic data satisfies LICQ.
void plant_qp(Problem& p, int m_eq, int m_in, bool bounds, bool x_unique, Rng& rng,
              PlantedSolution* solution) {
  const int n = static_cast<int>(p.P.cols());  // q is not set yet
  Eigen::VectorXd x = normal_vector(rng, n);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(m_eq + m_in);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(m_eq + m_in);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
  int budget = n - m_eq;
  for (int i = 0; i < m_eq; ++i) z[i] = normal(rng);
  for (int i = m_eq; i < m_eq + m_in; ++i) {
    if (budget > 0 && coin(rng, 0.5)) {
      z[i] = uniform(rng, 0.1, 1.0);
      --budget;
    } else {
      s[i] = uniform(rng, 0.1, 1.0);
    }
  }
  if (bounds) {
    p.lb = Eigen::VectorXd::Constant(n, -kInf);
    p.ub = Eigen::VectorXd::Constant(n, kInf);
    for (int j = 0; j < n; ++j) {
      const double u = uniform(rng, 0.0, 1.0);
      if (u < 0.3) continue;        // free
      if (u < 0.5 && budget > 0) {  // active lower bound
        p.lb[j] = x[j];
        if (coin(rng, 0.5)) p.ub[j] = x[j] + uniform(rng, 0.5, 2.0);
        y[j] = -uniform(rng, 0.1, 1.0);
        --budget;
      } else if (u < 0.7 && budget > 0) {  // active upper bound
        p.ub[j] = x[j];
        if (coin(rng, 0.5)) p.lb[j] = x[j] - uniform(rng, 0.5, 2.0);
        y[j] = uniform(rng, 0.1, 1.0);
        --budget;
      } else {  // inactive box
        p.lb[j] = x[j] - uniform(rng, 0.1, 1.0);
        p.ub[j] = x[j] + uniform(rng, 0.1, 1.0);
      }
    }
  }
  p.b = p.A * x + s;
  p.q = -(p.P * x + p.A.transpose() * z + y);
  p.r = uniform(rng, -1.0, 1.0);
  if (solution != nullptr) {
    solution->x = x;
    solution->y = y;
    solution->z = z;
    solution->s = s;
    solution->objective = p.objective(x);
    solution->x_unique = x_unique;
    solution->x_interior.resize(0);
  }
}

Problem qp_skeleton(const QpSpec& spec, Rng& rng, SparseMatrix P) {
  check_spec(spec.n >= 1, "QpSpec.n", "at least 1", spec.n);
  check_spec(spec.m_eq >= 0 && spec.m_eq < spec.n, "QpSpec.m_eq", "0 <= m_eq < n", spec.m_eq);
  check_spec(spec.m_in >= 0, "QpSpec.m_in", "at least 0", spec.m_in);
  if (!(spec.density > 0.0 && spec.density <= 1.0))
    throw std::invalid_argument("QpSpec.density: expected a value in (0, 1], got " +
                                std::to_string(spec.density));
  Problem p;
  p.P = std::move(P);
  p.A = random_sparse(rng, spec.m_eq + spec.m_in, spec.n, spec.density);
  if (spec.m_eq > 0) p.cones.push_back({ConeType::zero, spec.m_eq});
  if (spec.m_in > 0) p.cones.push_back({ConeType::nonnegative, spec.m_in});
  return p;
}

}  // namespace

Problem random_strictly_convex_qp(const QpSpec& spec, std::uint64_t seed,
                                  PlantedSolution* solution) {
  Rng rng(seed);
  check_spec(spec.n >= 1, "QpSpec.n", "at least 1", spec.n);
  SparseMatrix P = gram(random_sparse(rng, spec.n, spec.n, spec.density), spec.n, 0.1);
  Problem p = qp_skeleton(spec, rng, std::move(P));
  plant_qp(p, spec.m_eq, spec.m_in, spec.bounds, true, rng, solution);
  p.name = "random_strictly_convex_qp_" + std::to_string(seed);
  return p;
}

Problem random_rank_deficient_qp(const QpSpec& spec, int rank, std::uint64_t seed,
                                 PlantedSolution* solution) {
  check_spec(rank >= 1 && rank < spec.n, "rank", "1 <= rank < n", rank);
  Rng rng(seed);
  SparseMatrix P = gram(random_sparse(rng, rank, spec.n, spec.density), spec.n, 0.0);
  Problem p = qp_skeleton(spec, rng, std::move(P));
  plant_qp(p, spec.m_eq, spec.m_in, spec.bounds, false, rng, solution);
  p.name = "random_rank_deficient_qp_" + std::to_string(seed);
  return p;
}

Problem random_lp(const QpSpec& spec, std::uint64_t seed, PlantedSolution* solution) {
  Rng rng(seed);
  check_spec(spec.n >= 1, "QpSpec.n", "at least 1", spec.n);
  Problem p = qp_skeleton(spec, rng, zeros(spec.n));
  plant_qp(p, spec.m_eq, spec.m_in, spec.bounds, false, rng, solution);
  p.name = "random_lp_" + std::to_string(seed);
  return p;
}

Problem random_socp(const SocpSpec& spec, std::uint64_t seed, PlantedSolution* solution) {
  const int n = spec.n;
  check_spec(n >= 1, "SocpSpec.n", "at least 1", n);
  check_spec(spec.m_eq >= 0 && spec.m_eq < n, "SocpSpec.m_eq", "0 <= m_eq < n", spec.m_eq);
  check_spec(spec.m_in >= 0, "SocpSpec.m_in", "at least 0", spec.m_in);
  for (std::size_t k = 0; k < spec.soc_dims.size(); ++k)
    check_spec(spec.soc_dims[k] >= 2, "SocpSpec.soc_dims[" + std::to_string(k) + "]", "at least 2",
               spec.soc_dims[k]);
  Rng rng(seed);
  Problem p;
  p.P = spec.strictly_convex ? gram(random_sparse(rng, n, n, spec.density), n, 0.1) : zeros(n);

  int m = spec.m_eq + spec.m_in;
  for (int d : spec.soc_dims) m += d;
  p.A = random_sparse(rng, m, n, spec.density);
  if (spec.m_eq > 0) p.cones.push_back({ConeType::zero, spec.m_eq});
  if (spec.m_in > 0) p.cones.push_back({ConeType::nonnegative, spec.m_in});
  for (int d : spec.soc_dims) p.cones.push_back({ConeType::second_order, d});

  const Eigen::VectorXd x = normal_vector(rng, n);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(m);
  // Rows of R δ = rhs: a direction δ that keeps the equalities and moves every active
  // constraint into its interior (first order), giving the strictly feasible x* + εδ.
  std::vector<Eigen::VectorXd> r_rows;
  std::vector<double> r_rhs;
  const Eigen::MatrixXd Ad = Eigen::MatrixXd(p.A);
  int budget = n - spec.m_eq;
  for (int i = 0; i < spec.m_eq; ++i) {
    z[i] = normal(rng);
    r_rows.push_back(Ad.row(i).transpose());
    r_rhs.push_back(0.0);
  }
  for (int i = spec.m_eq; i < spec.m_eq + spec.m_in; ++i) {
    if (budget > 0 && coin(rng, 0.5)) {
      z[i] = uniform(rng, 0.1, 1.0);
      r_rows.push_back(Ad.row(i).transpose());  // s_i = -a_iᵀδ ε grows: a_iᵀδ = -1
      r_rhs.push_back(-1.0);
      --budget;
    } else {
      s[i] = uniform(rng, 0.1, 1.0);
    }
  }
  int row = spec.m_eq + spec.m_in;
  for (int d : spec.soc_dims) {
    Eigen::VectorXd v = normal_vector(rng, d - 1);
    if (budget > 0 && coin(rng, 0.75)) {
      // Boundary pair: s = α(1, v), z = β(1, -v) with ‖v‖ = 1, so sᵀz = αβ(1 - ‖v‖²) = 0.
      v.normalize();
      const double alpha = uniform(rng, 0.5, 2.0);
      const double beta = uniform(rng, 0.5, 2.0);
      s[row] = alpha;
      s.segment(row + 1, d - 1) = alpha * v;
      z[row] = beta;
      z.segment(row + 1, d - 1) = -beta * v;
      // ‖u‖ - t has gradient g = (-1, v) in s; s moves by -A_k δ: require gᵀA_k δ = 1.
      Eigen::VectorXd g(d);
      g[0] = -1.0;
      g.tail(d - 1) = v;
      r_rows.push_back(Ad.middleRows(row, d).transpose() * g);
      r_rhs.push_back(1.0);
      --budget;
    } else {
      // Interior slack, zero dual.
      s.segment(row + 1, d - 1) = v;
      s[row] = v.norm() + uniform(rng, 0.5, 1.5);
    }
    row += d;
  }
  p.b = p.A * x + s;
  p.q = -(p.P * x + p.A.transpose() * z);
  p.r = uniform(rng, -1.0, 1.0);
  p.name = "random_socp_" + std::to_string(seed);

  if (solution != nullptr) {
    solution->x = x;
    solution->y = Eigen::VectorXd::Zero(n);
    solution->z = z;
    solution->s = s;
    solution->objective = p.objective(x);
    solution->x_unique = spec.strictly_convex;
    Eigen::MatrixXd R(static_cast<Eigen::Index>(r_rows.size()), n);
    Eigen::VectorXd rhs(R.rows());
    for (Eigen::Index i = 0; i < R.rows(); ++i) {
      R.row(i) = r_rows[i].transpose();
      rhs[i] = r_rhs[i];
    }
    const Eigen::VectorXd delta =
        R.rows() > 0 ? Eigen::VectorXd(R.completeOrthogonalDecomposition().solve(rhs))
                     : Eigen::VectorXd::Zero(n);
    // Shrink ε until every inequality and cone row is strictly inside (margin 1e-6).
    solution->x_interior.resize(0);
    for (double eps = 1.0; eps > 1e-8; eps *= 0.5) {
      const Eigen::VectorXd x0 = x + eps * delta;
      const Eigen::VectorXd s0 = p.b - p.A * x0;
      bool inside = true;
      for (int i = spec.m_eq; i < spec.m_eq + spec.m_in; ++i) inside &= s0[i] > 1e-6;
      int r0 = spec.m_eq + spec.m_in;
      for (int d : spec.soc_dims) {
        inside &= s0[r0] - s0.segment(r0 + 1, d - 1).norm() > 1e-6;
        r0 += d;
      }
      if (inside) {
        solution->x_interior = x0;
        break;
      }
    }
  }
  return p;
}

Problem primal_infeasible_qp(int n, int m_in, std::uint64_t seed, Eigen::VectorXd* certificate) {
  check_spec(n >= 1, "n", "at least 1", n);
  check_spec(m_in >= 0, "m_in", "at least 0", m_in);
  Rng rng(seed);
  Problem p;
  p.P = gram(random_sparse(rng, n, n, 0.5), n, 0.1);
  p.q = normal_vector(rng, n);
  const Eigen::VectorXd x0 = normal_vector(rng, n);
  const SparseMatrix feasible = random_sparse(rng, m_in, n, 0.5);
  const SparseMatrix a = random_sparse(rng, 1, n, 0.7);
  const SparseMatrix minus_a = -a;
  p.A = vstack({feasible, a, minus_a}, n);
  p.b.resize(m_in + 2);
  p.b.head(m_in) = feasible * x0;
  for (int i = 0; i < m_in; ++i) p.b[i] += uniform(rng, 0.1, 1.0);
  const double beta = (a * x0)[0];
  p.b[m_in] = beta;             // aᵀx ≤ β
  p.b[m_in + 1] = -beta - 1.0;  // aᵀx ≥ β + 1
  p.cones.push_back({ConeType::nonnegative, m_in + 2});
  p.name = "primal_infeasible_qp_" + std::to_string(seed);
  if (certificate != nullptr) {
    *certificate = Eigen::VectorXd::Zero(m_in + 2);
    (*certificate)[m_in] = 1.0;
    (*certificate)[m_in + 1] = 1.0;
  }
  return p;
}

Problem dual_infeasible_qp(int n, int m_in, bool linear, std::uint64_t seed,
                           Eigen::VectorXd* direction) {
  check_spec(n >= 2, "n", "at least 2", n);
  check_spec(m_in >= 0, "m_in", "at least 0", m_in);
  Rng rng(seed);
  const Eigen::VectorXd d = normal_vector(rng, n).normalized();
  Problem p;
  if (linear) {
    p.P = zeros(n);
  } else {
    // P = MᵀM with the rows of M orthogonal to d, so Pd = 0 (to rounding).
    Eigen::MatrixXd M = Eigen::MatrixXd(random_sparse(rng, n, n, 0.7));
    M -= (M * d) * d.transpose();
    const Eigen::MatrixXd G = M.transpose() * M;
    const Eigen::MatrixXd S = 0.5 * (G + G.transpose());
    p.P = S.sparseView();
  }
  Eigen::VectorXd q = normal_vector(rng, n);
  q -= (q.dot(d) + 1.0) * d;  // qᵀd = -1
  p.q = q;
  SparseMatrix A = random_sparse(rng, m_in, n, 0.5);
  // Flip the rows with a_iᵀd > 0, so that Ad ≤ 0: x0 + τd stays feasible for all τ ≥ 0.
  const Eigen::VectorXd ad = A * d;
  Eigen::VectorXd flip = Eigen::VectorXd::Ones(m_in);
  for (int i = 0; i < m_in; ++i)
    if (ad[i] > 0.0) flip[i] = -1.0;
  p.A = flip.asDiagonal() * A;
  p.A.makeCompressed();
  const Eigen::VectorXd x0 = normal_vector(rng, n);
  p.b = p.A * x0;
  for (int i = 0; i < m_in; ++i) p.b[i] += uniform(rng, 0.1, 1.0);
  if (m_in > 0) p.cones.push_back({ConeType::nonnegative, m_in});
  p.name =
      std::string(linear ? "dual_infeasible_lp_" : "dual_infeasible_qp_") + std::to_string(seed);
  if (direction != nullptr) *direction = d;
  return p;
}

ClosedForm box_projection(int n, bool as_rows, std::uint64_t seed) {
  check_spec(n >= 1, "n", "at least 1", n);
  Rng rng(seed);
  Eigen::VectorXd w(n), c(n), lb(n), ub(n);
  for (int j = 0; j < n; ++j) {
    w[j] = uniform(rng, 0.5, 2.0);
    lb[j] = coin(rng, 0.2) ? -kInf : uniform(rng, -2.0, -0.2);
    ub[j] = coin(rng, 0.2) ? kInf : uniform(rng, 0.2, 2.0);
    // Keep c at least 0.1 from each bound: no weakly active bound (strict complementarity
    // with a multiplier ≥ 0.05), so the tests' accuracy is not set by the solvers' μ.
    do {
      c[j] = uniform(rng, -3.0, 3.0);
    } while (std::abs(c[j] - lb[j]) < 0.1 || std::abs(c[j] - ub[j]) < 0.1);
  }
  ClosedForm out;
  Problem& p = out.problem;
  p.P = SparseMatrix(w.asDiagonal());
  p.P.makeCompressed();
  p.q = -w.cwiseProduct(c);
  p.r = 0.5 * c.dot(w.cwiseProduct(c));
  if (as_rows) {
    std::vector<Triplet> t;
    std::vector<double> b;
    for (int j = 0; j < n; ++j) {
      if (std::isfinite(ub[j])) {
        t.emplace_back(static_cast<int>(b.size()), j, 1.0);
        b.push_back(ub[j]);
      }
      if (std::isfinite(lb[j])) {
        t.emplace_back(static_cast<int>(b.size()), j, -1.0);
        b.push_back(-lb[j]);
      }
    }
    p.A = SparseMatrix(static_cast<int>(b.size()), n);
    p.A.setFromTriplets(t.begin(), t.end());
    p.b = Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(b.size()));
    if (!b.empty()) p.cones.push_back({ConeType::nonnegative, static_cast<int>(b.size())});
  } else {
    p.A = SparseMatrix(0, n);
    p.b.resize(0);
    p.lb = lb;
    p.ub = ub;
  }
  p.A.makeCompressed();
  p.name = "box_projection_" + std::to_string(seed);
  out.x = c.cwiseMax(lb).cwiseMin(ub);
  out.objective = 0.5 * (out.x - c).dot(w.cwiseProduct(out.x - c));
  return out;
}

ClosedForm ball_projection(int n, bool outside, std::uint64_t seed) {
  check_spec(n >= 1, "n", "at least 1", n);
  Rng rng(seed);
  const Eigen::VectorXd x0 = normal_vector(rng, n);
  const double radius = uniform(rng, 0.5, 2.0);
  const Eigen::VectorXd v = normal_vector(rng, n).normalized();
  const double rho = outside ? radius * uniform(rng, 1.5, 3.0) : radius * uniform(rng, 0.0, 0.7);
  const Eigen::VectorXd c = x0 + rho * v;
  ClosedForm out;
  Problem& p = out.problem;
  SparseMatrix I(n, n);
  I.setIdentity();
  p.P = I;
  p.q = -c;
  p.r = 0.5 * c.squaredNorm();
  // (t, u) = b - Ax = (R, x - x0): A = [0; -I], b = [R; -x0].
  std::vector<Triplet> t;
  for (int j = 0; j < n; ++j) t.emplace_back(j + 1, j, -1.0);
  p.A = SparseMatrix(n + 1, n);
  p.A.setFromTriplets(t.begin(), t.end());
  p.A.makeCompressed();
  p.b.resize(n + 1);
  p.b[0] = radius;
  p.b.tail(n) = -x0;
  p.cones.push_back({ConeType::second_order, n + 1});
  p.name = "ball_projection_" + std::to_string(seed);
  out.x = outside ? Eigen::VectorXd(x0 + radius * v) : c;
  out.objective = 0.5 * (out.x - c).squaredNorm();
  return out;
}

DenseInequalityQp realtime_qp(int n, int m, int active, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.1, 1.0);
  auto gauss = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) M(i, j) = N(rng);
    return M;
  };
  DenseInequalityQp p;
  const Eigen::MatrixXd M = gauss(n, n);
  p.H = M.transpose() * M / n + 0.5 * Eigen::MatrixXd::Identity(n, n);
  p.G = gauss(m, n);
  p.x = gauss(n, 1);
  p.h = p.G * p.x;
  Eigen::VectorXd z = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < m; ++i) {
    if (i < active) {
      z[i] = U(rng);
    } else {
      p.h[i] += U(rng);
    }
  }
  p.g = -(p.H * p.x + p.G.transpose() * z);
  return p;
}

}  // namespace fmpc::miqp::test_problems
