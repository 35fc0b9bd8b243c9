// The KKT system of the interior point on both back ends (one and two right-hand sides), with the
// bound rows eliminated from the factored matrix (and, on the dense back end, every orthant row
// condensed into the x block): its solutions must be those of the full regularized matrix
//
//   [ P + δI   Aᵀ         ]
//   [ A        -(H + δI)  ]     (zero-cone rows: -δ)
//
// assembled here densely, with H built from the NT formulas of the test (H z = s checked), and
// solved by Eigen's full-pivoting LU: an independent solver.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../../miqp/src/cones.hpp"
#include "../../miqp/src/kkt.hpp"

namespace fmpc::miqp {
namespace {

using detail::ConeSet;
using detail::KktSystem;

struct Case {
  SparseMatrix P, A;
  std::vector<Cone> cones;  // problem cones, then the bound block
  int n = 0, m = 0, nbound = 0;
  Eigen::VectorXd s, z;
};

/// n variables, 2 equality rows, 5 inequality rows, two second-order cones of dimension 3 and 4,
/// and `nbound` bound rows (±e_j) in the last nonnegative block; s, z strictly interior.
Case make_case(unsigned seed, int n, int nbound) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.2, 2.0);
  Case c;
  c.n = n;
  c.cones = {{ConeType::zero, 2},
             {ConeType::nonnegative, 5},
             {ConeType::second_order, 3},
             {ConeType::second_order, 4}};
  const int m0 = 2 + 5 + 3 + 4;
  c.nbound = nbound;
  c.m = m0 + nbound;
  c.cones.push_back({ConeType::nonnegative, nbound});
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if ((i + j) % 3 == 0) L(i, j) = N(rng);
  const Eigen::MatrixXd Pd = L * L.transpose();
  c.P = Pd.sparseView();
  Eigen::MatrixXd Ad = Eigen::MatrixXd::Zero(c.m, n);
  for (int i = 0; i < m0; ++i)
    for (int j = 0; j < n; ++j)
      if (std::uniform_real_distribution<double>(0, 1)(rng) < 0.4) Ad(i, j) = N(rng);
  for (int t = 0; t < nbound; ++t) Ad(m0 + t, t % n) = (t < n ? 1.0 : -1.0) * U(rng);
  c.A = Ad.sparseView();
  c.s.setZero(c.m);
  c.z.setZero(c.m);
  int off = 0;
  for (const Cone& k : c.cones) {
    if (k.type == ConeType::nonnegative) {
      for (int i = 0; i < k.dim; ++i) {
        // A wide range of s/z, as near the end of a solve.
        c.s[off + i] = std::pow(10.0, std::uniform_real_distribution<double>(-4, 0)(rng));
        c.z[off + i] = std::pow(10.0, std::uniform_real_distribution<double>(-4, 0)(rng));
      }
    } else if (k.type == ConeType::second_order) {
      for (Eigen::VectorXd* v : {&c.s, &c.z}) {
        double tail = 0.0;
        for (int i = 1; i < k.dim; ++i) {
          (*v)[off + i] = N(rng);
          tail += (*v)[off + i] * (*v)[off + i];
        }
        (*v)[off] = std::sqrt(tail) + U(rng);
      }
    }
    off += k.dim;
  }
  return c;
}

/// WᵀW of a second-order block by the NT formulas (CVXOPT sec. 4.1): with s̄ = s/√(sᵀJs),
/// z̄ = z/√(zᵀJz), γ = √((1 + s̄ᵀz̄)/2), w̄ = (s̄ + Jz̄)/(2γ), η = (sᵀJs/zᵀJz)^(1/4):
/// H = η² (2 w̄ w̄ᵀ - J).
Eigen::MatrixXd soc_h(const Eigen::VectorXd& s, const Eigen::VectorXd& z) {
  const int d = static_cast<int>(s.size());
  Eigen::MatrixXd J = -Eigen::MatrixXd::Identity(d, d);
  J(0, 0) = 1.0;
  const double ss = s.dot(J * s), zz = z.dot(J * z);
  const Eigen::VectorXd sb = s / std::sqrt(ss), zb = z / std::sqrt(zz);
  const double gamma = std::sqrt(0.5 * (1.0 + sb.dot(zb)));
  const Eigen::VectorXd w = (sb + J * zb) / (2.0 * gamma);
  const double eta2 = std::sqrt(ss / zz);
  return eta2 * (2.0 * w * w.transpose() - J);
}

Eigen::MatrixXd full_matrix(const Case& c, double delta) {
  const int N = c.n + c.m;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N, N);
  K.topLeftCorner(c.n, c.n) = Eigen::MatrixXd(c.P) + delta * Eigen::MatrixXd::Identity(c.n, c.n);
  const Eigen::MatrixXd Ad(c.A);
  K.bottomLeftCorner(c.m, c.n) = Ad;
  K.topRightCorner(c.n, c.m) = Ad.transpose();
  int off = 0;
  for (const Cone& k : c.cones) {
    const int r = c.n + off;
    if (k.type == ConeType::zero) {
      for (int i = 0; i < k.dim; ++i) K(r + i, r + i) = -delta;
    } else if (k.type == ConeType::nonnegative) {
      for (int i = 0; i < k.dim; ++i) K(r + i, r + i) = -(c.s[off + i] / c.z[off + i] + delta);
    } else {
      const Eigen::MatrixXd H = soc_h(c.s.segment(off, k.dim), c.z.segment(off, k.dim));
      // The NT scaling maps z to s: H z = s.
      EXPECT_LT((H * c.z.segment(off, k.dim) - c.s.segment(off, k.dim)).norm(),
                1e-10 * (1.0 + c.s.segment(off, k.dim).norm()));
      K.block(r, r, k.dim, k.dim) = -H - delta * Eigen::MatrixXd::Identity(k.dim, k.dim);
    }
    off += k.dim;
  }
  return K;
}

class IpmKkt : public ::testing::TestWithParam<unsigned> {};

TEST_P(IpmKkt, EliminatedAndCondensedSolvesMatchTheFullRegularizedMatrix) {
  const double delta = 1e-8;
  for (const int nbound : {0, 9}) {
    const Case c = make_case(GetParam(), 8, nbound);
    ConeSet cones;
    cones.init(c.cones);
    ASSERT_TRUE(cones.update_scaling(c.s.data(), c.z.data()));
    const Eigen::MatrixXd K = full_matrix(c, delta);
    std::mt19937 rng(GetParam() + 100);
    std::normal_distribution<double> N(0.0, 1.0);
    Eigen::VectorXd rhs(c.n + c.m);
    for (int i = 0; i < rhs.size(); ++i) rhs[i] = N(rng);
    const Eigen::VectorXd ref = K.fullPivLu().solve(rhs);
    ASSERT_LT((K * ref - rhs).lpNorm<Eigen::Infinity>(), 1e-9);
    for (const bool dense : {true, false}) {
      KktSystem kkt;
      kkt.setup(c.P, c.A, cones, dense, delta, 1e-13, 2e-7, /*max_refine=*/0,
                /*refine_reltol=*/1e-13, /*pick_cheaper=*/false, /*num_bound_rows=*/nbound);
      EXPECT_EQ(kkt.dense(), dense);
      // Bound rows are not part of the factored matrix; the dense back end keeps only the
      // second-order and equality rows next to x.
      if (dense) {
        EXPECT_EQ(kkt.factored_dim(), c.n + 2 + 3 + 4);
      } else {
        EXPECT_EQ(kkt.factored_dim(), c.n + c.m - nbound);
      }
      kkt.update_scaling(cones);
      ASSERT_EQ(kkt.factor(), KktSystem::FactorStatus::ok);
      EXPECT_EQ(kkt.last_dynamic_regularizations(), 0);
      Eigen::VectorXd sol(c.n + c.m);
      kkt.solve(rhs.data(), sol.data());
      const double scale = 1.0 + ref.lpNorm<Eigen::Infinity>();
      EXPECT_LT((sol - ref).lpNorm<Eigen::Infinity>(), 1e-7 * scale)
          << (dense ? "dense" : "sparse") << ", " << nbound << " bound rows";
      EXPECT_LT((K * sol - rhs).lpNorm<Eigen::Infinity>(), 1e-8 * (1.0 + K.norm()))
          << (dense ? "dense" : "sparse") << ", " << nbound << " bound rows";
      // Two right-hand sides in one pass: the same solutions.
      const Eigen::VectorXd rhs2 = K * Eigen::VectorXd::LinSpaced(c.n + c.m, -1.0, 2.0);
      const Eigen::VectorXd ref2 = K.fullPivLu().solve(rhs2);
      Eigen::VectorXd s1(c.n + c.m), s2(c.n + c.m);
      kkt.solve2(rhs.data(), s1.data(), rhs2.data(), s2.data());
      EXPECT_LT((s1 - ref).lpNorm<Eigen::Infinity>(), 1e-7 * scale);
      EXPECT_LT((s2 - ref2).lpNorm<Eigen::Infinity>(),
                1e-7 * (1.0 + ref2.lpNorm<Eigen::Infinity>()));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, IpmKkt, ::testing::Values(1u, 2u, 3u, 4u, 5u));

// The dense back end with the orthant rows held as one dense matrix (37 full rows of 13 columns,
// sizes that are not multiples of the kernels' four-wide blocks): with and without its AVX2/FMA
// kernels, the solutions (one and two right-hand sides) are those of Eigen's
// full-pivoting LU of the regularized matrix, and agree with each other to rounding.
TEST(IpmKktDenseRows, SimdKernelsAndEigenProductsGiveTheSameSolves) {
  const int n = 13, m = 37;
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0.0, 1.0);
  Case c;
  c.n = n;
  c.m = m;
  c.cones = {{ConeType::nonnegative, m}};
  Eigen::MatrixXd L(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) L(i, j) = N(rng);
  const Eigen::MatrixXd Pd = L * L.transpose() / n + 0.5 * Eigen::MatrixXd::Identity(n, n);
  c.P = Pd.sparseView();
  Eigen::MatrixXd Ad(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) Ad(i, j) = N(rng);
  c.A = Ad.sparseView();
  c.s.resize(m);
  c.z.resize(m);
  for (int i = 0; i < m; ++i) {
    c.s[i] = std::pow(10.0, std::uniform_real_distribution<double>(-4, 0)(rng));
    c.z[i] = std::pow(10.0, std::uniform_real_distribution<double>(-4, 0)(rng));
  }
  const double delta = 1e-8;
  ConeSet cones;
  cones.init(c.cones);
  ASSERT_TRUE(cones.update_scaling(c.s.data(), c.z.data()));
  const Eigen::MatrixXd K = full_matrix(c, delta);
  Eigen::VectorXd rhs(n + m), rhs2(n + m);
  for (int i = 0; i < n + m; ++i) rhs[i] = N(rng);
  for (int i = 0; i < n + m; ++i) rhs2[i] = N(rng);
  const Eigen::VectorXd ref = K.fullPivLu().solve(rhs), ref2 = K.fullPivLu().solve(rhs2);
  const Eigen::VectorXd ref0 = full_matrix(c, 0.0).fullPivLu().solve(rhs);
  Eigen::VectorXd sols[2][2];
  for (const bool simd : {true, false}) {
    detail::set_dense_simd(simd);
    KktSystem kkt;
    kkt.setup(c.P, c.A, cones, /*dense=*/true, delta, 1e-13, 2e-7, /*max_refine=*/0,
              /*refine_reltol=*/1e-13, /*pick_cheaper=*/false, /*num_bound_rows=*/0);
    ASSERT_TRUE(kkt.dense());
    kkt.update_scaling(cones);
    ASSERT_EQ(kkt.factor(), KktSystem::FactorStatus::ok);
    Eigen::VectorXd s1(n + m), s2(n + m);
    kkt.solve2(rhs.data(), s1.data(), rhs2.data(), s2.data());
    // Refined solves (residual products with the unscaled rows) converge to the solution of the
    // unregularized matrix.
    KktSystem refined;
    refined.setup(c.P, c.A, cones, /*dense=*/true, delta, 1e-13, 2e-7, /*max_refine=*/5,
                  /*refine_reltol=*/1e-13, /*pick_cheaper=*/false, /*num_bound_rows=*/0);
    refined.update_scaling(cones);
    ASSERT_EQ(refined.factor(), KktSystem::FactorStatus::ok);
    Eigen::VectorXd r1(n + m);
    refined.solve(rhs.data(), r1.data());
    EXPECT_LT((r1 - ref0).lpNorm<Eigen::Infinity>(), 1e-7 * (1.0 + ref0.lpNorm<Eigen::Infinity>()))
        << (simd ? "simd" : "eigen");
    EXPECT_LT((s1 - ref).lpNorm<Eigen::Infinity>(), 1e-7 * (1.0 + ref.lpNorm<Eigen::Infinity>()))
        << (simd ? "simd" : "eigen");
    EXPECT_LT((s2 - ref2).lpNorm<Eigen::Infinity>(), 1e-7 * (1.0 + ref2.lpNorm<Eigen::Infinity>()))
        << (simd ? "simd" : "eigen");
    sols[simd ? 0 : 1][0] = s1;
    sols[simd ? 0 : 1][1] = s2;
  }
  detail::set_dense_simd(true);
  for (int k = 0; k < 2; ++k) {
    const double scale = 1.0 + sols[1][k].lpNorm<Eigen::Infinity>();
    EXPECT_LT((sols[0][k] - sols[1][k]).lpNorm<Eigen::Infinity>(), 1e-9 * scale);
  }
}

}  // namespace
}  // namespace fmpc::miqp
