// The URDF humanoids agree with the reduced-order descriptions data/robots/*.yaml: mass, leg
// segment lengths, hip width, sole extents and toe point, and a nominal CoM height reachable
// by a moderate knee bend with the soles flat.
#include <cmath>

#include <gtest/gtest.h>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/experiments/plan_io.hpp"
#include "rigid_test_util.hpp"

namespace fd = fmpc::dynamics;

namespace {

class RigidRobots : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    model = fd::load_urdf(fd::testing::robot_urdf(GetParam()));
    robot = fmpc::experiments::load_robot(std::string(FMPC_SOURCE_DIR) + "/data/robots/" +
                                          GetParam() + ".yaml")
                .robot;
  }
  Eigen::Vector3d joint_origin(const fd::Data& d, const char* joint) const {
    return d.oMi[static_cast<std::size_t>(model.joint_index(joint) + 1)].p;
  }
  Eigen::Vector3d frame(const fd::Data& d, const char* name) const {
    return fd::frame_placement(model, d, model.frame_id(name)).p;
  }
  fd::Model model;
  fd::RobotDescription robot;
};

}  // namespace

TEST_P(RigidRobots, MassMatchesDescription) {
  EXPECT_NEAR(model.total_mass(), robot.mass, 1e-9);
  EXPECT_EQ(model.njoints(), 30);
}

TEST_P(RigidRobots, LegGeometryMatchesDescription) {
  fd::Data d(model);
  fd::forward_kinematics(model, d, model.neutral());
  for (const char* side : {"l", "r"}) {
    const std::string s(side);
    const Eigen::Vector3d hip = joint_origin(d, (s + "_leg_hpy").c_str());
    const Eigen::Vector3d knee = joint_origin(d, (s + "_leg_kny").c_str());
    const Eigen::Vector3d ankle = joint_origin(d, (s + "_leg_aky").c_str());
    const Eigen::Vector3d sole = frame(d, (s + "_sole").c_str());
    if (robot.has_leg_geometry()) {
      EXPECT_NEAR((knee - hip).norm(), robot.thigh_length, 1e-12);
      EXPECT_NEAR((ankle - knee).norm(), robot.shank_length, 1e-12);
      EXPECT_NEAR(ankle.z() - sole.z(), robot.ankle_height, 1e-12);
      EXPECT_NEAR(std::abs(hip.y()), robot.hip_half_width, 1e-12);
    }
    // Straight leg: the ankle is directly below the hip, the sole below the ankle.
    EXPECT_NEAR((ankle - hip).head<2>().norm(), 0.0, 1e-12);
    EXPECT_NEAR((sole - ankle).head<2>().norm(), 0.0, 1e-12);
  }
}

TEST_P(RigidRobots, SoleCornersAndToeMatchDescription) {
  fd::Data d(model);
  fd::forward_kinematics(model, d, model.neutral());
  for (const char* side : {"l", "r"}) {
    const std::string s(side);
    const Eigen::Vector3d sole = frame(d, (s + "_sole").c_str());
    const Eigen::Vector3d fl = frame(d, (s + "_sole_fl").c_str()) - sole;
    const Eigen::Vector3d fr = frame(d, (s + "_sole_fr").c_str()) - sole;
    const Eigen::Vector3d rl = frame(d, (s + "_sole_rl").c_str()) - sole;
    const Eigen::Vector3d rr = frame(d, (s + "_sole_rr").c_str()) - sole;
    const Eigen::Vector3d toe = frame(d, (s + "_toe").c_str()) - sole;
    EXPECT_NEAR(fl.x(), robot.sole_x_max, 1e-12);
    EXPECT_NEAR(fr.x(), robot.sole_x_max, 1e-12);
    EXPECT_NEAR(rl.x(), robot.sole_x_min, 1e-12);
    EXPECT_NEAR(rr.x(), robot.sole_x_min, 1e-12);
    EXPECT_NEAR(fl.y(), robot.sole_y_max, 1e-12);
    EXPECT_NEAR(rl.y(), robot.sole_y_max, 1e-12);
    EXPECT_NEAR(fr.y(), robot.sole_y_min, 1e-12);
    EXPECT_NEAR(rr.y(), robot.sole_y_min, 1e-12);
    for (const Eigen::Vector3d& c : {fl, fr, rl, rr, toe}) EXPECT_NEAR(c.z(), 0.0, 1e-12);
    EXPECT_NEAR(toe.x(), robot.sole_x_max, 1e-12);
    EXPECT_NEAR(toe.y(), 0.0, 1e-12);
    EXPECT_NEAR(fl.x() - rl.x(), robot.foot_length, 0.01);
    EXPECT_NEAR(fl.y() - fr.y(), robot.foot_width, 0.01);
  }
}

TEST_P(RigidRobots, NominalComHeightReachedByModerateKneeBend) {
  // Crouch with flat soles: hip pitch -t, knee 2t, ankle pitch -t keeps the shank and thigh
  // symmetric about the vertical, the pelvis lowered by the leg geometry; bisection on t for the
  // CoM height above the soles equal to the description's nominal height.
  fd::Data d(model);
  auto com_height = [&](double t) {
    Eigen::VectorXd q = model.neutral();
    for (const char* side : {"l", "r"}) {
      const std::string s(side);
      q[7 + model.joint_index(s + "_leg_hpy")] = -t;
      q[7 + model.joint_index(s + "_leg_kny")] = 2 * t;
      q[7 + model.joint_index(s + "_leg_aky")] = -t;
    }
    // Put the soles back on z = 0.
    fd::forward_kinematics(model, d, q);
    q[2] -= frame(d, "l_sole").z();
    fd::forward_kinematics(model, d, q);
    EXPECT_NEAR(frame(d, "r_sole").z(), 0.0, 1e-12);
    return fd::center_of_mass(model, d).z();
  };
  const double straight = com_height(0.0);
  EXPECT_GT(straight, robot.com_height);
  EXPECT_LT(straight, robot.com_height + 0.1);
  double lo = 0.0, hi = 0.8;
  ASSERT_LT(com_height(hi), robot.com_height);
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (com_height(mid) > robot.com_height ? lo : hi) = mid;
  }
  EXPECT_NEAR(com_height(lo), robot.com_height, 1e-9);
  EXPECT_LT(2 * lo, 1.2) << "knee bend for the nominal CoM height";
  EXPECT_LE(2 * lo, model.upper_limit[model.joint_index("l_leg_kny")]);
}

INSTANTIATE_TEST_SUITE_P(Robots, RigidRobots, ::testing::Values("atlas", "escher"));
