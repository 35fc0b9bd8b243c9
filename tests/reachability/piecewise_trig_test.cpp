// Piecewise-linear sin/cos of dissertation 2.32-2.34: error bounds against dense sampling, the
// generated big-M rows against the exact disjunction, and the big-M values against enumeration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "fmpc/miqp/problem.hpp"
#include "fmpc/reachability/constraints.hpp"
#include "fmpc/reachability/piecewise_trig.hpp"

namespace fr = fmpc::reachability;
namespace fm = fmpc::miqp;

namespace {

struct Range {
  double lo, hi;
  int segments;
};
const Range kRanges[] = {
    {-0.6, 0.6, 5}, {0.9, 2.1, 5}, {-3.5, 3.5, 8}, {-0.2, 1.3, 3}, {2.0, 4.0, 1}};

// Variable layout of the small test problems: θ, c, s, then the binaries.
constexpr int kTheta = 0, kC = 1, kS = 2, kFirstBinary = 3;

fm::Problem sin_cos_problem(const fr::PiecewiseSinCos& pwl, fr::SinCosBinaries mode,
                            std::optional<double> big_m = std::nullopt) {
  const int nbin = fr::num_sin_cos_binaries(pwl.segments(), mode);
  const int n = kFirstBinary + nbin;
  fm::ProblemBuilder builder(n);
  fr::VarIndex v;
  v.theta = kTheta;
  v.c = kC;
  v.s = kS;
  v.first_binary = kFirstBinary;
  fr::SinCosOptions opt;
  opt.binaries = mode;
  opt.big_m = big_m;
  fr::add_piecewise_sin_cos(builder, n, pwl, v, opt);
  Eigen::VectorXd lb, ub;
  fr::set_binary_bounds(lb, ub, n, kFirstBinary, nbin);
  builder.set_bounds(lb, ub);
  return builder.build();
}

// Independent chord of f through the breakpoints of segment l of [lo, hi] split in L.
template <class F>
double chord(F f, double lo, double hi, int L, int l, double theta) {
  const double a = lo + (hi - lo) * l / L, b = lo + (hi - lo) * (l + 1) / L;
  return f(a) + (f(b) - f(a)) * (theta - a) / (b - a);
}

// Grid of the range that contains every breakpoint (a refinement of the segments).
std::vector<double> grid(double lo, double hi, int L, int per_segment) {
  std::vector<double> g;
  for (int k = 0; k <= L * per_segment; ++k)
    g.push_back(std::clamp(lo + (hi - lo) * k / (L * per_segment), lo, hi));
  return g;
}

// Segments whose closed interval contains θ (two at an inner breakpoint).
std::vector<int> segments_containing(double lo, double hi, int L, double theta) {
  std::vector<int> out;
  for (int l = 0; l < L; ++l) {
    const double a = lo + (hi - lo) * l / L, b = lo + (hi - lo) * (l + 1) / L;
    if (theta >= a - 1e-15 && theta <= b + 1e-15) out.push_back(l);
  }
  return out;
}

Eigen::VectorXd point(const fr::PiecewiseSinCos& pwl, fr::SinCosBinaries mode, double theta,
                      double c, double s, int seg_s, int seg_c) {
  const int L = pwl.segments();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(kFirstBinary + fr::num_sin_cos_binaries(L, mode));
  x(kTheta) = theta;
  x(kC) = c;
  x(kS) = s;
  x(kFirstBinary + seg_s) = 1.0;
  if (mode == fr::SinCosBinaries::separate) x(kFirstBinary + L + seg_c) = 1.0;
  return x;
}

}  // namespace

TEST(PiecewiseSinCos, ReportedErrorsEqualDenseSamplingMaxima) {
  for (const Range& r : kRanges) {
    const fr::PiecewiseSinCos pwl(r.lo, r.hi, r.segments);
    double worst_s = 0.0, worst_c = 0.0;
    for (int l = 0; l < r.segments; ++l) {
      const double a = pwl.breakpoints()[l], b = pwl.breakpoints()[l + 1];
      double es = 0.0, ec = 0.0;
      const int N = 40000;
      for (int k = 0; k <= N; ++k) {
        const double t = a + (b - a) * k / N;
        es = std::max(es, std::abs(std::sin(t) - (pwl.sin_slope(l) * t + pwl.sin_intercept(l))));
        ec = std::max(ec, std::abs(std::cos(t) - (pwl.cos_slope(l) * t + pwl.cos_intercept(l))));
      }
      EXPECT_GE(pwl.sin_error(l), es - 1e-15) << "segment " << l;
      EXPECT_NEAR(pwl.sin_error(l), es, 1e-9) << "segment " << l;
      EXPECT_GE(pwl.cos_error(l), ec - 1e-15) << "segment " << l;
      EXPECT_NEAR(pwl.cos_error(l), ec, 1e-9) << "segment " << l;
      worst_s = std::max(worst_s, es);
      worst_c = std::max(worst_c, ec);
    }
    EXPECT_NEAR(pwl.max_sin_error(), worst_s, 1e-9);
    EXPECT_NEAR(pwl.max_cos_error(), worst_c, 1e-9);
  }
}

TEST(PiecewiseSinCos, ChordsInterpolateAtBreakpointsAndErrorMatchesClosedForm) {
  const fr::PiecewiseSinCos pwl = fr::PiecewiseSinCos::around(0.0);  // ±0.6 rad, L = 5
  for (double phi : pwl.breakpoints()) {
    EXPECT_NEAR(pwl.sin(phi), std::sin(phi), 1e-15);
    EXPECT_NEAR(pwl.cos(phi), std::cos(phi), 1e-15);
  }
  // The cos chord of the middle segment [−0.12, 0.12] is flat; its error is 1 − cos(0.12).
  EXPECT_NEAR(pwl.cos_error(2), 1.0 - std::cos(0.12), 1e-15);
}

TEST(PiecewiseSinCos, RowsAdmitTheChordPointForEveryYawWithinTheBound) {
  for (const Range& r : kRanges) {
    const fr::PiecewiseSinCos pwl(r.lo, r.hi, r.segments);
    for (fr::SinCosBinaries mode : {fr::SinCosBinaries::separate, fr::SinCosBinaries::shared}) {
      const fm::Problem p = sin_cos_problem(pwl, mode);
      for (double t : grid(r.lo, r.hi, r.segments, 50)) {
        const double c = chord([](double x) { return std::cos(x); }, r.lo, r.hi, r.segments,
                               pwl.segment_of(t), t);
        const double s = chord([](double x) { return std::sin(x); }, r.lo, r.hi, r.segments,
                               pwl.segment_of(t), t);
        EXPECT_LE(std::abs(c - std::cos(t)), pwl.max_cos_error() + 1e-15);
        EXPECT_LE(std::abs(s - std::sin(t)), pwl.max_sin_error() + 1e-15);
        for (int l : segments_containing(r.lo, r.hi, r.segments, t)) {
          const Eigen::VectorXd x = point(pwl, mode, t, c, s, l, l);
          EXPECT_LE(p.constraint_violation(x).absolute, 1e-12) << "theta " << t;
          // The rows pin (c, s) to the chord: any other value is cut off.
          Eigen::VectorXd y = x;
          y(kS) += 1e-6;
          EXPECT_GT(p.constraint_violation(y).absolute, 0.9e-6);
          y = x;
          y(kC) -= 1e-6;
          EXPECT_GT(p.constraint_violation(y).absolute, 0.9e-6);
        }
      }
    }
  }
}

TEST(PiecewiseSinCos, WrongSegmentIsInfeasible) {
  const fr::PiecewiseSinCos pwl(-0.6, 0.6, 5);
  const fm::Problem p = sin_cos_problem(pwl, fr::SinCosBinaries::separate);
  const double t = 0.3;  // in segment 3 of [0.12, 0.36]
  // Selecting segment 0 for sin, with s on segment 0's chord, violates segment 0's θ rows.
  const double s0 = pwl.sin_slope(0) * t + pwl.sin_intercept(0);
  EXPECT_GT(
      p.constraint_violation(point(pwl, fr::SinCosBinaries::separate, t, pwl.cos(t), s0, 0, 3))
          .absolute,
      0.1);
  // Two binaries in one family break Σ = 1.
  Eigen::VectorXd x = point(pwl, fr::SinCosBinaries::separate, t, pwl.cos(t), pwl.sin(t), 3, 3);
  x(kFirstBinary + 2) = 1.0;
  EXPECT_GT(p.constraint_violation(x).absolute, 0.5);
}

TEST(PiecewiseSinCos, SeparateBinariesMayDisagreeOnlyAtBreakpoints) {
  const fr::PiecewiseSinCos pwl(-0.6, 0.6, 5);
  const fm::Problem p = sin_cos_problem(pwl, fr::SinCosBinaries::separate);
  const double phi = pwl.breakpoints()[2];
  EXPECT_LE(p.constraint_violation(
                 point(pwl, fr::SinCosBinaries::separate, phi, std::cos(phi), std::sin(phi), 1, 2))
                .absolute,
            1e-12);
  const double t = phi + 0.05;
  EXPECT_GT(p.constraint_violation(
                 point(pwl, fr::SinCosBinaries::separate, t, pwl.cos(t), pwl.sin(t), 1, 2))
                .absolute,
            1e-3);
}

TEST(PiecewiseSinCos, BigMEqualsMaximumOfEachRowOverTheExactDisjunction) {
  for (const Range& r : kRanges) {
    if (r.segments < 2) continue;
    const fr::PiecewiseSinCos pwl(r.lo, r.hi, r.segments);
    const int L = r.segments;
    auto sinf = [](double x) { return std::sin(x); };
    auto cosf = [](double x) { return std::cos(x); };
    for (int l = 0; l < L; ++l) {
      const double phi_l = r.lo + (r.hi - r.lo) * l / L;
      const double phi_l1 = r.lo + (r.hi - r.lo) * (l + 1) / L;
      // Largest left-hand side of each row over feasible points with segment l not selected.
      double m[6] = {-INFINITY, -INFINITY, -INFINITY, -INFINITY, -INFINITY, -INFINITY};
      for (double t : grid(r.lo, r.hi, L, 40)) {
        for (int k : segments_containing(r.lo, r.hi, L, t)) {
          if (k == l) continue;
          const double s = chord(sinf, r.lo, r.hi, L, k, t), c = chord(cosf, r.lo, r.hi, L, k, t);
          const double sl = chord(sinf, r.lo, r.hi, L, l, t), cl = chord(cosf, r.lo, r.hi, L, l, t);
          const double lhs[6] = {phi_l - t, t - phi_l1, s - sl, sl - s, c - cl, cl - c};
          for (int i = 0; i < 6; ++i) m[i] = std::max(m[i], lhs[i]);
        }
      }
      // M ≥ max: valid; M ≤ max: the argmax point is cut off by any smaller M.
      const fr::SegmentBigM& bm = pwl.big_m(l);
      EXPECT_NEAR(bm.theta_lower, m[0], 1e-12) << "segment " << l;
      EXPECT_NEAR(bm.theta_upper, m[1], 1e-12) << "segment " << l;
      EXPECT_NEAR(bm.sin_above, m[2], 1e-12) << "segment " << l;
      EXPECT_NEAR(bm.sin_below, m[3], 1e-12) << "segment " << l;
      EXPECT_NEAR(bm.cos_above, m[4], 1e-12) << "segment " << l;
      EXPECT_NEAR(bm.cos_below, m[5], 1e-12) << "segment " << l;
    }
  }
}

TEST(PiecewiseSinCos, SmallerBigMCutsOffAFeasibleYaw) {
  // The generated rows with the tightest M hold at every feasible point (previous tests); here a
  // row of the generated problem is loosened or tightened by δ in M and the argmax point checked.
  const fr::PiecewiseSinCos pwl(-0.6, 0.6, 5);
  const fm::Problem p = sin_cos_problem(pwl, fr::SinCosBinaries::separate);
  // Find the row "s − (g_0 θ + h_0) ≤ M (1 − S_0)": coefficient +1 on s and M on S_0.
  const double M = pwl.big_m(0).sin_above;
  ASSERT_GT(M, 0.0);
  const Eigen::MatrixXd A = Eigen::MatrixXd(p.A);
  int row = -1;
  for (int i = 0; i < A.rows(); ++i)
    if (A(i, kS) == 1.0 && std::abs(A(i, kFirstBinary) - M) < 1e-15) row = i;
  ASSERT_GE(row, 0);
  // The argmax of that row with S_0 = 0: a breakpoint where sin lies farthest above chord 0.
  int best = 0;
  double best_val = -INFINITY;
  for (int i = 0; i <= 5; ++i) {
    const double phi = pwl.breakpoints()[i];
    const double v = std::sin(phi) - (pwl.sin_slope(0) * phi + pwl.sin_intercept(0));
    if (v > best_val) best_val = v, best = i;
  }
  const double phi = pwl.breakpoints()[best];
  const int seg = std::min(best, 4);
  const Eigen::VectorXd x =
      point(pwl, fr::SinCosBinaries::separate, phi, std::cos(phi), std::sin(phi), seg, seg);
  ASSERT_NE(seg, 0);
  EXPECT_LE(p.constraint_violation(x).absolute, 1e-12);
  fm::Problem smaller = p;
  const double delta = 1e-4;
  smaller.A.coeffRef(row, kFirstBinary) -= delta;  // M − δ on the binary and in b
  smaller.b(row) -= delta;
  EXPECT_NEAR(smaller.constraint_violation(x).absolute, delta, 1e-12);
}

TEST(PiecewiseSinCos, SingleBigMIsValidAtTheMaximumAndRefusedBelow) {
  const fr::PiecewiseSinCos pwl(-0.6, 0.6, 5);
  const fm::Problem p = sin_cos_problem(pwl, fr::SinCosBinaries::separate, pwl.max_big_m());
  for (double t : grid(-0.6, 0.6, 5, 30)) {
    const int l = pwl.segment_of(t);
    EXPECT_LE(p.constraint_violation(
                   point(pwl, fr::SinCosBinaries::separate, t, pwl.cos(t), pwl.sin(t), l, l))
                  .absolute,
              1e-12);
  }
  EXPECT_THROW(sin_cos_problem(pwl, fr::SinCosBinaries::separate, 0.99 * pwl.max_big_m()),
               std::invalid_argument);
}

TEST(PiecewiseSinCos, InvalidRangesAndIndicesAreRefused) {
  EXPECT_THROW(fr::PiecewiseSinCos(0.5, 0.5, 5), std::invalid_argument);
  EXPECT_THROW(fr::PiecewiseSinCos(0.0, 1.0, 0), std::invalid_argument);
  EXPECT_THROW(fr::PiecewiseSinCos(0.0, INFINITY, 3), std::invalid_argument);
  const fr::PiecewiseSinCos pwl(0.0, 1.0, 5);
  EXPECT_THROW((void)pwl.segment_of(1.5), std::invalid_argument);
  fm::ProblemBuilder builder(8);
  fr::VarIndex v{0, 1, 2, 3, 4, 5};
  EXPECT_THROW(fr::add_piecewise_sin_cos(builder, 8, pwl, v), std::invalid_argument);  // 10 bins
}
