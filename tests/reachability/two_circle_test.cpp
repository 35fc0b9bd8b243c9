// The two-circle lens of dissertation 2.26-2.27 (as corrected in ERRATA.md): its extreme points
// are computed here independently of the construction, from the closed-form intersection of the
// two circles and the circles' own axis-extreme points, and by dense sampling of the lens boundary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "fmpc/reachability/two_circle.hpp"

namespace fr = fmpc::reachability;

namespace {

struct Extent {
  double x_min = INFINITY, x_max = -INFINITY, y_min = INFINITY, y_max = -INFINITY;
  void add(const Eigen::Vector2d& p) {
    x_min = std::min(x_min, p.x());
    x_max = std::max(x_max, p.x());
    y_min = std::min(y_min, p.y());
    y_max = std::max(y_max, p.y());
  }
};

bool in_disc(const Eigen::Vector2d& p, const Eigen::Vector2d& c, double r) {
  return (p - c).norm() <= r * (1.0 + 1e-13);
}

// Extreme points of the intersection of two discs of equal radius with distinct centres: the
// lens boundary is the arc of each circle inside the other disc, so each coordinate's extreme is
// at an arc end (a crossing of the circles) or at a circle's axis-extreme point lying on its arc.
Extent lens_extent_closed_form(const Eigen::Vector2d& c0, const Eigen::Vector2d& c1, double r) {
  Extent e;
  const Eigen::Vector2d d = c1 - c0;
  const double dist = d.norm();
  const double along = dist / 2.0;  // equal radii: the chord is at mid-distance
  const double half_chord = std::sqrt(r * r - along * along);
  const Eigen::Vector2d mid = c0 + d / 2.0;
  const Eigen::Vector2d perp(-d.y() / dist, d.x() / dist);
  e.add(mid + half_chord * perp);
  e.add(mid - half_chord * perp);
  const Eigen::Vector2d axes[4] = {{r, 0.0}, {-r, 0.0}, {0.0, r}, {0.0, -r}};
  for (const Eigen::Vector2d& a : axes) {
    if (in_disc(c0 + a, c1, r)) e.add(c0 + a);
    if (in_disc(c1 + a, c0, r)) e.add(c1 + a);
  }
  return e;
}

Extent lens_extent_sampled(const Eigen::Vector2d& c0, const Eigen::Vector2d& c1, double r,
                           int samples) {
  Extent e;
  for (int k = 0; k < samples; ++k) {
    const double t = 2.0 * std::numbers::pi * k / samples;
    const Eigen::Vector2d u(std::cos(t), std::sin(t));
    if (in_disc(c0 + r * u, c1, r)) e.add(c0 + r * u);
    if (in_disc(c1 + r * u, c0, r)) e.add(c1 + r * u);
  }
  return e;
}

void expect_spans_limits(const fr::ReachLimits& lim) {
  const fr::TwoCircleReach reach = fr::two_circle_reach(lim);
  const Extent e = lens_extent_closed_form(reach.centres[0], reach.centres[1], reach.radius);
  EXPECT_NEAR(e.x_min, lim.x_min, 1e-12);
  EXPECT_NEAR(e.x_max, lim.x_max, 1e-12);
  EXPECT_NEAR(e.y_min, lim.y_min, 1e-12);
  EXPECT_NEAR(e.y_max, lim.y_max, 1e-12);
  // No sampled boundary point pokes out, and the sampled extent comes close to the limits.
  const Extent s = lens_extent_sampled(reach.centres[0], reach.centres[1], reach.radius, 20000);
  EXPECT_GE(s.x_min, lim.x_min - 1e-12);
  EXPECT_LE(s.x_max, lim.x_max + 1e-12);
  EXPECT_GE(s.y_min, lim.y_min - 1e-12);
  EXPECT_LE(s.y_max, lim.y_max + 1e-12);
  // Samples reach the corner to within one angular step of the arc.
  const double tol = 2.0 * reach.radius * 2.0 * std::numbers::pi / 20000;
  EXPECT_NEAR(s.x_min, lim.x_min, tol);
  EXPECT_NEAR(s.x_max, lim.x_max, tol);
  EXPECT_NEAR(s.y_min, lim.y_min, 1e-6);
  EXPECT_NEAR(s.y_max, lim.y_max, 1e-6);
}

}  // namespace

TEST(TwoCircleReach, LensOfTheRobotsSpansExactlyTheirLimits) {
  expect_spans_limits({-0.25, 0.65, 0.15, 0.45});  // ESCHER-like (data/robots/escher.yaml)
  expect_spans_limits({-0.30, 0.70, 0.15, 0.55});  // Atlas-like (data/robots/atlas.yaml)
  expect_spans_limits(fr::ReachLimits{-0.25, 0.65, 0.15, 0.45}.mirrored());
}

TEST(TwoCircleReach, RandomLimitsWithWideForwardRangeSpanExactly) {
  std::mt19937 gen(20240611);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double x_min = -0.5 + 0.5 * u(gen);
    const double x_range = 0.2 + 1.0 * u(gen);
    const double y_min = -0.5 + u(gen);
    const double y_range = (0.05 + 0.94 * u(gen)) * x_range;  // b > a
    expect_spans_limits({x_min, x_min + x_range, y_min, y_min + y_range});
  }
}

TEST(TwoCircleReach, RadiusAndCentresFollowCorrectedEquations) {
  // a = 0.15, b = 0.45: r = (0.0225 + 0.2025)/0.3 = 0.75.
  const fr::TwoCircleReach reach = fr::two_circle_reach({-0.25, 0.65, 0.15, 0.45});
  EXPECT_NEAR(reach.radius, 0.75, 1e-15);
  EXPECT_NEAR(reach.centres[0].x(), 0.2, 1e-15);
  EXPECT_NEAR(reach.centres[0].y(), 0.9, 1e-15);
  EXPECT_NEAR(reach.centres[1].y(), -0.3, 1e-15);
}

TEST(TwoCircleReach, EqualRangesGiveOneDisc) {
  const fr::TwoCircleReach reach = fr::two_circle_reach({0.0, 0.4, 0.1, 0.5});
  EXPECT_NEAR(reach.radius, 0.2, 1e-15);
  EXPECT_NEAR((reach.centres[0] - reach.centres[1]).norm(), 0.0, 1e-15);
  EXPECT_TRUE(reach.contains({0.4, 0.3}, 1e-12));
  EXPECT_FALSE(reach.contains({0.4, 0.31}, 1e-12));
}

TEST(TwoCircleReach, RefusedWhenLateralRangeExceedsForwardRange) {
  EXPECT_THROW(fr::two_circle_reach({0.0, 0.2, 0.1, 0.5}), std::invalid_argument);
  EXPECT_THROW(fr::two_circle_reach({0.0, 0.399, 0.1, 0.5}), std::invalid_argument);
  EXPECT_THROW(fr::two_circle_reach({0.3, 0.2, 0.1, 0.5}), std::invalid_argument);
  EXPECT_THROW(fr::two_circle_reach({0.0, 0.6, 0.1, NAN}), std::invalid_argument);
}

TEST(TwoCircleReach, ContainsAgreesWithBothDiscs) {
  const fr::ReachLimits lim{-0.25, 0.65, 0.15, 0.45};
  const fr::TwoCircleReach reach = fr::two_circle_reach(lim);
  // Independent centres from the corrected 2.27.
  const double a = 0.15, b = 0.45, r = (a * a + b * b) / (2 * a);
  const Eigen::Vector2d c0(0.2, 0.15 + r), c1(0.2, 0.45 - r);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> ux(-0.4, 0.8), uy(0.0, 0.6);
  int inside = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d p(ux(gen), uy(gen));
    const double m = std::max((p - c0).norm(), (p - c1).norm()) - r;
    if (std::abs(m) < 1e-9) continue;
    EXPECT_EQ(reach.contains(p), m < 0.0);
    inside += m < 0.0;
  }
  EXPECT_GT(inside, 100);
}
