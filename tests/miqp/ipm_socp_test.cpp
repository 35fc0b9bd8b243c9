// Interior point on second-order cone programs: the NT scaling and Jordan algebra of the cone
// layer, KKT conditions on random SOCPs (both back ends), closed-form projections onto balls.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../../miqp/src/cones.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"

namespace fmpc::miqp {
namespace {

struct Gen {
  std::mt19937 rng;
  explicit Gen(unsigned seed) : rng(seed) {}
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(rng); }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  Eigen::VectorXd vector(int n) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = normal();
    return v;
  }
  Eigen::MatrixXd matrix(int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int i = 0; i < r; ++i) {
      for (int j = 0; j < c; ++j) M(i, j) = normal();
    }
    return M;
  }
  /// A point strictly inside the second-order cone of dimension d.
  Eigen::VectorXd soc_interior(int d) {
    Eigen::VectorXd v = vector(d);
    v[0] = v.tail(d - 1).norm() + uniform(0.1, 1.0);
    return v;
  }
};

double soc_margin(const Eigen::VectorXd& v) { return v[0] - v.tail(v.size() - 1).norm(); }

TEST(IpmCones, NtScalingMapsSAndZToTheSameLambda) {
  Gen g(1);
  const std::vector<Cone> cones = {
      {ConeType::second_order, 4}, {ConeType::nonnegative, 3}, {ConeType::second_order, 3}};
  detail::ConeSet set;
  set.init(cones);
  ASSERT_EQ(set.size(), 10);
  EXPECT_EQ(set.degree(), 5);
  Eigen::VectorXd s(10), z(10);
  s << g.soc_interior(4), g.vector(3).cwiseAbs(), g.soc_interior(3);
  z << g.soc_interior(4), g.vector(3).cwiseAbs(), g.soc_interior(3);
  ASSERT_TRUE(set.update_scaling(s.data(), z.data()));
  Eigen::VectorXd wz(10), winv_s(10), lam = Eigen::Map<const Eigen::VectorXd>(set.lambda(), 10);
  set.mul_w(z.data(), wz.data());
  set.mul_winv(s.data(), winv_s.data());
  // W z = W⁻ᵀ s = λ (W symmetric), the defining property of the NT scaling.
  EXPECT_LE((wz - lam).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LE((winv_s - lam).lpNorm<Eigen::Infinity>(), 1e-12);
  // W W⁻¹ = I, and the stored WᵀW block entries equal the product W·W.
  Eigen::MatrixXd W(10, 10), Winv(10, 10);
  for (int j = 0; j < 10; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Unit(10, j);
    set.mul_w(e.data(), W.col(j).data());
    set.mul_winv(e.data(), Winv.col(j).data());
  }
  EXPECT_LE((W * Winv - Eigen::MatrixXd::Identity(10, 10)).lpNorm<Eigen::Infinity>(), 1e-12);
  const Eigen::MatrixXd H = W * W;
  for (int i = 0; i < 4; ++i) {
    for (int j = i; j < 4; ++j) EXPECT_NEAR(set.h_soc(0, i, j), H(i, j), 1e-12);
  }
  for (int i = 4; i < 7; ++i) EXPECT_NEAR(set.h_diag(i), H(i, i), 1e-12);
  // λ ∘ (λ \ d) = d.
  const Eigen::VectorXd d = g.vector(10);
  Eigen::VectorXd x(10), back(10);
  set.lambda_inv_circ(d.data(), x.data());
  set.circ(set.lambda(), x.data(), back.data());
  EXPECT_LE((back - d).lpNorm<Eigen::Infinity>(), 1e-10);
}

TEST(IpmCones, StepLengthStopsExactlyAtTheBoundary) {
  Gen g(2);
  detail::ConeSet set;
  set.init({{ConeType::second_order, 5}});
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd u = g.soc_interior(5);
    const Eigen::VectorXd du = 3.0 * g.vector(5);
    const double a = set.step_length(u.data(), du.data(), 1e6);
    if (a >= 1e6) {
      EXPECT_GE(soc_margin(u + 1e3 * du), 0.0);
      continue;
    }
    EXPECT_NEAR(soc_margin(u + a * du), 0.0, 1e-9 * (1 + (u + a * du).norm()));
    EXPECT_GT(soc_margin(u + 0.99 * a * du), 0.0);
  }
}

/// Random feasible SOCP: strictly convex objective, equalities, nonnegative rows, three cones.
DenseProblem random_socp(unsigned seed, int n) {
  Gen g(seed);
  DenseProblem d;
  const Eigen::MatrixXd L = g.matrix(n, n);
  d.P = L * L.transpose() / n + 0.05 * Eigen::MatrixXd::Identity(n, n);
  d.q = g.vector(n);
  const Eigen::VectorXd x0 = g.vector(n);
  const int p = 2, k = 4;
  const std::vector<int> dims = {3, 4, 5};
  int m = p + k;
  for (int dd : dims) m += dd;
  d.A = g.matrix(m, n);
  d.b.resize(m);
  d.b.head(p) = d.A.topRows(p) * x0;
  for (int i = p; i < p + k; ++i) d.b[i] = d.A.row(i).dot(x0) + g.uniform(0.0, 1.0);
  d.cones = {{ConeType::zero, p}, {ConeType::nonnegative, k}};
  int off = p + k;
  for (int dd : dims) {
    d.b.segment(off, dd) = d.A.middleRows(off, dd) * x0 + g.soc_interior(dd);
    d.cones.push_back({ConeType::second_order, dd});
    off += dd;
  }
  return d;
}

void expect_socp_kkt(const DenseProblem& d, const Result& res, double tol) {
  const double scale = 1.0 + std::max(d.q.lpNorm<Eigen::Infinity>(), d.b.lpNorm<Eigen::Infinity>());
  EXPECT_LE((d.A * res.x + res.s - d.b).lpNorm<Eigen::Infinity>(), tol * scale);
  EXPECT_LE((d.P * res.x + d.q + d.A.transpose() * res.z).lpNorm<Eigen::Infinity>(), tol * scale);
  int off = 0;
  for (const Cone& c : d.cones) {
    const Eigen::VectorXd sb = res.s.segment(off, c.dim), zb = res.z.segment(off, c.dim);
    switch (c.type) {
      case ConeType::zero:
        EXPECT_LE(sb.lpNorm<Eigen::Infinity>(), tol * scale);
        break;
      case ConeType::nonnegative:
        EXPECT_GE(sb.minCoeff(), -tol * scale);
        EXPECT_GE(zb.minCoeff(), -tol * scale);
        break;
      case ConeType::second_order:  // s ∈ K, z ∈ K* = K
        EXPECT_GE(soc_margin(sb), -tol * scale);
        EXPECT_GE(soc_margin(zb), -tol * scale);
        break;
    }
    if (c.type != ConeType::zero) {
      EXPECT_LE(std::abs(sb.dot(zb)), tol * scale * scale);
    }
    off += c.dim;
  }
}

TEST(IpmSocp, RandomSocpsSatisfyKktOnBothBackends) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const DenseProblem d = random_socp(seed, 6 + static_cast<int>(seed % 3) * 3);
    const Problem p = d.to_sparse();
    IpmSettings s;
    s.kkt = KktBackend::dense;
    const Result a = solve_ipm(p, s);
    s.kkt = KktBackend::sparse;
    const Result b = solve_ipm(p, s);
    SCOPED_TRACE(seed);
    ASSERT_EQ(a.status, Status::solved);
    ASSERT_EQ(b.status, Status::solved);
    expect_socp_kkt(d, a, 1e-7);
    expect_socp_kkt(d, b, 1e-7);
    EXPECT_LE((a.x - b.x).lpNorm<Eigen::Infinity>(), 1e-6 * (1.0 + a.x.norm()));
  }
}

TEST(IpmSocp, RandomSocpObjectivesAgreeWithIpopt) {
  for (unsigned seed = 21; seed <= 25; ++seed) {
    const Problem p = random_socp(seed, 8).to_sparse();
    const Result ours = solve_ipm(p);
    const Result peer = solve_ipopt(p);
    ASSERT_EQ(ours.status, Status::solved) << "seed " << seed;
    ASSERT_TRUE(has_solution(peer.status)) << "seed " << seed;
    EXPECT_NEAR(ours.info.objective, peer.info.objective,
                1e-6 * (1.0 + std::abs(peer.info.objective)))
        << "seed " << seed;
  }
}

/// Rows of ‖x - c‖ ≤ R as an SOC: s = b - Ax = (R, x - c) with A = [0; -I], b = [R; -c].
void add_ball(DenseProblem& d, const Eigen::VectorXd& c, double R) {
  const int n = static_cast<int>(c.size());
  const int m0 = static_cast<int>(d.b.size());
  Eigen::MatrixXd A(m0 + n + 1, n);
  A.topRows(m0) = d.A;
  A.row(m0).setZero();
  A.bottomRows(n) = -Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd b(m0 + n + 1);
  b.head(m0) = d.b;
  b[m0] = R;
  b.tail(n) = -c;
  d.A = A;
  d.b = b;
  d.cones.push_back({ConeType::second_order, n + 1});
}

TEST(IpmSocp, ProjectionOntoABallHasClosedForm) {
  // min ½‖x - p‖² s.t. ‖x - c‖ ≤ R, p outside: x = c + R (p - c)/‖p - c‖.
  Gen g(7);
  const int n = 6;
  const Eigen::VectorXd p = 5.0 * g.vector(n), c = g.vector(n);
  const double R = 0.5 * (p - c).norm();
  DenseProblem d;
  d.P = Eigen::MatrixXd::Identity(n, n);
  d.q = -p;
  d.r = 0.5 * p.squaredNorm();
  d.A.resize(0, n);
  d.b.resize(0);
  add_ball(d, c, R);
  const Eigen::VectorXd x_star = c + R * (p - c) / (p - c).norm();
  for (KktBackend k : {KktBackend::dense, KktBackend::sparse}) {
    IpmSettings s;
    s.kkt = k;
    const Result res = solve_ipm(d.to_sparse(), s);
    ASSERT_EQ(res.status, Status::solved);
    EXPECT_LE((res.x - x_star).lpNorm<Eigen::Infinity>(), 1e-7);
    EXPECT_NEAR(res.info.objective, 0.5 * (x_star - p).squaredNorm(), 1e-7);
  }
}

TEST(IpmSocp, LinearObjectiveOverABallHasClosedForm) {
  // min qᵀx s.t. ‖x - c‖ ≤ R: x = c - R q/‖q‖, value qᵀc - R‖q‖.
  Gen g(8);
  const int n = 5;
  DenseProblem d;
  d.P = Eigen::MatrixXd::Zero(n, n);
  d.q = g.vector(n);
  const Eigen::VectorXd c = g.vector(n);
  const double R = 2.0;
  d.A.resize(0, n);
  d.b.resize(0);
  add_ball(d, c, R);
  const Result res = solve_ipm(d.to_sparse());
  ASSERT_EQ(res.status, Status::solved);
  EXPECT_LE((res.x - (c - R * d.q / d.q.norm())).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_NEAR(res.info.objective, d.q.dot(c) - R * d.q.norm(), 1e-7);
  // Stationarity q - z_u = 0 and sᵀz = 0 on the boundary give the cone dual z = (‖q‖, q).
  EXPECT_NEAR(res.z[0], d.q.norm(), 1e-6);
  EXPECT_LE((res.z.tail(n) - d.q).lpNorm<Eigen::Infinity>(), 1e-6);
}

}  // namespace
}  // namespace fmpc::miqp
