// The fixed-capacity support hull (mpc::FixedPolygon) against CGAL's hull through
// reachability::ConvexPolygon: the same vertices in the same order, the same edge normals, the
// same CoP/CMP split, on random point sets and on degenerate ones (repeated, collinear,
// nearly collinear points), and on the feet of the MPC adapter's observations.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "fmpc/dynamics/robot.hpp"
#include "fmpc/mpc/angular_momentum.hpp"
#include "fmpc/mpc/support_hull.hpp"
#include "fmpc/reachability/polygon.hpp"
#include "support/allocation_counter.hpp"

namespace fmpc::mpc {
namespace {

// Both hulls of `pts`: the same vertex sequence, bit for bit.
void expect_same_hull(const std::vector<Eigen::Vector2d>& pts, const char* what) {
  const reachability::ConvexPolygon ref = reachability::ConvexPolygon::from_points(pts);
  FixedPolygon fixed;
  ASSERT_TRUE(fixed.set_hull(pts.data(), static_cast<int>(pts.size()))) << what;
  ASSERT_EQ(fixed.size(), ref.num_edges()) << what;
  for (int k = 0; k < fixed.size(); ++k) {
    EXPECT_EQ(fixed.vertex(k), ref.vertices()[static_cast<std::size_t>(k)]) << what << " " << k;
    EXPECT_EQ(fixed.normal(k), ref.A().row(k).transpose()) << what << " " << k;
    EXPECT_EQ(fixed.offset(k), ref.b()[k]) << what << " " << k;
  }
}

TEST(SupportHull, OrientationIsExactOnNearlyCollinearPoints) {
  // a, b and (0.7, 0.7) lie exactly on the line y = x (equal coordinates), so in exact
  // arithmetic (b − a) × (c − a) = d (c_y − c_x) with d = 0.3 − 0.1 > 0: zero on the line, and
  // the sign of c_y − c_x for c one unit in the last place above or below it.
  const Eigen::Vector2d a(0.1, 0.1), b(0.3, 0.3);
  EXPECT_EQ(orientation(a, b, Eigen::Vector2d(0.7, 0.7)), 0);
  EXPECT_EQ(orientation(a, b, Eigen::Vector2d(0.7, std::nextafter(0.7, 1.0))), 1);
  EXPECT_EQ(orientation(a, b, Eigen::Vector2d(0.7, std::nextafter(0.7, 0.0))), -1);
  EXPECT_EQ(orientation(a, b, Eigen::Vector2d(std::nextafter(0.7, 1.0), 0.7)), -1);
  EXPECT_EQ(orientation(Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)), 1);
  EXPECT_EQ(orientation(Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 1), Eigen::Vector2d(1, 0)), -1);
}

TEST(SupportHull, RandomPointSetsGiveCgalsHull) {
  std::mt19937 rng(20261220);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::uniform_int_distribution<int> count(3, 40);
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<Eigen::Vector2d> pts(static_cast<std::size_t>(count(rng)));
    for (Eigen::Vector2d& p : pts) p = Eigen::Vector2d(u(rng), u(rng));
    // Skip the rare sliver CGAL's wrapper refuses (area below its threshold).
    try {
      (void)reachability::ConvexPolygon::from_points(pts);
    } catch (const std::invalid_argument&) {
      continue;
    }
    expect_same_hull(pts, "random");
  }
}

TEST(SupportHull, DegeneratePointSetsGiveCgalsHull) {
  // Repeated corners, points on the edges, an exactly collinear run and two feet side by side
  // (their front and back edges collinear), the same rotated (nearly collinear corners).
  const std::vector<Eigen::Vector2d> repeated = {{0, 0}, {1, 0}, {1, 1}, {0, 1},
                                                 {0, 0}, {1, 1}, {1, 0}, {0, 1}};
  expect_same_hull(repeated, "repeated");
  const std::vector<Eigen::Vector2d> on_edges = {{0, 0},   {0.5, 0}, {1, 0},   {1, 0.25}, {1, 1},
                                                 {0.5, 1}, {0, 1},   {0, 0.5}, {0.5, 0.5}};
  expect_same_hull(on_edges, "on edges");
  const std::vector<Eigen::Vector2d> run = {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {3, 0}, {1.5, 1.5}};
  expect_same_hull(run, "collinear run");
  for (double yaw : {0.0, 0.3, -1.1, 1e-9}) {
    std::vector<Eigen::Vector2d> feet;
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(yaw).toRotationMatrix();
    for (double y0 : {0.125, -0.125}) {
      for (const Eigen::Vector2d& c : {Eigen::Vector2d(-0.1, -0.05), Eigen::Vector2d(0.15, -0.05),
                                       Eigen::Vector2d(0.15, 0.05), Eigen::Vector2d(-0.1, 0.05)})
        feet.push_back(R * (Eigen::Vector2d(0.0, y0) + c));
    }
    expect_same_hull(feet, "feet side by side");
  }
  FixedPolygon p;
  const std::vector<Eigen::Vector2d> line = {{0, 0}, {1, 1}, {2, 2}};
  EXPECT_FALSE(p.set_hull(line.data(), 3));
  EXPECT_EQ(p.size(), 0);
  EXPECT_FALSE(p.set_hull(repeated.data(), 2));
}

TEST(SupportHull, SplitEqualsTheConvexPolygonSplitAndAllocatesNothing) {
  // The adapter's observations: both feet (shifted, yawed) or one; the VRP inside, near and far
  // outside the support; the margin of the robot and 0.
  const dynamics::RobotDescription robot = dynamics::escher_like();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  FixedPolygon support;
  long allocations = 0;
  for (int trial = 0; trial < 300; ++trial) {
    dynamics::WalkingObservation obs;
    obs.left_foot.position = Eigen::Vector3d(0.3 * u(rng), 0.125 + 0.05 * u(rng), 0.0);
    obs.right_foot.position = Eigen::Vector3d(0.3 * u(rng), -0.125 + 0.05 * u(rng), 0.0);
    obs.left_foot.yaw = 0.4 * u(rng);
    obs.right_foot.yaw = trial % 3 == 0 ? obs.left_foot.yaw : 0.4 * u(rng);
    obs.left_contact = trial % 5 != 1;
    obs.right_contact = trial % 5 != 2;
    const reachability::ConvexPolygon ref = observed_support(robot, obs);
    const long before = g_allocations.load();
    observed_support(robot, obs, support);
    allocations += g_allocations.load() - before;
    ASSERT_EQ(support.size(), ref.num_edges());
    for (int k = 0; k < support.size(); ++k)
      EXPECT_EQ(support.vertex(k), ref.vertices()[static_cast<std::size_t>(k)]);
    for (double margin : {0.0, 0.10}) {
      const Eigen::Vector2d vrp(0.5 * u(rng), 0.4 * u(rng));
      const CopCmpSplit a = split_vrp(vrp, ref, margin);
      const long b0 = g_allocations.load();
      const CopCmpSplit b = split_vrp(vrp, support, margin);
      allocations += g_allocations.load() - b0;
      EXPECT_EQ(a.cop, b.cop) << trial;
      EXPECT_EQ(a.cmp, b.cmp) << trial;
      EXPECT_EQ(a.cmp_outside_support, b.cmp_outside_support) << trial;
    }
  }
  if (FMPC_COUNT_ALLOCATIONS) {
    EXPECT_EQ(allocations, 0);
  }
  dynamics::WalkingObservation none;
  none.left_contact = none.right_contact = false;
  EXPECT_THROW(observed_support(robot, none, support), std::invalid_argument);
  EXPECT_THROW(split_vrp(Eigen::Vector2d(0, 0), support, -0.1), std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::mpc
