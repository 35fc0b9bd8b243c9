// Cross-validation of the rigid-body algorithms against MuJoCo 2.2.2 and DART 6.12 on the same
// robots (MuJoCo from MJCF written from the loaded numbers, DART from the URDF file). The peers
// convert their free-joint conventions to fmpc's (dynamics_peers.hpp).
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/experiments/dynamics_peers.hpp"
#include "rigid_test_util.hpp"

namespace fd = fmpc::dynamics;
namespace fp = fmpc::experiments::peers;
using fd::testing::rel_err;

namespace {

struct Case {
  const char* robot;
  const char* engine;
};

class RigidPeers : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    const Case c = GetParam();
    const std::string path = fd::testing::robot_urdf(c.robot);
    model = fd::load_urdf(path);
    if (std::string(c.engine) == "mujoco") {
      if (!fp::have_mujoco()) GTEST_SKIP() << "MuJoCo not found at configure time (libmujoco-dev)";
      peer = fp::make_mujoco_peer(model);
    } else {
      if (!fp::have_dart())
        GTEST_SKIP() << "DART not found at configure time (libdart-utils-urdf-dev)";
      peer = fp::make_dart_peer(path, model);
    }
  }
  fd::Model model;
  std::unique_ptr<fp::DynamicsPeer> peer;
};

constexpr double kTol = 1e-9;

}  // namespace

TEST_P(RigidPeers, MassMatrixAgrees) {
  fd::Data data(model);
  std::mt19937 rng(21);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::VectorXd q = fd::testing::random_q(model, rng);
    const Eigen::MatrixXd M = fd::crba(model, data, q);
    EXPECT_LT(rel_err(M, peer->mass_matrix(q)), kTol);
  }
}

TEST_P(RigidPeers, BiasForcesAgree) {
  fd::Data data(model);
  std::mt19937 rng(22);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::VectorXd q = fd::testing::random_q(model, rng);
    const Eigen::VectorXd v = fd::testing::random_v(model, rng, 2.0);
    const Eigen::VectorXd b = fd::nonlinear_effects(model, data, q, v);
    EXPECT_LT(rel_err(b, peer->bias(q, v)), kTol);
  }
}

TEST_P(RigidPeers, InverseDynamicsAgrees) {
  fd::Data data(model);
  std::mt19937 rng(23);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::VectorXd q = fd::testing::random_q(model, rng);
    const Eigen::VectorXd v = fd::testing::random_v(model, rng, 2.0);
    const Eigen::VectorXd a = fd::testing::random_v(model, rng, 4.0);
    const Eigen::VectorXd tau = fd::rnea(model, data, q, v, a);
    EXPECT_LT(rel_err(tau, peer->inverse_dynamics(q, v, a)), kTol);
  }
}

TEST_P(RigidPeers, ForwardDynamicsAgrees) {
  fd::Data data(model);
  std::mt19937 rng(24);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::VectorXd q = fd::testing::random_q(model, rng);
    const Eigen::VectorXd v = fd::testing::random_v(model, rng, 2.0);
    Eigen::VectorXd tau = fd::testing::random_v(model, rng, 50.0);
    tau.head<6>().setZero();  // a free robot: nothing pushes on the base
    const Eigen::VectorXd a = fd::aba(model, data, q, v, tau);
    EXPECT_LT(rel_err(a, peer->forward_dynamics(q, v, tau)), kTol);
  }
}

TEST_P(RigidPeers, CentroidalMomentumAgrees) {
  fd::Data data(model);
  std::mt19937 rng(25);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::VectorXd q = fd::testing::random_q(model, rng);
    const Eigen::VectorXd v = fd::testing::random_v(model, rng, 2.0);
    fd::centroidal(model, data, q, v);
    const fd::Vector6 h = peer->centroidal_momentum(q, v);
    EXPECT_LT(rel_err(data.hg, h), kTol) << data.hg.transpose() << "\n" << h.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Engines, RigidPeers,
                         ::testing::Values(Case{"atlas", "mujoco"}, Case{"escher", "mujoco"},
                                           Case{"atlas", "dart"}, Case{"escher", "dart"}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.robot) + "_" + info.param.engine;
                         });
