// Constraint generators: the rows written into a miqp problem are evaluated with
// Problem::constraint_violation at points classified by direct geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "fmpc/miqp/problem.hpp"
#include "fmpc/reachability/constraints.hpp"

namespace fr = fmpc::reachability;
namespace fm = fmpc::miqp;

namespace {

Eigen::Matrix2d rot(double yaw) {
  Eigen::Matrix2d R;
  R << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
  return R;
}

// The lens from the corrected 2.26-2.27, computed here from the limits: the largest excess
// max_i ‖q − c_i‖ − r of a stance-frame point q (≤ 0 inside the lens).
double lens_excess(const fr::ReachLimits& lim, const Eigen::Vector2d& q) {
  const double xm = 0.5 * (lim.x_min + lim.x_max), ym = 0.5 * (lim.y_min + lim.y_max);
  const double a = ym - lim.y_min, b = lim.x_max - xm, r = (a * a + b * b) / (2 * a);
  const Eigen::Vector2d c0(xm, lim.y_min + r), c1(xm, lim.y_max - r);
  return std::max((q - c0).norm(), (q - c1).norm()) - r;
}

// Variables of the reach tests: prev x, y; c, s of the previous yaw; next x, y.
constexpr int kPx = 0, kPy = 1, kC = 2, kS = 3, kNx = 4, kNy = 5, kN = 6;

}  // namespace

TEST(TwoCircleReachRows, VariableRotationMatchesLensGeometry) {
  const fr::ReachLimits lim{-0.25, 0.65, 0.15, 0.45};
  fm::ProblemBuilder builder(kN);
  const int rows = fr::add_two_circle_reach(
      builder, kN, fr::two_circle_reach(lim), fr::PositionRef::variables(kPx, kPy),
      fr::RotationRef::variables(kC, kS), fr::PositionRef::variables(kNx, kNy));
  EXPECT_EQ(rows, 6);
  const fm::Problem p = builder.build();
  ASSERT_EQ(p.cones.size(), 2u);
  EXPECT_EQ(p.cones[0].type, fm::ConeType::second_order);

  std::mt19937 gen(11);
  std::uniform_real_distribution<double> ux(-0.5, 0.9), uy(-0.1, 0.7), uyaw(-3.0, 3.0),
      upos(-2.0, 2.0);
  int inside = 0, outside = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector2d q(ux(gen), uy(gen));  // stance-frame offset of the next step
    const double excess = lens_excess(lim, q);
    if (std::abs(excess) < 1e-9) continue;
    const double yaw = uyaw(gen);
    const Eigen::Vector2d prev(upos(gen), upos(gen));
    const Eigen::Vector2d next = prev + rot(yaw) * q;
    Eigen::VectorXd x(kN);
    x << prev, std::cos(yaw), std::sin(yaw), next;
    const double viol = p.constraint_violation(x).absolute;
    // A rotation keeps distances: the cone excess is the lens excess.
    EXPECT_NEAR(viol, std::max(0.0, excess), 1e-12);
    if (excess < 0) {
      EXPECT_LE(viol, 1e-12);
      ++inside;
    } else {
      EXPECT_GT(viol, 0.0);
      ++outside;
    }
  }
  EXPECT_GT(inside, 300);
  EXPECT_GT(outside, 300);
}

TEST(TwoCircleReachRows, FixedStanceFootMatchesLensGeometry) {
  const fr::ReachLimits lim = fr::ReachLimits{-0.30, 0.70, 0.15, 0.55}.mirrored();  // right step
  const Eigen::Vector2d stance(0.4, -0.2);
  const double yaw = 0.35;
  fm::ProblemBuilder builder(2);
  fr::add_two_circle_reach(builder, 2, fr::two_circle_reach(lim), fr::PositionRef::constant(stance),
                           fr::RotationRef::fixed(yaw), fr::PositionRef::variables(0, 1));
  const fm::Problem p = builder.build();
  std::mt19937 gen(12);
  std::uniform_real_distribution<double> ux(-0.5, 0.9), uy(-0.7, 0.1);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d q(ux(gen), uy(gen));
    const double excess = lens_excess(lim, q);
    EXPECT_NEAR(p.constraint_violation(stance + rot(yaw) * q).absolute, std::max(0.0, excess),
                1e-12);
  }
}

TEST(TwoCircleReachRows, ApproximateRotationShiftsLensByAtMostTheReportedBound) {
  // With (c, s) from the piecewise-linear sin/cos, the circle centres move by at most
  // rotation_error_bound() · ‖centre‖, so the cone excess changes by no more than that.
  const fr::ReachLimits lim{-0.25, 0.65, 0.15, 0.45};
  const fr::TwoCircleReach reach = fr::two_circle_reach(lim);
  const fr::PiecewiseSinCos pwl = fr::PiecewiseSinCos::around(0.4);
  fm::ProblemBuilder builder(kN);
  fr::add_two_circle_reach(builder, kN, reach, fr::PositionRef::variables(kPx, kPy),
                           fr::RotationRef::variables(kC, kS),
                           fr::PositionRef::variables(kNx, kNy));
  const fm::Problem p = builder.build();
  const double shift =
      pwl.rotation_error_bound() * std::max(reach.centres[0].norm(), reach.centres[1].norm());
  std::mt19937 gen(13);
  std::uniform_real_distribution<double> ux(-0.5, 0.9), uy(-0.1, 0.7),
      uyaw(pwl.theta_min(), pwl.theta_max());
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d q(ux(gen), uy(gen));
    const double yaw = uyaw(gen);
    const Eigen::Vector2d next = rot(yaw) * q;
    Eigen::VectorXd exact(kN), approx(kN);
    exact << 0.0, 0.0, std::cos(yaw), std::sin(yaw), next;
    approx << 0.0, 0.0, pwl.cos(yaw), pwl.sin(yaw), next;
    const double d =
        std::abs(p.constraint_violation(exact).absolute - p.constraint_violation(approx).absolute);
    EXPECT_LE(d, shift + 1e-12);
    worst = std::max(worst, d);
  }
  EXPECT_GT(worst, 0.0);
}

TEST(PolygonReachRows, RectangleInPreviousFootFrame) {
  const fr::ReachLimits lim{-0.3, 0.7, 0.15, 0.55};
  const double yaw = -0.8;
  fm::ProblemBuilder builder(4);
  const int rows =
      fr::add_polygon_reach(builder, 4, fr::reach_rectangle(lim), fr::PositionRef::variables(0, 1),
                            yaw, fr::PositionRef::variables(2, 3));
  EXPECT_EQ(rows, 4);
  const fm::Problem p = builder.build();
  std::mt19937 gen(14);
  std::uniform_real_distribution<double> ux(-0.6, 1.0), uy(-0.1, 0.8);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d q(ux(gen), uy(gen));
    // Distance outside the rectangle along its axes (≤ 0 inside).
    const double excess =
        std::max({lim.x_min - q.x(), q.x() - lim.x_max, lim.y_min - q.y(), q.y() - lim.y_max});
    if (std::abs(excess) < 1e-9) continue;
    const Eigen::Vector2d prev(1.0, -0.5);
    Eigen::VectorXd x(4);
    x << prev, prev + rot(yaw) * q;
    EXPECT_NEAR(p.constraint_violation(x).absolute, std::max(0.0, excess), 1e-12);
  }
}

TEST(RegionMembershipRows, PointInsideShrunkRegion) {
  const fr::ConvexPolygon region = fr::ConvexPolygon::from_points(
      {{0.0, 0.0}, {0.5, -0.1}, {0.9, 0.2}, {0.8, 0.6}, {0.2, 0.7}, {-0.2, 0.4}});
  const double margin = 0.05;
  fm::ProblemBuilder builder(3);
  fr::add_region_membership(builder, 3, region, fr::PositionRef::variables(2, 0), margin);
  const fm::Problem p = builder.build();
  std::mt19937 gen(15);
  std::uniform_real_distribution<double> ux(-0.4, 1.1), uy(-0.3, 0.9);
  int inside = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector2d q(ux(gen), uy(gen));
    const double sd = region.signed_distance(q);
    if (std::abs(sd + margin) < 1e-9) continue;
    Eigen::VectorXd x(3);
    x << q.y(), 0.0, q.x();
    const bool feasible = p.constraint_violation(x).absolute <= 1e-12;
    EXPECT_EQ(feasible, sd <= -margin) << q.transpose();
    inside += feasible;
  }
  EXPECT_GT(inside, 500);
}

TEST(RegionMembershipRows, WholeFootInsideRegion) {
  const fr::ConvexPolygon block = fr::ConvexPolygon::rectangle(1.0, 1.4, -0.2, 0.2);
  const fr::FootShape foot = fr::FootShape::centred(0.22, 0.12);
  std::mt19937 gen(16);
  std::uniform_real_distribution<double> ux(0.9, 1.5), uy(-0.3, 0.3), uyaw(-0.6, 0.6);
  // Variables: x, y, c, s.
  fm::ProblemBuilder variable(4);
  fr::add_foot_in_region(variable, 4, block, fr::PositionRef::variables(0, 1),
                         fr::RotationRef::variables(2, 3), foot);
  const fm::Problem pv = variable.build();
  int inside = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d pos(ux(gen), uy(gen));
    const double yaw = uyaw(gen);
    double worst = -INFINITY;
    for (const Eigen::Vector2d& corner : foot.corners()) {
      const Eigen::Vector2d w = pos + rot(yaw) * corner;
      worst = std::max({worst, 1.0 - w.x(), w.x() - 1.4, -0.2 - w.y(), w.y() - 0.2});
    }
    if (std::abs(worst) < 1e-9) continue;
    Eigen::VectorXd x(4);
    x << pos, std::cos(yaw), std::sin(yaw);
    EXPECT_NEAR(pv.constraint_violation(x).absolute, std::max(0.0, worst), 1e-12);
    fm::ProblemBuilder fixed(2);
    fr::add_foot_in_region(fixed, 2, block, fr::PositionRef::variables(0, 1),
                           fr::RotationRef::fixed(yaw), foot);
    EXPECT_NEAR(fixed.build().constraint_violation(pos).absolute, std::max(0.0, worst), 1e-12);
    inside += worst < 0;
  }
  EXPECT_GT(inside, 100);
}

TEST(ConstraintGenerators, BadIndicesAreRefused) {
  fm::ProblemBuilder builder(4);
  const fr::TwoCircleReach reach = fr::two_circle_reach({-0.25, 0.65, 0.15, 0.45});
  EXPECT_THROW(
      fr::add_two_circle_reach(builder, 4, reach, fr::PositionRef::variables(0, 1),
                               fr::RotationRef::variables(2, 3), fr::PositionRef::variables(4, 5)),
      std::invalid_argument);
  EXPECT_THROW(fr::add_region_membership(builder, 4, fr::reach_rectangle(reach.limits),
                                         fr::PositionRef::variables(0, 1), -0.1),
               std::invalid_argument);
}
