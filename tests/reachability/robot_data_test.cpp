// The reduced-order robot descriptions in data/robots/ are consistent with the reachability
// geometry: the reach limits admit a two-circle lens, the sole extents match the foot size and
// the support polygon of a flat foot has the sole's area.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "fmpc/reachability/support.hpp"
#include "fmpc/reachability/two_circle.hpp"

namespace fr = fmpc::reachability;

namespace {

void check_robot(const std::string& file) {
  const YAML::Node robot = YAML::LoadFile(std::string(FMPC_SOURCE_DIR) + "/data/robots/" + file);
  const YAML::Node reach = robot["reach"];
  const fr::ReachLimits lim{reach["x"][0].as<double>(), reach["x"][1].as<double>(),
                            reach["y"][0].as<double>(), reach["y"][1].as<double>()};
  EXPECT_NO_THROW(fr::two_circle_reach(lim)) << file;
  EXPECT_NO_THROW(fr::two_circle_reach(lim.mirrored())) << file;
  const YAML::Node foot = robot["foot"];
  const fr::FootShape sole{foot["sole_x"][0].as<double>(), foot["sole_x"][1].as<double>(),
                           foot["sole_y"][0].as<double>(), foot["sole_y"][1].as<double>()};
  EXPECT_NEAR(sole.x_max - sole.x_min, foot["length"].as<double>(), 1.5e-3) << file;
  EXPECT_NEAR(sole.y_max - sole.y_min, foot["width"].as<double>(), 1e-12) << file;
  EXPECT_NEAR(foot["toe_point"][0].as<double>(), sole.toe_point().x(), 1e-12) << file;
  const fr::ConvexPolygon sp = fr::support_polygon({{{}, sole, fr::ContactMode::flat}});
  EXPECT_NEAR(sp.area(), (sole.x_max - sole.x_min) * (sole.y_max - sole.y_min), 1e-12) << file;
  EXPECT_GT(robot["mass"].as<double>(), 0.0) << file;
  EXPECT_GT(robot["cmp"]["max_outside_support"].as<double>(), 0.0) << file;
}

}  // namespace

TEST(RobotData, EscherDescriptionIsConsistent) { check_robot("escher.yaml"); }

TEST(RobotData, AtlasDescriptionIsConsistent) { check_robot("atlas.yaml"); }
