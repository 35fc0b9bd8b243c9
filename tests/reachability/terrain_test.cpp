// Terrain regions and the height under a point, against the stair and cinder-block geometry
// written out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "fmpc/reachability/terrain.hpp"

namespace fr = fmpc::reachability;

TEST(Terrain, FlatGroundHeightAndEdges) {
  const fr::Terrain t = fr::flat_ground(-1.0, 3.0, -1.0, 1.0, 0.02);
  ASSERT_TRUE(t.height_at({0.5, 0.2}).has_value());
  EXPECT_DOUBLE_EQ(*t.height_at({0.5, 0.2}), 0.02);
  EXPECT_FALSE(t.height_at({3.5, 0.0}).has_value());
  EXPECT_TRUE(t.height_at({3.0, 1.0}).has_value());  // on the boundary
}

TEST(Terrain, StairsRiseByTheAdaHeightPerTread) {
  fr::StairsSpec spec;  // x_start 0.5, tread 0.28, rise 0.19685, 4 up, 0.6 landing, 4 down
  const fr::Terrain t = fr::stairs(spec);
  EXPECT_EQ(t.regions().size(), 1u + 4u + 1u + 4u + 1u);
  EXPECT_DOUBLE_EQ(*t.height_at({0.0, 0.0}), 0.0);
  for (int k = 1; k <= 4; ++k) {
    const double x = 0.5 + (k - 0.5) * 0.28;  // middle of tread k
    EXPECT_NEAR(*t.height_at({x, 0.3}), k * 0.19685, 1e-15) << "tread " << k;
  }
  const double landing_mid = 0.5 + 4 * 0.28 + 0.3;
  EXPECT_NEAR(*t.height_at({landing_mid, 0.0}), 4 * 0.19685, 1e-15);
  for (int k = 1; k <= 4; ++k) {
    const double x = 0.5 + 4 * 0.28 + 0.6 + (k - 0.5) * 0.28;
    EXPECT_NEAR(*t.height_at({x, -0.3}), (4 - k) * 0.19685, 1e-15) << "down tread " << k;
  }
  // A riser edge belongs to both treads; the surface under it is the upper one.
  EXPECT_NEAR(*t.height_at({0.5 + 0.28, 0.0}), 2 * 0.19685, 1e-15);
  EXPECT_FALSE(t.height_at({1.0, 0.8}).has_value());  // beside the stairs
}

TEST(Terrain, CinderBlocksFollowTheDissertationCourse) {
  const fr::Terrain t = fr::cinder_blocks({});
  // Up 0.075, 0.075, 0.15, down 0.075, 0.075, 0.15: tiers at these heights, 0.4 m each.
  const double heights[] = {0.075, 0.15, 0.30, 0.225, 0.15};
  for (int k = 0; k < 5; ++k)
    EXPECT_NEAR(*t.height_at({0.5 + 0.4 * k + 0.2, 0.0}), heights[k], 1e-15) << "block " << k;
  EXPECT_NEAR(*t.height_at({0.5 + 2.0 + 0.5, 0.0}), 0.0, 1e-15);  // back on the ground
  EXPECT_NEAR(*t.height_at({0.0, 0.0}), 0.0, 1e-15);
  EXPECT_EQ(*t.region_at({0.5 + 0.4 * 2 + 0.2, 0.0}), 3);
}

TEST(Terrain, TiltedRegionAndOverlapTakeTheHigherSurface) {
  const double slope = 0.2;  // rad, rising along +x
  const fr::ConvexPolygon fp = fr::ConvexPolygon::rectangle(0.0, 1.0, -0.5, 0.5);
  const fr::PlanarRegion ramp =
      fr::PlanarRegion::tilted(fp, {0.0, 0.0, 0.1}, {-std::sin(slope), 0.0, std::cos(slope)});
  EXPECT_NEAR(ramp.height_at({0.7, 0.3}), 0.1 + 0.7 * std::tan(slope), 1e-15);
  EXPECT_NEAR(ramp.normal().x(), -std::sin(slope), 1e-15);
  EXPECT_NEAR(ramp.normal().z(), std::cos(slope), 1e-15);
  fr::Terrain t = fr::flat_ground(-1.0, 2.0, -1.0, 1.0);
  t.add(ramp);
  EXPECT_NEAR(*t.height_at({0.7, 0.3}), 0.1 + 0.7 * std::tan(slope), 1e-15);
  EXPECT_NEAR(*t.height_at({1.5, 0.3}), 0.0, 1e-15);
  EXPECT_THROW(fr::PlanarRegion::tilted(fp, {0, 0, 0}, {1, 0, 0}), std::invalid_argument);
  fr::StairsSpec bad;
  bad.rise = -0.1;
  EXPECT_THROW(fr::stairs(bad), std::invalid_argument);
}
