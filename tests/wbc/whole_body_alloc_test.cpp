// Heap allocations of the whole-body QP per tick once the contact mode and the task rows are
// the same as at the previous tick (counter of tests/support/allocation_counter.hpp).
#include <gtest/gtest.h>

#include <string>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/wbc/whole_body.hpp"
#include "support/allocation_counter.hpp"
#include "wbc/wbc_test_util.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fw = fmpc::wbc;

TEST(WholeBodyQpAlloc, SteadyTicksDoNotAllocate) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  const fd::Model m = fd::load_urdf(fw::testing::atlas_urdf());
  fw::WholeBodyQp qp(m);
  const Eigen::VectorXd q = fw::testing::standing_q(m);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv);
  // Every input is an lvalue of the parameter's type, made before counting.
  const Eigen::Matrix<double, 6, 1> zero6 = Eigen::Matrix<double, 6, 1>::Zero();
  const Eigen::Matrix<double, 6, 1> w6 = Eigen::Matrix<double, 6, 1>::Constant(100.0);
  Eigen::MatrixXd ang = Eigen::MatrixXd::Zero(3, 6);
  ang.rightCols<3>().setIdentity();
  const Eigen::VectorXd zero3 = Eigen::VectorXd::Zero(3), w3 = Eigen::VectorXd::Constant(3, 5.0);
  const Eigen::VectorXd acc = Eigen::VectorXd::Zero(m.njoints());
  Eigen::VectorXd w = Eigen::VectorXd::Zero(m.njoints());
  for (int j = 0; j < m.njoints(); ++j) {
    w[j] = m.joint_names[static_cast<std::size_t>(j + 1)].find("_arm_") != std::string::npos;
  }
  const Eigen::VectorXd vp = Eigen::VectorXd::Constant(m.nv, 0.1);
  const int pelvis = m.frame_id("pelvis");
  const Eigen::Vector3d cdd(0.2, 0.1, 0.0), wm(1.0, 1.0, 0.0);
  long counted = 0;
  for (int tick = 0; tick < 10; ++tick) {
    v[6 + tick] = 0.01 * tick;  // a new state every tick
    const long before = g_allocations.load();
    qp.update_state(q, v);
    qp.set_contact(fd::Side::left, fw::ContactMode::flat);
    qp.set_contact(fd::Side::right, fw::ContactMode::flat);
    qp.add_linear_momentum_task(cdd, wm);
    qp.add_frame_task(qp.foot(fd::Side::left).sole_frame, zero6, w6);
    qp.add_frame_task(qp.foot(fd::Side::right).sole_frame, zero6, w6);
    qp.add_frame_task(pelvis, ang, zero3, w3);
    qp.set_joint_task(acc, w);
    qp.set_privileged(vp);
    const fw::WbcSolution& s = qp.solve();
    ASSERT_EQ(s.status, fw::WbcStatus::solved);
    if (tick >= 2) counted += g_allocations.load() - before;
  }
  EXPECT_EQ(counted, 0);
}

}  // namespace
