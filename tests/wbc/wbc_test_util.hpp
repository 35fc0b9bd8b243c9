#pragma once
// Shared helpers for the whole-body QP tests: the Atlas-like robot (loaded once per test suite)
// standing on flat ground, a standard set of tasks for one tick, and foot poses.
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <string>

#include <Eigen/Core>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/wbc/whole_body.hpp"

namespace fmpc::wbc::testing {

inline std::string atlas_urdf() { return std::string(FMPC_SOURCE_DIR) + "/data/robots/atlas.urdf"; }

/// A fixture whose tests share the Atlas-like model, loaded once for the suite (`model_`).
class AtlasModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = std::make_unique<dynamics::Model>(dynamics::load_urdf(atlas_urdf()));
  }
  static void TearDownTestSuite() { model_.reset(); }
  static inline std::unique_ptr<dynamics::Model> model_;
};

/// A foot pose: sole position and yaw.
inline dynamics::FootPose foot_pose(double x, double y, double z, double yaw) {
  dynamics::FootPose p;
  p.position = Eigen::Vector3d(x, y, z);
  p.yaw = yaw;
  return p;
}

/// Bent-knee standing posture (the stand_atlas.yaml one): flat soles, the base lifted so that
/// both soles touch z = 0.
inline Eigen::VectorXd standing_q(const dynamics::Model& m, double knee = 0.6) {
  Eigen::VectorXd q = m.neutral();
  for (const char* s : {"l", "r"}) {
    const std::string p = s;
    q[7 + m.joint_index(p + "_leg_hpy")] = -0.5 * knee;
    q[7 + m.joint_index(p + "_leg_kny")] = knee;
    q[7 + m.joint_index(p + "_leg_aky")] = -0.5 * knee;
  }
  q[7 + m.joint_index("l_arm_shx")] = -1.2;
  q[7 + m.joint_index("r_arm_shx")] = 1.2;
  dynamics::Data d(m);
  dynamics::forward_kinematics(m, d, q);
  q[2] -= dynamics::frame_placement(m, d, m.frame_id("l_sole")).p.z();
  return q;
}

/// Seeded perturbation of a configuration (joints by up to `dq`, base attitude kept) and a
/// random velocity of size `dv`.
inline void perturb(const dynamics::Model& m, std::mt19937& rng, double dq, double dv,
                    Eigen::VectorXd& q, Eigen::VectorXd& v) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int j = 0; j < m.njoints(); ++j) {
    q[7 + j] = std::clamp(q[7 + j] + dq * u(rng), m.lower_limit[j] + 0.05, m.upper_limit[j] - 0.05);
  }
  v.resize(m.nv);
  for (int k = 0; k < m.nv; ++k) v[k] = dv * u(rng);
}

/// Which feet carry the robot in a test tick.
struct TickSpec {
  ContactMode left = ContactMode::flat;
  ContactMode right = ContactMode::flat;
  Eigen::Vector3d com_acc = Eigen::Vector3d::Zero();
  Eigen::Vector3d momentum_weight = Eigen::Vector3d(1.0, 1.0, 1.0);
  bool privileged = false;
  double swing_alpha = 1.0;
};

/// A standard tick: momentum rate, contact feet held (zero acceleration), a swinging foot
/// decelerated, pelvis and chest orientation damped, posture of the arms, back and neck.
inline void add_standard_tasks(WholeBodyQp& qp, const TickSpec& s, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& v) {
  const dynamics::Model& m = qp.model();
  qp.set_contact(dynamics::Side::left, s.left);
  qp.set_contact(dynamics::Side::right, s.right);
  qp.add_linear_momentum_task(s.com_acc, s.momentum_weight);
  Eigen::Matrix<double, 6, 1> zero = Eigen::Matrix<double, 6, 1>::Zero();
  for (dynamics::Side side : {dynamics::Side::left, dynamics::Side::right}) {
    const ContactMode mode = side == dynamics::Side::left ? s.left : s.right;
    const int frame = qp.foot(side).sole_frame;
    if (mode == ContactMode::flat) {
      qp.add_frame_task(frame, zero, Eigen::Matrix<double, 6, 1>::Constant(100.0));
    } else if (mode == ContactMode::none) {
      qp.add_frame_task(frame, Eigen::Matrix<double, 6, 1>(0.0, 0.0, 0.5, 0.0, 0.0, 0.0),
                        Eigen::Matrix<double, 6, 1>::Constant(10.0), s.swing_alpha);
    } else {
      // Toe-off: hold the toe line's linear motion and the foot's roll and yaw.
      Eigen::Matrix<double, 5, 6> axes = Eigen::Matrix<double, 5, 6>::Zero();
      axes(0, 0) = axes(1, 1) = axes(2, 2) = 1.0;
      axes(3, 3) = 1.0;
      axes(4, 5) = 1.0;
      qp.add_frame_task(m.frame_id(side == dynamics::Side::left ? "l_toe" : "r_toe"), axes,
                        Eigen::VectorXd::Zero(5), Eigen::VectorXd::Constant(5, 100.0));
    }
  }
  Eigen::Matrix<double, 3, 6> ang = Eigen::Matrix<double, 3, 6>::Zero();
  ang.rightCols<3>().setIdentity();
  qp.add_frame_task(m.frame_id("pelvis"), ang, Eigen::Vector3d::Zero(),
                    Eigen::Vector3d::Constant(5.0));
  qp.add_frame_task(m.frame_id("torso"), ang, Eigen::Vector3d::Zero(),
                    Eigen::Vector3d::Constant(2.0));
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(m.njoints());
  Eigen::VectorXd w = Eigen::VectorXd::Zero(m.njoints());
  for (int j = 0; j < m.njoints(); ++j) {
    const std::string& name = m.joint_names[static_cast<std::size_t>(j + 1)];
    if (name.find("_arm_") != std::string::npos || name.find("neck") != std::string::npos) {
      w[j] = 1.0;
      acc[j] = -10.0 * v[6 + j];
    }
  }
  qp.set_joint_task(acc, w);
  if (s.privileged) {
    Eigen::VectorXd vp = Eigen::VectorXd::Zero(m.nv);
    for (const char* side : {"l", "r"}) {
      const int k = m.joint_index(std::string(side) + "_leg_kny");
      vp[6 + k] = 50.0 * (0.1 - q[7 + k]) - 10.0 * v[6 + k];
    }
    qp.set_privileged(vp);
  }
}

}  // namespace fmpc::wbc::testing
