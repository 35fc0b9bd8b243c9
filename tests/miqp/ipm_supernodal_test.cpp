// The supernodal KKT path (CHOLMOD supernodal Cholesky of P + δI + AᵀG⁻¹A, kkt_supernodal.hpp)
// against the simplicial LDLᵀ of the quasi-definite matrix and against Eigen's full-pivoting LU
// of the full regularized matrix assembled here, on random quasi-definite systems; then on the
// Maros-Meszaros problems the automatic choice sends to it: same KKT solutions as the
// simplicial path at an interior point, and the solve reaching the reference objective.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "../../miqp/src/cones.hpp"
#include "../../miqp/src/kkt.hpp"
#include "fmpc/experiments/qp_bench.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace fmpc::miqp {
namespace {

using detail::ConeSet;
using detail::KktSystem;

struct Case {
  SparseMatrix P, A;
  std::vector<Cone> cones;
  int n = 0, m = 0, nbound = 0;
  Eigen::VectorXd s, z;
};

/// n variables, `neq` equality rows and `nin` inequality rows with about `per_row` entries each,
/// n bound rows (±e_j scaled) in the last nonnegative block, a sparse PSD P with a singular
/// part, and s/z spread over eight orders of magnitude (as near the end of a solve).
Case make_case(unsigned seed, int n, int neq, int nin, int per_row) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_int_distribution<int> col(0, n - 1);
  std::uniform_real_distribution<double> U(0.2, 2.0), E(-4.0, 4.0);
  Case c;
  c.n = n;
  c.nbound = n;
  const int m0 = neq + nin;
  c.m = m0 + n;
  c.cones = {{ConeType::zero, neq}, {ConeType::nonnegative, nin}, {ConeType::nonnegative, n}};
  std::vector<Triplet> pt;
  for (int k = 0; k < n / 2; ++k) {  // rank n/2: P = Σ v vᵀ over sparse v
    const int a = col(rng), b = col(rng);
    const double va = N(rng), vb = N(rng);
    pt.emplace_back(a, a, va * va);
    pt.emplace_back(b, b, vb * vb);
    if (a != b) {
      pt.emplace_back(a, b, va * vb);
      pt.emplace_back(b, a, va * vb);
    }
  }
  c.P.resize(n, n);
  c.P.setFromTriplets(pt.begin(), pt.end());
  std::vector<Triplet> at;
  for (int i = 0; i < m0; ++i) {
    for (int k = 0; k < per_row; ++k) at.emplace_back(i, col(rng), N(rng));
  }
  for (int t = 0; t < n; ++t) at.emplace_back(m0 + t, t, (t % 2 ? 1.0 : -1.0) * U(rng));
  c.A.resize(c.m, n);
  c.A.setFromTriplets(at.begin(), at.end());
  c.s.setZero(c.m);
  c.z.setZero(c.m);
  for (int i = neq; i < c.m; ++i) {
    c.s[i] = std::pow(10.0, E(rng));
    c.z[i] = std::pow(10.0, E(rng));
  }
  return c;
}

Eigen::MatrixXd full_matrix(const Case& c, double delta) {
  const int N = c.n + c.m;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N, N);
  K.topLeftCorner(c.n, c.n) = Eigen::MatrixXd(c.P) + delta * Eigen::MatrixXd::Identity(c.n, c.n);
  const Eigen::MatrixXd Ad(c.A);
  K.bottomLeftCorner(c.m, c.n) = Ad;
  K.topRightCorner(c.n, c.m) = Ad.transpose();
  const int neq = c.cones[0].dim;
  for (int i = 0; i < c.m; ++i) {
    K(c.n + i, c.n + i) = -(i < neq ? 0.0 : c.s[i] / c.z[i]) - delta;
  }
  return K;
}

KktSystem make_kkt(const Case& c, const ConeSet& cones, int supernodal, int max_refine) {
  KktSystem kkt;
  kkt.setup(c.P, c.A, cones, /*dense=*/false, 1e-8, 1e-13, 2e-7, max_refine, 1e-13,
            /*pick_cheaper=*/false, /*num_bound_rows=*/c.nbound, supernodal);
  return kkt;
}

class Supernodal : public ::testing::TestWithParam<unsigned> {};

TEST_P(Supernodal, SolvesMatchSimplicialAndDenseLuOfTheRegularizedMatrix) {
  const double delta = 1e-8;
  const Case c = make_case(GetParam(), 60, 15, 25, 4);
  ConeSet cones;
  cones.init(c.cones);
  ASSERT_TRUE(cones.update_scaling(c.s.data(), c.z.data()));
  const Eigen::MatrixXd K = full_matrix(c, delta);
  std::mt19937 rng(GetParam() + 7);
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::VectorXd rhs(c.n + c.m);
  for (int i = 0; i < rhs.size(); ++i) rhs[i] = N(rng);
  const Eigen::VectorXd ref = K.fullPivLu().solve(rhs);
  ASSERT_LT((K * ref - rhs).lpNorm<Eigen::Infinity>(), 1e-8 * (1.0 + K.norm()));

  const double scale = 1.0 + ref.lpNorm<Eigen::Infinity>();
  // Without refinement both factorizations solve the regularized matrix: the LU solution.
  {
    KktSystem super = make_kkt(c, cones, /*supernodal=*/1, /*max_refine=*/0);
    KktSystem simp = make_kkt(c, cones, /*supernodal=*/-1, /*max_refine=*/0);
    ASSERT_TRUE(super.supernodal());
    ASSERT_FALSE(simp.supernodal());
    for (KktSystem* k : {&super, &simp}) {
      k->update_scaling(cones);
      ASSERT_EQ(k->factor(), KktSystem::FactorStatus::ok);
    }
    Eigen::VectorXd a(c.n + c.m), b(c.n + c.m);
    super.solve(rhs.data(), a.data());
    simp.solve(rhs.data(), b.data());
    EXPECT_LT((a - ref).lpNorm<Eigen::Infinity>(), 1e-6 * scale);
    EXPECT_LT((b - ref).lpNorm<Eigen::Infinity>(), 1e-6 * scale);
    // Two right-hand sides: the same answers as two single solves.
    const Eigen::VectorXd rhs2 = K * Eigen::VectorXd::LinSpaced(c.n + c.m, -1.0, 2.0);
    const Eigen::VectorXd ref2 = K.fullPivLu().solve(rhs2);
    Eigen::VectorXd s1(c.n + c.m), s2(c.n + c.m);
    super.solve2(rhs.data(), s1.data(), rhs2.data(), s2.data());
    EXPECT_LT((s1 - a).lpNorm<Eigen::Infinity>(), 1e-12 * scale);
    EXPECT_LT((s2 - ref2).lpNorm<Eigen::Infinity>(), 1e-6 * (1.0 + ref2.lpNorm<Eigen::Infinity>()));
  }
  // With refinement against the unregularized K0 both paths reach the same point, whose K0
  // residual is at rounding level.
  {
    KktSystem super = make_kkt(c, cones, /*supernodal=*/1, /*max_refine=*/10);
    KktSystem simp = make_kkt(c, cones, /*supernodal=*/-1, /*max_refine=*/10);
    for (KktSystem* k : {&super, &simp}) {
      k->update_scaling(cones);
      ASSERT_EQ(k->factor(), KktSystem::FactorStatus::ok);
    }
    Eigen::VectorXd a(c.n + c.m), b(c.n + c.m);
    super.solve(rhs.data(), a.data());
    simp.solve(rhs.data(), b.data());
    const Eigen::MatrixXd K0 = full_matrix(c, 0.0);
    EXPECT_LT((K0 * a - rhs).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + K.norm()));
    EXPECT_LT((K0 * b - rhs).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + K.norm()));
    EXPECT_LT((K0 * (a - b)).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + K.norm()));
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, Supernodal, ::testing::Values(11u, 12u, 13u, 14u, 15u));

TEST(Supernodal, RefusedWithSecondOrderCones) {
  // The reduced matrix needs a diagonal G: with a second-order block the simplicial path stays.
  SparseMatrix P(3, 3);
  P.setIdentity();
  SparseMatrix A(3, 3);
  A.setIdentity();
  ConeSet cones;
  cones.init({{ConeType::second_order, 3}});
  KktSystem kkt;
  kkt.setup(P, A, cones, false, 1e-8, 1e-13, 2e-7, 10, 1e-13, false, 0, /*supernodal=*/1);
  EXPECT_FALSE(kkt.supernodal());
}

TEST(Supernodal, SolverResultsMatchSimplicialOnRandomQps) {
  // Whole solves: a sparse QP with equalities, inequalities and bounds, forced supernodal and
  // forced simplicial, same status and objective.
  for (unsigned seed : {21u, 22u, 23u}) {
    const Case c = make_case(seed, 80, 20, 30, 3);
    Problem p;
    p.P = c.P;
    p.q = Eigen::VectorXd::LinSpaced(c.n, -1.0, 1.0);
    const int m0 = c.m - c.n;
    p.A = c.A.topRows(m0);
    // A feasible point x0 = 0.5: equalities hold there, inequalities with slack.
    const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(c.n, 0.5);
    p.b = p.A * x0;
    p.b.tail(m0 - 20).array() += 1.0;
    p.cones = {{ConeType::zero, 20}, {ConeType::nonnegative, m0 - 20}};
    p.lb = Eigen::VectorXd::Constant(c.n, -3.0);
    p.ub = Eigen::VectorXd::Constant(c.n, 3.0);
    IpmSettings s;
    s.kkt = KktBackend::supernodal;
    const Result rs = solve_ipm(p, s);
    s.kkt = KktBackend::sparse;
    const Result rq = solve_ipm(p, s);
    ASSERT_EQ(rs.status, Status::solved) << seed;
    ASSERT_EQ(rq.status, Status::solved) << seed;
    EXPECT_NEAR(rs.info.objective, rq.info.objective, 1e-7 * (1.0 + std::abs(rq.info.objective)));
    EXPECT_LT(p.constraint_violation(rs.x).scaled, 1e-7);
  }
}

std::string suite_dir() {
  const char* env = std::getenv("FMPC_SHARED_DIR");
  const std::string shared = env ? env : FMPC_SHARED_DIR;
  return shared + "/data/maros_meszaros";
}

TEST(SupernodalMarosMeszaros, ChosenForTheLargeCvxqpAndSolvesAsTheSimplicialPath) {
  // CVXQP2_L: the smallest of the three problems the automatic choice sends to the supernodal
  // path (simplicial LDLᵀ about 3.2e9 multiply-adds, reduced matrix 5.8e8).
  const std::string dir = suite_dir();
  const std::string file = dir + "/CVXQP2_L.QPS";
  if (!std::filesystem::exists(file)) {
    GTEST_SKIP() << "Maros-Meszaros data not found at " << dir
                 << " (set FMPC_SHARED_DIR to the folder holding data/maros_meszaros)";
  }
  const Problem p = read_problem(file);
  // One KKT system at a random interior scaling, both paths (bound rows as in the solver).
  const int n = p.num_vars();
  std::vector<Triplet> trip;
  for (int j = 0; j < p.A.outerSize(); ++j) {
    for (SparseMatrix::InnerIterator it(p.A, j); it; ++it) {
      trip.emplace_back(static_cast<int>(it.row()), j, it.value());
    }
  }
  int rows = p.num_rows();
  for (int j = 0; j < n; ++j) {
    if (std::isfinite(p.ub[j])) trip.emplace_back(rows++, j, 1.0);
  }
  for (int j = 0; j < n; ++j) {
    if (std::isfinite(p.lb[j])) trip.emplace_back(rows++, j, -1.0);
  }
  SparseMatrix A(rows, n);
  A.setFromTriplets(trip.begin(), trip.end());
  std::vector<Cone> cl = p.cones;
  const int nb = rows - p.num_rows();
  cl.push_back({ConeType::nonnegative, nb});
  ConeSet cones;
  cones.init(cl);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> E(-3.0, 3.0);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(rows), z = Eigen::VectorXd::Zero(rows);
  for (const auto& blk : cones.blocks()) {
    if (blk.type == ConeType::zero) continue;
    for (int i = blk.offset; i < blk.offset + blk.dim; ++i) {
      s[i] = std::pow(10.0, E(rng));
      z[i] = std::pow(10.0, E(rng));
    }
  }
  ASSERT_TRUE(cones.update_scaling(s.data(), z.data()));
  KktSystem automatic, simp;
  automatic.setup(p.P, A, cones, false, 1e-8, 1e-13, 2e-7, 10, 1e-13, false, nb, 0);
  simp.setup(p.P, A, cones, false, 1e-8, 1e-13, 2e-7, 10, 1e-13, false, nb, -1);
  ASSERT_TRUE(automatic.supernodal());
  EXPECT_LT(automatic.factor_flops(), simp.factor_flops());
  for (KktSystem* k : {&automatic, &simp}) {
    k->update_scaling(cones);
    ASSERT_EQ(k->factor(), KktSystem::FactorStatus::ok);
  }
  Eigen::VectorXd rhs(n + rows), a(n + rows), b(n + rows);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int i = 0; i < rhs.size(); ++i) rhs[i] = N(rng);
  automatic.solve(rhs.data(), a.data());
  simp.solve(rhs.data(), b.data());
  EXPECT_LT((a - b).lpNorm<Eigen::Infinity>(), 1e-7 * (1.0 + b.lpNorm<Eigen::Infinity>()));
  EXPECT_LT(automatic.last_residual(), 1e-10);

  // The whole solve on the automatic (supernodal) path reaches the reference objective.
  const auto refs = experiments::read_reference_csv(dir + "/reference.csv");
  IpmSettings st;
  const Result r = solve_ipm(p, st);
  ASSERT_EQ(r.status, Status::solved);
  const double ref = refs.at("CVXQP2_L");
  EXPECT_NEAR(p.objective(r.x), ref, 1e-6 * std::max(1.0, std::abs(ref)));
  EXPECT_LT(p.constraint_violation(r.x).scaled, 1e-6);
}

}  // namespace
}  // namespace fmpc::miqp
