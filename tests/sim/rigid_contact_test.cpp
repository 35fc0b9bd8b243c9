// Compliant contact model and solid terrain: closed forms and finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "fmpc/reachability/terrain.hpp"
#include "fmpc/sim/contact.hpp"
#include "fmpc/sim/contact_terrain.hpp"

namespace {

using fmpc::sim::contact_force;
using fmpc::sim::ContactParameters;
using fmpc::sim::ContactTerrain;
using fmpc::sim::TerrainContact;

TEST(RigidContact, HuntCrossleyNormalForceMatchesClosedForm) {
  ContactParameters p;
  p.stiffness = 3.0e5;
  p.exponent = 1.5;
  p.dissipation = 2.0;
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const double depth = 2e-3;
  const Eigen::Vector3d vel(0.0, 0.0, -0.1);  // moving into the ground at 0.1 m/s
  const auto f = contact_force(p, depth, n, vel, false);
  const double expected = 3.0e5 * std::pow(2e-3, 1.5) * (1.0 + 2.0 * 0.1);
  EXPECT_NEAR(f.normal_force, expected, 1e-12 * expected);
  EXPECT_NEAR(f.force.z(), expected, 1e-12 * expected);
  EXPECT_EQ(f.force.x(), 0.0);
  // Out of contact, and separating faster than 1/d: no pull.
  EXPECT_EQ(contact_force(p, -1e-3, n, vel, false).normal_force, 0.0);
  EXPECT_EQ(contact_force(p, depth, n, Eigen::Vector3d(0, 0, 0.6), false).normal_force, 0.0);
}

TEST(RigidContact, FrictionOpposesSlipAndStaysBelowCoulombBound) {
  ContactParameters p;
  p.friction = 0.7;
  p.slip_velocity = 0.01;
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d slip(0.3, -0.4, 0.0);
  const auto f = contact_force(p, 1e-3, n, slip, false);
  const Eigen::Vector3d ft(f.force.x(), f.force.y(), 0.0);
  EXPECT_LT(ft.dot(slip), 0.0);
  EXPECT_NEAR(ft.normalized().dot(-slip.normalized()), 1.0, 1e-12);
  EXPECT_LT(ft.norm(), p.friction * f.normal_force);
  // At |v_t| = 0.5 m/s >> ε the regularized law is within 0.03 % of Coulomb's.
  EXPECT_GT(ft.norm(), 0.9997 * p.friction * f.normal_force);
}

TEST(RigidContact, DerivativesMatchFiniteDifferences) {
  ContactParameters p;
  p.stiffness = 1.0e6;
  p.dissipation = 5.0;
  p.friction = 0.9;
  p.slip_velocity = 0.05;
  // A tilted plane through the origin; the depth of a point x is −n·x.
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.1, 1.0).normalized();
  const Eigen::Vector3d x0 = -1.5e-3 * n + Eigen::Vector3d(0.01, 0.02, 0.0);
  const Eigen::Vector3d v0(0.03, -0.02, -0.05);
  auto force = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& v) {
    return contact_force(p, -n.dot(x), n, v, false).force;
  };
  const auto f = contact_force(p, -n.dot(x0), n, v0, true);
  const double hx = 1e-8, hv = 1e-7;
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(j);
    const Eigen::Vector3d dfx = (force(x0 + hx * e, v0) - force(x0 - hx * e, v0)) / (2 * hx);
    const Eigen::Vector3d dfv = (force(x0, v0 + hv * e) - force(x0, v0 - hv * e)) / (2 * hv);
    EXPECT_LT((dfx - f.d_position.col(j)).norm(), 1e-6 * f.d_position.norm()) << j;
    EXPECT_LT((dfv - f.d_velocity.col(j)).norm(), 1e-6 * f.d_velocity.norm()) << j;
  }
}

TEST(RigidContact, BadParametersAreRefusedWithTheField) {
  ContactParameters p;
  p.exponent = 0.5;
  try {
    p.validate();
    FAIL() << "accepted exponent 0.5";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("contact.exponent"), std::string::npos) << e.what();
  }
  p = ContactParameters{};
  p.slip_velocity = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(RigidTerrain, PlaneAndBoxReturnDeepestPenetrationAndFaceNormal) {
  ContactTerrain t = ContactTerrain::flat(0.0);
  t.add(fmpc::sim::Box{Eigen::Vector3d(1.0, 0.0, 0.05), Eigen::Vector3d(0.2, 0.3, 0.1), 0.0});
  TerrainContact c;
  ASSERT_TRUE(t.query(Eigen::Vector3d(3.0, 0.0, -0.01), c));
  EXPECT_NEAR(c.depth, 0.01, 1e-15);
  EXPECT_EQ(c.normal, Eigen::Vector3d::UnitZ());
  EXPECT_FALSE(t.query(Eigen::Vector3d(3.0, 0.0, 0.01), c));
  // On the box top (z = 0.15), 2 mm in.
  ASSERT_TRUE(t.query(Eigen::Vector3d(1.05, 0.1, 0.148), c));
  EXPECT_NEAR(c.depth, 0.002, 1e-12);
  EXPECT_EQ(c.normal, Eigen::Vector3d::UnitZ());
  // Against the box's −x face (x = 0.8), 1 mm in, above the ground.
  ASSERT_TRUE(t.query(Eigen::Vector3d(0.801, 0.0, 0.1), c));
  EXPECT_NEAR(c.depth, 0.001, 1e-12);
  EXPECT_NEAR((c.normal - Eigen::Vector3d(-1, 0, 0)).norm(), 0.0, 1e-15);
}

TEST(RigidTerrain, YawedBoxNormalIsRotated) {
  ContactTerrain t;
  const double yaw = 0.5;
  t.add(fmpc::sim::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, 0.1, 1.0), yaw});
  TerrainContact c;
  // 1 cm inside the +y face along its normal.
  const Eigen::Vector3d ny(-std::sin(yaw), std::cos(yaw), 0.0);
  ASSERT_TRUE(t.query(0.09 * ny, c));
  EXPECT_NEAR(c.depth, 0.01, 1e-12);
  EXPECT_NEAR((c.normal - ny).norm(), 0.0, 1e-12);
}

TEST(RigidTerrain, StairsAndCinderBlocksMatchThePlannerTerrainHeights) {
  fmpc::reachability::StairsSpec stairs;
  fmpc::reachability::CinderBlockSpec blocks;
  const std::pair<ContactTerrain, fmpc::reachability::Terrain> cases[] = {
      {ContactTerrain::stairs(stairs), fmpc::reachability::stairs(stairs)},
      {ContactTerrain::cinder_blocks(blocks), fmpc::reachability::cinder_blocks(blocks)}};
  for (const auto& [solid, regions] : cases) {
    int checked = 0;
    for (double x = -0.4; x < 5.0; x += 0.0137) {
      const auto h = regions.height_at(Eigen::Vector2d(x, 0.1));
      if (!h) continue;
      TerrainContact c;
      // 1 mm below the surface: inside, with an upward normal unless near a riser.
      ASSERT_TRUE(solid.query(Eigen::Vector3d(x, 0.1, *h - 1e-3), c)) << x;
      EXPECT_LE(c.depth, 1e-3 + 1e-12) << x;
      TerrainContact above;
      EXPECT_FALSE(solid.query(Eigen::Vector3d(x, 0.1, *h + 1e-3), above)) << x;
      ++checked;
    }
    EXPECT_GT(checked, 100);
  }
  // The rise is the 0.19685 m of Figure 5.12.
  TerrainContact c;
  ASSERT_TRUE(ContactTerrain::stairs(stairs).query(
      Eigen::Vector3d(stairs.x_start + 0.5 * stairs.tread, 0.0, 0.19685 - 1e-4), c));
  EXPECT_NEAR(c.depth, 1e-4, 1e-12);
}

}  // namespace
