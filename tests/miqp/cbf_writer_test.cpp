// CBF writer: exact round trip through read_cbf for the problems CBF holds exactly, equivalent
// problems (same optimum, by the interior point) for general bounds and quadratic objectives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>

#include "fmpc/miqp/cbf_reader.hpp"
#include "fmpc/miqp/cbf_writer.hpp"
#include "fmpc/miqp/ipm.hpp"

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Random conic problem with a linear objective: zero, nonnegative and SOC blocks in a random
// order, awkward numbers (17 significant digits matter), bounds drawn from {0, ±inf}.
Problem random_conic(std::uint64_t seed, bool general_bounds) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 3);
  const int n = 6 + static_cast<int>(gen() % 6);
  Problem p;
  p.q.resize(n);
  for (int j = 0; j < n; ++j) p.q[j] = (j % 3 == 0) ? 0.0 : N(gen) / 3.0;
  p.r = N(gen) * 1e3 / 7.0;
  p.P.resize(n, n);
  std::vector<Triplet> t;
  std::vector<double> b;
  int m = 0;
  const int blocks = 4 + static_cast<int>(gen() % 4);
  for (int k = 0; k < blocks; ++k) {
    const int kind = static_cast<int>(gen() % 3);
    const int d = kind == 2 ? 2 + static_cast<int>(gen() % 3) : 1 + static_cast<int>(gen() % 3);
    p.cones.push_back({kind == 0   ? ConeType::zero
                       : kind == 1 ? ConeType::nonnegative
                                   : ConeType::second_order,
                       d});
    for (int i = 0; i < d; ++i) {
      for (int j = 0; j < n; ++j)
        if (gen() % 3 == 0) t.emplace_back(m + i, j, N(gen) * std::exp(N(gen)));
      b.push_back(gen() % 4 == 0 ? 0.0 : N(gen) / 11.0);
    }
    m += d;
  }
  p.A.resize(m, n);
  p.A.setFromTriplets(t.begin(), t.end());
  p.b = Eigen::Map<Eigen::VectorXd>(b.data(), m);
  p.lb = Eigen::VectorXd::Constant(n, -kInf);
  p.ub = Eigen::VectorXd::Constant(n, kInf);
  for (int j = 0; j < n; ++j) {
    switch (pick(gen)) {
      case 0:
        p.lb[j] = 0.0;
        break;
      case 1:
        p.ub[j] = 0.0;
        break;
      case 2:
        if (general_bounds) {
          p.lb[j] = -1.0 - std::abs(N(gen));
          p.ub[j] = 2.0 + std::abs(N(gen));
        }
        break;
      default:
        break;
    }
  }
  for (int j = 0; j < n; j += 2) p.integer_vars.push_back(j);
  return p;
}

// The reader merges adjacent linear blocks of one type (and reads Q^1 as L+): compare cones in
// that canonical form.
std::vector<Cone> canonical(const std::vector<Cone>& in) {
  std::vector<Cone> out;
  for (Cone c : in) {
    if (c.dim == 0) continue;
    if (c.type == ConeType::second_order && c.dim == 1) c.type = ConeType::nonnegative;
    if (c.type != ConeType::second_order && !out.empty() && out.back().type == c.type)
      out.back().dim += c.dim;
    else
      out.push_back(c);
  }
  return out;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / name).string();
}

void expect_identical(const Problem& a, const Problem& b) {
  ASSERT_EQ(a.num_vars(), b.num_vars());
  ASSERT_EQ(a.num_rows(), b.num_rows());
  EXPECT_EQ(Eigen::MatrixXd(a.A), Eigen::MatrixXd(b.A));  // bit for bit
  EXPECT_EQ(a.b, b.b);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(b.P.nonZeros(), 0);
  EXPECT_EQ(canonical(a.cones), b.cones);
  EXPECT_EQ(a.lb, b.lb);
  EXPECT_EQ(a.ub, b.ub);
  EXPECT_EQ(a.integer_vars, b.integer_vars);
}

class CbfRoundTrip : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(CbfRoundTrip, ExactForCbfRepresentableProblems) {
  const Problem p = random_conic(GetParam(), false);
  const std::string path = temp_path("fmpc_cbf_writer_" + std::to_string(GetParam()) + ".cbf");
  write_cbf(p, path);
  const Problem back = read_cbf(path);
  std::remove(path.c_str());
  expect_identical(p, back);
}

TEST_P(CbfRoundTrip, GzipFileReadsBackTheSame) {
  const Problem p = random_conic(50 + GetParam(), false);
  const std::string path = temp_path("fmpc_cbf_writer_" + std::to_string(GetParam()) + ".cbf.gz");
  write_cbf(p, path);
  const Problem back = read_cbf(path);
  std::remove(path.c_str());
  expect_identical(p, back);
}

TEST_P(CbfRoundTrip, GeneralBoundsBecomeRowsWithTheSameFeasibleSet) {
  const Problem p = random_conic(100 + GetParam(), true);
  const Problem back = parse_cbf(format_cbf(p));
  // The original rows come first, unchanged; then one L+ row per finite nonzero bound.
  const int m = p.num_rows();
  ASSERT_GE(back.num_rows(), m);
  EXPECT_EQ(Eigen::MatrixXd(back.A).topRows(m), Eigen::MatrixXd(p.A));
  EXPECT_EQ(back.b.head(m), p.b);
  std::mt19937_64 gen(GetParam());
  std::normal_distribution<double> N(0.0, 2.0);
  for (int trial = 0; trial < 200; ++trial) {  // bounds of x agree with the appended rows
    Eigen::VectorXd x(p.num_vars());
    for (int j = 0; j < x.size(); ++j) x[j] = N(gen);
    const Eigen::VectorXd s = back.b.tail(back.num_rows() - m) -
                              (Eigen::MatrixXd(back.A).bottomRows(back.num_rows() - m) * x);
    bool in_rows = s.size() == 0 || s.minCoeff() >= 0.0;
    bool in_bounds = true;
    const Eigen::VectorXd lb =
        back.lb.size() ? back.lb : Eigen::VectorXd::Constant(x.size(), -kInf);
    const Eigen::VectorXd ub = back.ub.size() ? back.ub : Eigen::VectorXd::Constant(x.size(), kInf);
    for (int j = 0; j < x.size(); ++j) {
      in_bounds &= p.lb[j] <= x[j] && x[j] <= p.ub[j];
      in_rows &= lb[j] <= x[j] && x[j] <= ub[j];
    }
    EXPECT_EQ(in_rows, in_bounds);
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, CbfRoundTrip, ::testing::Values(1, 2, 3, 4, 5, 6));

TEST(CbfWriter, RefusesAQuadraticObjective) {
  Problem p;
  p.P = Eigen::MatrixXd::Identity(2, 2).sparseView();
  p.q = Eigen::Vector2d(1, 0);
  p.A.resize(0, 2);
  p.b.resize(0);
  EXPECT_THROW(format_cbf(p), std::invalid_argument);
}

TEST(CbfWriter, EpigraphFormHasTheQuadraticOptimum) {
  // min ½xᵀPx + qᵀx over a box by the interior point, with P dense PSD (rank deficient) and
  // diagonal: the epigraph form written and read back gives the same optimum.
  std::mt19937_64 gen(9);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int variant = 0; variant < 2; ++variant) {
    const int n = 5;
    Eigen::MatrixXd F(3, n);
    for (int i = 0; i < F.size(); ++i) F.data()[i] = N(gen);
    Eigen::MatrixXd P = variant == 0
                            ? Eigen::MatrixXd(F.transpose() * F)
                            : Eigen::MatrixXd(Eigen::VectorXd::LinSpaced(n, 0.5, 3.0).asDiagonal());
    Problem p;
    p.P = P.sparseView();
    p.q.resize(n);
    for (int j = 0; j < n; ++j) p.q[j] = N(gen);
    p.r = 0.75;
    p.A.resize(0, n);
    p.b.resize(0);
    p.lb = Eigen::VectorXd::Constant(n, -2.0);
    p.ub = Eigen::VectorXd::Constant(n, 3.0);
    const Problem e = epigraph_form(p);
    ASSERT_EQ(e.num_vars(), n + 1);
    const Problem back = parse_cbf(format_cbf(e));
    IpmSettings s;
    s.eps_abs = s.eps_rel = 1e-10;
    const Result rq = solve_ipm(p, s);
    const Result re = solve_ipm(back, s);
    ASSERT_TRUE(has_solution(rq.status));
    ASSERT_TRUE(has_solution(re.status));
    EXPECT_NEAR(back.objective(re.x), p.objective(rq.x), 1e-6);
    EXPECT_NEAR(p.objective(re.x.head(n)), p.objective(rq.x), 1e-6);
  }
}

}  // namespace
}  // namespace fmpc::miqp
