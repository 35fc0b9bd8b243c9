// Input validation of ActiveSetQp and the Problem adapter solve_active_set (conic sign
// conventions of result.hpp, bounds, closed-form reference).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "fmpc/miqp/active_set.hpp"

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::MatrixXd gaussian(std::mt19937& rng, int r, int c) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd M(r, c);
  for (int j = 0; j < c; ++j)
    for (int i = 0; i < r; ++i) M(i, j) = N(rng);
  return M;
}

// Expects setup to throw std::invalid_argument whose message contains every fragment.
template <typename F>
void expect_refused(F&& f, const std::string& field, const std::string& got) {
  try {
    f();
    ADD_FAILURE() << "no exception for " << field;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("expected"), std::string::npos) << msg;
    EXPECT_NE(msg.find(field), std::string::npos) << msg;
    EXPECT_NE(msg.find(got), std::string::npos) << msg;
  }
}

struct Data {
  Eigen::MatrixXd H, A_eq, A_in;
  Eigen::VectorXd g, b_eq, b_in;
};

Data valid_data() {
  Data d;
  d.H = Eigen::MatrixXd::Identity(3, 3);
  d.g = Eigen::VectorXd::Ones(3);
  d.A_eq = Eigen::MatrixXd::Ones(1, 3);
  d.b_eq = Eigen::VectorXd::Zero(1);
  d.A_in = Eigen::MatrixXd::Identity(3, 3);
  d.b_in = Eigen::VectorXd::Ones(3);
  return d;
}

void setup(ActiveSetQp& qp, const Data& d, const ActiveSetSettings& s = {}) {
  qp.setup(d.H, d.g, d.A_eq, d.b_eq, d.A_in, d.b_in, s);
}

TEST(ActiveSetInput, ValidDataIsAccepted) {
  ActiveSetQp qp;
  EXPECT_NO_THROW(setup(qp, valid_data()));
  EXPECT_EQ(qp.solve().status, Status::solved);
}

TEST(ActiveSetInput, WrongSizesAreRefused) {
  ActiveSetQp qp;
  Data d = valid_data();
  d.H = Eigen::MatrixXd::Identity(3, 4);
  expect_refused([&] { setup(qp, d); }, "H", "3x4");
  d = valid_data();
  d.g = Eigen::VectorXd::Ones(2);
  expect_refused([&] { setup(qp, d); }, "g", "got 2");
  d = valid_data();
  d.A_in = Eigen::MatrixXd::Identity(2, 3);
  expect_refused([&] { setup(qp, d); }, "A_in", "2x3");
  d = valid_data();
  d.A_eq = Eigen::MatrixXd::Ones(1, 2);
  expect_refused([&] { setup(qp, d); }, "A_eq", "1x2");
}

TEST(ActiveSetInput, NonFiniteDataIsRefused) {
  ActiveSetQp qp;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Data d = valid_data();
  d.H(1, 1) = nan;
  expect_refused([&] { setup(qp, d); }, "H", "nan");
  d = valid_data();
  d.b_in[2] = kInf;
  expect_refused([&] { setup(qp, d); }, "b_in", "inf");
  d = valid_data();
  d.A_eq(0, 1) = nan;
  expect_refused([&] { setup(qp, d); }, "A_eq", "nan");
  d = valid_data();
  d.g[0] = -kInf;
  expect_refused([&] { setup(qp, d); }, "g", "inf");
}

TEST(ActiveSetInput, AsymmetricOrIndefiniteHessianIsRefused) {
  ActiveSetQp qp;
  Data d = valid_data();
  d.H(0, 2) = 0.5;
  expect_refused([&] { setup(qp, d); }, "symmetric H", "H(2,0)");
  d = valid_data();
  d.H(2, 2) = -1.0;
  expect_refused([&] { setup(qp, d); }, "H positive definite", "Cholesky");
  d = valid_data();
  d.H(2, 2) = 0.0;  // semidefinite: not strictly convex
  expect_refused([&] { setup(qp, d); }, "H positive definite", "Cholesky");
}

TEST(ActiveSetInput, BadUpdatesAndWarmIndicesAreRefused) {
  ActiveSetQp qp;
  setup(qp, valid_data());
  expect_refused([&] { qp.update_g(Eigen::VectorXd::Ones(4)); }, "g", "got 4");
  expect_refused([&] { qp.update_b_in(Eigen::VectorXd::Ones(2)); }, "b_in", "got 2");
  expect_refused([&] { qp.update_b_eq(Eigen::VectorXd::Ones(3)); }, "b_eq", "got 3");
  expect_refused([&] { qp.update_H(-Eigen::MatrixXd::Identity(3, 3)); }, "H positive definite",
                 "Cholesky");
  const std::vector<int> warm = {0, 3};
  expect_refused([&] { qp.solve(std::span<const int>(warm)); }, "warm inequality", "got 3");
  // A refused update leaves the solver usable.
  EXPECT_EQ(qp.solve().status, Status::solved);
}

TEST(ActiveSetInput, BadSettingsAreRefused) {
  ActiveSetQp qp;
  ActiveSetSettings s;
  s.feasibility_tol = 0.0;
  expect_refused([&] { setup(qp, valid_data(), s); }, "feasibility_tol", "got 0");
  s = {};
  s.max_iterations = -2;
  expect_refused([&] { setup(qp, valid_data(), s); }, "max_iterations", "got -2");
}

// Adapter: random problems in conic form with zero and nonnegative rows and bounds.
Problem random_problem(std::mt19937& rng, int n, int m_eq, int m_in, bool bounds) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  DenseProblem d;
  const Eigen::MatrixXd M = gaussian(rng, n, n);
  d.P = M.transpose() * M / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
  d.q = 3.0 * gaussian(rng, n, 1);
  d.r = 1.5;
  d.A = gaussian(rng, m_eq + m_in, n);
  const Eigen::VectorXd x0 = 0.2 * gaussian(rng, n, 1);
  d.b = d.A * x0;
  for (int i = m_eq; i < m_eq + m_in; ++i) d.b[i] += U(rng);
  if (m_eq) d.cones.push_back({ConeType::zero, m_eq});
  if (m_in) d.cones.push_back({ConeType::nonnegative, m_in});
  if (bounds) {
    d.lb = Eigen::VectorXd::Constant(n, -kInf);
    d.ub = Eigen::VectorXd::Constant(n, kInf);
    for (int i = 0; i < n; ++i) {
      if (i % 3 != 2) d.lb[i] = x0[i] - 0.3 * U(rng);
      if (i % 3 != 1) d.ub[i] = x0[i] + 0.3 * U(rng);
    }
  }
  return d.to_sparse();
}

TEST(ActiveSetAdapter, ResultFollowsConicSignConventions) {
  std::mt19937 rng(77);
  int active_bounds = 0;
  for (int rep = 0; rep < 30; ++rep) {
    const int n = 3 + rep % 10;
    const Problem p = random_problem(rng, n, rep % 3, n, rep % 2 == 0);
    const Result r = solve_active_set(p);
    ASSERT_EQ(r.status, Status::solved);
    const Eigen::MatrixXd P(p.P), A(p.A);
    const Eigen::VectorXd st = P * r.x + p.q + A.transpose() * r.z + r.y;
    EXPECT_LE(st.cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LE((r.s - (p.b - A * r.x)).cwiseAbs().maxCoeff(), 1e-12);
    int row = 0;
    for (const Cone& c : p.cones) {
      for (int i = 0; i < c.dim; ++i, ++row) {
        if (c.type == ConeType::zero) {
          EXPECT_LE(std::abs(r.s[row]), 1e-9);
        } else {
          EXPECT_GE(r.s[row], -1e-9);
          EXPECT_GE(r.z[row], 0.0);
          EXPECT_LE(std::abs(r.s[row] * r.z[row]), 1e-9);
        }
      }
    }
    if (p.lb.size()) {
      for (int i = 0; i < n; ++i) {
        EXPECT_GE(r.x[i], p.lb[i] - 1e-9);
        EXPECT_LE(r.x[i], p.ub[i] + 1e-9);
        if (r.y[i] > 0) {
          EXPECT_NEAR(r.x[i], p.ub[i], 1e-9);  // upper bound active
        }
        if (r.y[i] < 0) {
          EXPECT_NEAR(r.x[i], p.lb[i], 1e-9);  // lower bound active
        }
        active_bounds += r.y[i] != 0.0;
      }
    }
    EXPECT_NEAR(r.info.objective, 0.5 * r.x.dot(P * r.x) + p.q.dot(r.x) + p.r, 1e-9);
    EXPECT_NEAR(r.info.objective, r.info.dual_objective, 1e-8 * (1 + std::abs(r.info.objective)));
    EXPECT_LE(r.info.primal_residual, 1e-9);
    EXPECT_LE(r.info.dual_residual, 1e-9);
  }
  EXPECT_GT(active_bounds, 10);
}

TEST(ActiveSetAdapter, BoxProjectionMatchesClosedForm) {
  // minimize ½ Σ w_i (x_i - c_i)² s.t. lb ≤ x ≤ ub: x = clamp(c, lb, ub).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-2.0, 2.0), W(0.5, 3.0);
  const int n = 12;
  DenseProblem d;
  Eigen::VectorXd w(n), c(n);
  for (int i = 0; i < n; ++i) {
    w[i] = W(rng);
    c[i] = U(rng);
  }
  d.P = w.asDiagonal();
  d.q = -w.cwiseProduct(c);
  d.A.resize(0, n);
  d.b.resize(0);
  d.lb = Eigen::VectorXd::Constant(n, -1.0);
  d.ub = Eigen::VectorXd::Constant(n, 1.0);
  const Result r = solve_active_set(d.to_sparse());
  ASSERT_EQ(r.status, Status::solved);
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(r.x[i], std::clamp(c[i], -1.0, 1.0), 1e-12);
    EXPECT_NEAR(r.y[i], -w[i] * (r.x[i] - c[i]), 1e-12);  // w(x - c) + y = 0
  }
}

TEST(ActiveSetAdapter, SecondOrderConeAndSingularPAreRefused) {
  std::mt19937 rng(6);
  Problem p = random_problem(rng, 4, 0, 3, false);
  p.cones = {{ConeType::second_order, 3}};
  expect_refused([&] { solve_active_set(p); }, "zero and nonnegative", "second_order");
  Problem q = random_problem(rng, 4, 0, 3, false);
  q.P = SparseMatrix(4, 4);  // P = 0: an LP, not strictly convex
  expect_refused([&] { solve_active_set(q); }, "P positive definite", "Cholesky");
}

TEST(ActiveSetAdapter, InfeasibleProblemIsReported) {
  DenseProblem d;
  d.P = Eigen::MatrixXd::Identity(2, 2);
  d.q = Eigen::VectorXd::Zero(2);
  d.A.resize(2, 2);
  d.A << 1, 1, -1, -1;
  d.b = Eigen::Vector2d(-1.0, -1.0);  // x1 + x2 ≤ -1 and x1 + x2 ≥ 1
  d.cones = {{ConeType::nonnegative, 2}};
  const Problem p = d.to_sparse();
  const Result r = solve_active_set(p);
  EXPECT_EQ(r.status, Status::primal_infeasible);
  // Certificate (result.hpp): Aᵀz + y = 0, z ≥ 0, bᵀz < 0.
  EXPECT_LE((d.A.transpose() * r.z + r.y).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GE(r.z.minCoeff(), 0.0);
  EXPECT_LT(d.b.dot(r.z), -1e-6);
}

TEST(ActiveSetAdapter, InfeasibleRowAgainstBoundsGivesCertificate) {
  // x1 + x2 ≥ 3 with x ≤ 1 componentwise and x ≥ -1.
  DenseProblem d;
  d.P = Eigen::MatrixXd::Identity(2, 2);
  d.q = Eigen::VectorXd::Zero(2);
  d.A = Eigen::RowVector2d(-1.0, -1.0);
  d.b = Eigen::VectorXd::Constant(1, -3.0);
  d.cones = {{ConeType::nonnegative, 1}};
  d.lb = Eigen::Vector2d(-1.0, -1.0);
  d.ub = Eigen::Vector2d(1.0, 1.0);
  const Result r = solve_active_set(d.to_sparse());
  ASSERT_EQ(r.status, Status::primal_infeasible);
  EXPECT_LE((d.A.transpose() * r.z + r.y).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GE(r.z.minCoeff(), 0.0);
  double bound_terms = 0.0;  // support function of the box at y
  for (int i = 0; i < 2; ++i) bound_terms += r.y[i] > 0 ? d.ub[i] * r.y[i] : d.lb[i] * r.y[i];
  EXPECT_LT(d.b.dot(r.z) + bound_terms, -1e-6);
}

}  // namespace
}  // namespace fmpc::miqp
