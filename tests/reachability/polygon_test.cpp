// Convex polygons and support polygons: hulls against hand-computed vertices, shrink/expand
// (3.44, 3.45) against the Euclidean distance to the boundary, signed distance against closed
// forms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "fmpc/reachability/polygon.hpp"
#include "fmpc/reachability/support.hpp"

namespace fr = fmpc::reachability;

namespace {

// Same vertex cycle, counter-clockwise, possibly starting elsewhere.
void expect_same_cycle(const std::vector<Eigen::Vector2d>& got,
                       const std::vector<Eigen::Vector2d>& want, double tol = 1e-12) {
  ASSERT_EQ(got.size(), want.size());
  const std::size_t n = want.size();
  std::size_t start = n;
  for (std::size_t k = 0; k < n; ++k)
    if ((got[k] - want[0]).norm() < tol) start = k;
  ASSERT_LT(start, n) << "first expected vertex missing";
  for (std::size_t k = 0; k < n; ++k)
    EXPECT_LT((got[(start + k) % n] - want[k]).norm(), tol) << "vertex " << k;
}

double shoelace(const std::vector<Eigen::Vector2d>& v) {
  double a = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Eigen::Vector2d& p = v[k];
    const Eigen::Vector2d& q = v[(k + 1) % v.size()];
    a += p.x() * q.y() - p.y() * q.x();
  }
  return 0.5 * a;
}

double point_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (p - a - t * (b - a)).norm();
}

// Euclidean distance from p to the boundary through the vertex cycle (no use of the H-form).
double boundary_distance(const std::vector<Eigen::Vector2d>& v, const Eigen::Vector2d& p) {
  double d = INFINITY;
  for (std::size_t k = 0; k < v.size(); ++k)
    d = std::min(d, point_segment(p, v[k], v[(k + 1) % v.size()]));
  return d;
}

const std::vector<Eigen::Vector2d> kPentagon = {
    {0.0, 0.0}, {0.6, -0.1}, {0.62, -0.05}, {0.7, 0.5}, {0.1, 0.6}};  // short edge at (0.6, −0.1)

}  // namespace

TEST(ConvexPolygon, HullDropsInteriorAndCollinearPoints) {
  const fr::ConvexPolygon p = fr::ConvexPolygon::from_points(
      {{1, 1}, {0, 0}, {0.5, 0}, {1, 0}, {0.3, 0.4}, {0, 1}, {0, 0.5}, {0.9, 0.9}});
  expect_same_cycle(p.vertices(), {{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  EXPECT_NEAR(p.area(), 1.0, 1e-15);
  EXPECT_TRUE(p.contains({0.5, 0.5}));
  EXPECT_FALSE(p.contains({1.01, 0.5}));
}

TEST(ConvexPolygon, DegenerateHullsAreRefused) {
  EXPECT_THROW(fr::ConvexPolygon::from_points({{0, 0}, {1, 1}, {2, 2}}), std::invalid_argument);
  EXPECT_THROW(fr::ConvexPolygon::from_points({{0, 0}, {1, 1}}), std::invalid_argument);
  EXPECT_THROW(fr::ConvexPolygon::from_points({{0, 0}, {1, 0}, {NAN, 1}}), std::invalid_argument);
  Eigen::MatrixX2d A(3, 2);
  A << 1, 0, 0, 1, 1, 1;  // all normals in one half-plane: unbounded
  EXPECT_THROW(fr::ConvexPolygon::from_halfspaces(A, Eigen::Vector3d(1, 1, 1)),
               std::invalid_argument);
}

TEST(ConvexPolygon, SignedDistanceMatchesClosedForms) {
  const fr::ConvexPolygon r = fr::ConvexPolygon::rectangle(0.0, 2.0, 0.0, 1.0);
  EXPECT_NEAR(r.signed_distance({0.5, 0.3}), -0.3, 1e-15);
  EXPECT_NEAR(r.signed_distance({3.0, 2.0}), std::sqrt(2.0), 1e-15);  // nearest: the corner
  EXPECT_NEAR(r.signed_distance({1.0, -0.25}), 0.25, 1e-15);
  EXPECT_NEAR(r.inradius(), 0.5, 1e-12);
  const fr::ConvexPolygon tri = fr::ConvexPolygon::from_points({{0, 0}, {4, 0}, {0, 3}});
  EXPECT_NEAR(tri.inradius(), 1.0, 1e-12);  // (a + b − c)/2 for the 3-4-5 right triangle
}

TEST(ConvexPolygon, ShrinkAndExpandOfRectangleAreRectangles) {
  const fr::ConvexPolygon foot = fr::ConvexPolygon::rectangle(-0.11, 0.11, -0.06, 0.06);
  expect_same_cycle(foot.shrink(0.02).vertices(),
                    {{-0.09, -0.04}, {0.09, -0.04}, {0.09, 0.04}, {-0.09, 0.04}});
  expect_same_cycle(foot.expand(0.10).vertices(),
                    {{-0.21, -0.16}, {0.21, -0.16}, {0.21, 0.16}, {-0.21, 0.16}});
  EXPECT_THROW(foot.shrink(0.06), std::invalid_argument);
  EXPECT_THROW(foot.expand(-0.01), std::invalid_argument);
}

TEST(ConvexPolygon, ShrinkKeepsExactlyThePointsAtLeastDInside) {
  const fr::ConvexPolygon p = fr::ConvexPolygon::from_points(kPentagon);
  std::mt19937 gen(21);
  std::uniform_real_distribution<double> ux(-0.1, 0.8), uy(-0.2, 0.7);
  for (double d : {0.01, 0.04, 0.12}) {
    const fr::ConvexPolygon s = p.shrink(d);
    int kept = 0;
    for (int k = 0; k < 4000; ++k) {
      const Eigen::Vector2d q(ux(gen), uy(gen));
      const bool deep = p.contains(q) && boundary_distance(kPentagon, q) >= d;
      if (std::abs(boundary_distance(kPentagon, q) - d) < 1e-9) continue;
      EXPECT_EQ(s.contains(q, 1e-12), deep) << "d " << d << " at " << q.transpose();
      kept += deep;
    }
    EXPECT_GT(kept, 50);
  }
  // The short edge disappears when the shrink exceeds what its neighbours leave of it.
  EXPECT_EQ(p.shrink(0.01).num_edges(), 5);
  EXPECT_LT(p.shrink(0.12).num_edges(), 5);
}

TEST(ConvexPolygon, ExpandMovesEveryEdgeOutByD) {
  const fr::ConvexPolygon p = fr::ConvexPolygon::from_points(kPentagon);
  const double d = 0.06;
  const fr::ConvexPolygon e = p.expand(d);
  ASSERT_EQ(e.num_edges(), p.num_edges());
  // Each expanded edge lies on a line parallel to an original edge, d farther out.
  for (int k = 0; k < e.num_edges(); ++k) {
    const Eigen::Vector2d a = e.vertices()[k], b = e.vertices()[(k + 1) % e.num_edges()];
    bool matched = false;
    for (int j = 0; j < p.num_edges(); ++j) {
      const Eigen::Vector2d n = p.A().row(j).transpose();
      if (std::abs(n.dot(a) - p.b()(j) - d) < 1e-12 && std::abs(n.dot(b) - p.b()(j) - d) < 1e-12)
        matched = true;
    }
    EXPECT_TRUE(matched) << "edge " << k;
  }
  // Every point within d of the polygon is in the expansion; shrinking back recovers it.
  std::mt19937 gen(22);
  std::uniform_real_distribution<double> ux(-0.2, 0.9), uy(-0.3, 0.8);
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector2d q(ux(gen), uy(gen));
    if (p.contains(q) || boundary_distance(kPentagon, q) <= d - 1e-12) {
      EXPECT_TRUE(e.contains(q, 1e-12)) << q.transpose();
    }
  }
  expect_same_cycle(e.shrink(d).vertices(), kPentagon, 1e-12);
  EXPECT_NEAR(shoelace(e.vertices()), e.area(), 1e-15);
}

TEST(SupportPolygon, TwoFlatFeetMatchHandComputedHull) {
  const fr::FootShape foot = fr::FootShape::centred(0.22, 0.12);
  fr::FootContact left{{{0.0, 0.1}, 0.0}, foot, fr::ContactMode::flat};
  fr::FootContact right{{{0.3, -0.1}, 0.0}, foot, fr::ContactMode::flat};
  const fr::ConvexPolygon sp = fr::support_polygon({left, right});
  // Left corners (±0.11, 0.1 ± 0.06), right corners (0.3 ± 0.11, −0.1 ± 0.06); by hand the hull
  // keeps the outer six.
  const std::vector<Eigen::Vector2d> hull = {{0.19, -0.16}, {0.41, -0.16}, {0.41, -0.04},
                                             {0.11, 0.16},  {-0.11, 0.16}, {-0.11, 0.04}};
  expect_same_cycle(sp.vertices(), hull);
  EXPECT_NEAR(sp.area(), shoelace(hull), 1e-15);
}

TEST(SupportPolygon, RotatedFootAndToeOffPoint) {
  const fr::FootShape atlas{-0.088, 0.173, -0.065, 0.065};
  // A single foot rotated by π/2 at (1, 2): x ↦ y, y ↦ −x.
  const fr::FootContact f{{{1.0, 2.0}, std::numbers::pi / 2}, atlas, fr::ContactMode::flat};
  expect_same_cycle(fr::support_polygon({f}).vertices(),
                    {{1.065, 1.912}, {1.065, 2.173}, {0.935, 2.173}, {0.935, 1.912}});
  // Leading foot flat at (0.4, 0.1), trailing foot on its toe point at (0, −0.1) + (0.173, 0).
  const fr::FootContact lead{{{0.4, 0.1}, 0.0}, atlas, fr::ContactMode::flat};
  const fr::FootContact trail{{{0.0, -0.1}, 0.0}, atlas, fr::ContactMode::toe_point};
  const fr::ConvexPolygon sp = fr::support_polygon({lead, trail});
  // By hand: the back right corner (0.312, 0.035) of the leading foot falls inside the segment
  // from the toe point to (0.312, 0.165), so four vertices remain.
  expect_same_cycle(sp.vertices(), {{0.173, -0.1}, {0.573, 0.035}, {0.573, 0.165}, {0.312, 0.165}});
  // A lone toe point or toe line has no area.
  EXPECT_THROW(fr::support_polygon({trail}), std::invalid_argument);
  EXPECT_THROW(fr::support_polygon({{trail.pose, atlas, fr::ContactMode::toe_line}}),
               std::invalid_argument);
}
