// The privileged-configuration term of 5.9-5.10: its projector N = I − J⁺J, computed from a
// column-pivoted QR of J_taskᵀ, equals the SVD null-space projector (also at straight knees,
// where J_task loses rank), and adding the term leaves the higher tasks' rows unchanged.
#include <gtest/gtest.h>

#include <Eigen/SVD>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/wbc/whole_body.hpp"
#include "wbc/wbc_test_util.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fw = fmpc::wbc;
using fw::ContactMode;
using fw::testing::TickSpec;

// V₂V₂ᵀ for the right singular vectors with σ ≤ tol σ_max.
Eigen::MatrixXd svd_null_projector(const Eigen::MatrixXd& J, double tol, int& rank) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  rank = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) rank += s[i] > tol * s[0];
  const Eigen::MatrixXd V2 = svd.matrixV().rightCols(J.cols() - rank);
  return V2 * V2.transpose();
}

class NullSpaceTest : public ::testing::TestWithParam<double> {};

TEST_P(NullSpaceTest, ProjectorEqualsTheSvdNullSpace) {
  const double knee = GetParam();
  const fd::Model m = fd::load_urdf(fw::testing::atlas_urdf());
  for (ContactMode right : {ContactMode::flat, ContactMode::none}) {
    fw::WholeBodyQp qp(m);
    const Eigen::VectorXd q = fw::testing::standing_q(m, knee);
    const Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv);
    qp.update_state(q, v);
    TickSpec spec;
    spec.right = right;
    spec.momentum_weight = Eigen::Vector3d(1, 1, 0);  // 5.8
    spec.privileged = true;
    fw::testing::add_standard_tasks(qp, spec, q, v);
    qp.assemble();
    const Eigen::MatrixXd J = qp.task_jacobian();
    int rank = 0;
    const Eigen::MatrixXd N_svd = svd_null_projector(J, 1e-9, rank);
    EXPECT_EQ(qp.task_jacobian_rank(), rank);
    EXPECT_LT(rank, m.nv);  // 5.8 leaves a null space (the height, Figure 5.4)
    const Eigen::MatrixXd& N = qp.null_space_projector();
    EXPECT_LT((N - N_svd).cwiseAbs().maxCoeff(), 1e-9) << "knee " << knee;
    EXPECT_LT((J * N).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((N * N - N).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// Straight knees (0.0) make the leg Jacobians singular; 0.6 is the bent stance.
INSTANTIATE_TEST_SUITE_P(Knees, NullSpaceTest, ::testing::Values(0.0, 0.6));

TEST(NullSpace, PrivilegedTermChangesNoHigherTask) {
  const fd::Model m = fd::load_urdf(fw::testing::atlas_urdf());
  fw::WbcQpSettings settings;
  settings.privileged_weight = 10.0;
  // The only coupling between the null-space motion and the task rows is through the contact
  // forces (a vertical acceleration needs more force, which the ρ regularization prices); a
  // tiny ρ weight isolates the property of 5.10 itself.
  settings.rho_weight = 1e-9;
  fw::WholeBodyQp with(m, settings), without(m, settings);
  const Eigen::VectorXd q = fw::testing::standing_q(m, 0.6);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv);
  TickSpec spec;
  // Double support with the CoM between the feet: the higher tasks (5.8 momentum, both feet,
  // pelvis, chest, posture) are jointly achievable with every ρ off its bound.
  spec.momentum_weight = Eigen::Vector3d(1, 1, 0);
  spec.privileged = true;
  with.update_state(q, v);
  fw::testing::add_standard_tasks(with, spec, q, v);
  spec.privileged = false;
  without.update_state(q, v);
  fw::testing::add_standard_tasks(without, spec, q, v);
  const fw::WbcSolution& a = with.solve();
  const fw::WbcSolution& b = without.solve();
  ASSERT_EQ(a.status, fw::WbcStatus::solved);
  ASSERT_EQ(b.status, fw::WbcStatus::solved);
  const Eigen::MatrixXd J = with.task_jacobian();
  // The term's Hessian and gradient lie in the null space of J_task: J ΔH = 0, J Δg = 0.
  const int nv = m.nv;
  const Eigen::MatrixXd dH = (with.hessian() - without.hessian()).topLeftCorner(nv, nv);
  const Eigen::VectorXd dg = (with.gradient() - without.gradient()).head(nv);
  EXPECT_GT(dH.norm(), 1.0);
  EXPECT_LT((J * dH).cwiseAbs().maxCoeff(), 1e-9 * dH.norm());
  EXPECT_LT((J * dg).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, dg.norm()));
  // In the solution: the privileged term moves v̇ (the knees straighten) while every task row
  // keeps its value.
  const Eigen::VectorXd dv = a.vdot - b.vdot;
  const Eigen::VectorXd dtask = J * dv;
  EXPECT_GT(dv.norm(), 1e-2);
  EXPECT_LT(dtask.norm(), 1e-6 * dv.norm())
      << "task change " << dtask.norm() << ", v̇ change " << dv.norm();
}

}  // namespace
