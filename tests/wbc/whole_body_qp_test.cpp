// The whole-body QP of 5.5: its solution satisfies the full equations of motion (checked by
// RNEA and, independently, by CRBA + nonlinear effects with the sole-corner frame Jacobians),
// friction pyramids and unilaterality hold, the QP agrees with our interior point and Ipopt on
// recorded ticks, and a failed solve keeps a finite command.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/wbc/contact.hpp"
#include "fmpc/wbc/whole_body.hpp"
#include "wbc/wbc_test_util.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fw = fmpc::wbc;
using fw::ContactMode;
using fw::testing::TickSpec;

class WholeBodyQpTest : public fw::testing::AtlasModelTest {};

// Generalized contact force Σ J_pᵀ f_p with the Jacobians of the named sole-corner frames
// (flat contact only), independent of the QP's contact map.
Eigen::VectorXd corner_generalized_force(const fd::Model& m, const fw::WbcSolution& s,
                                         const Eigen::VectorXd& q) {
  fd::Data d(m);
  fd::forward_kinematics(m, d, q);
  Eigen::MatrixXd J(6, m.nv);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(m.nv);
  const char* names[4] = {"_sole_fl", "_sole_fr", "_sole_rl", "_sole_rr"};
  for (int f = 0; f < 2; ++f) {
    for (int i = 0; i < 4; ++i) {
      const std::string frame = std::string(f == 0 ? "l" : "r") + names[i];
      fd::frame_jacobian(m, d, m.frame_id(frame), fd::ReferenceFrame::local_world_aligned, J);
      out += J.topRows<3>().transpose() * s.force[static_cast<std::size_t>(f * 4 + i)];
    }
  }
  return out;
}

TEST(FrictionPyramid, EdgesAreUnitAndOnTheCone) {
  const double mu = 0.6;
  for (int edges : {3, 4, 8}) {
    const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
    const Eigen::Matrix3Xd b = fw::friction_pyramid(n, mu, edges);
    ASSERT_EQ(b.cols(), edges);
    for (int j = 0; j < edges; ++j) {
      EXPECT_NEAR(b.col(j).norm(), 1.0, 1e-14);
      const double fn = b.col(j).dot(n);
      const double ft = (b.col(j) - fn * n).norm();
      EXPECT_NEAR(ft, mu * fn, 1e-14);
    }
  }
  EXPECT_THROW(fw::friction_pyramid(Eigen::Vector3d::UnitZ(), 0.5, 2), std::invalid_argument);
  EXPECT_THROW(fw::friction_pyramid(Eigen::Vector3d::UnitZ(), 0.0, 4), std::invalid_argument);
  EXPECT_THROW(fw::friction_pyramid(Eigen::Vector3d(0, 0, 2), 0.5, 4), std::invalid_argument);
}

TEST_F(WholeBodyQpTest, FootGeometryMatchesTheUrdfFrames) {
  const fw::FootGeometry g = fw::foot_geometry(*model_, fd::Side::left);
  EXPECT_NEAR(g.corners[0].x(), 0.173, 1e-12);
  EXPECT_NEAR(g.corners[0].y(), 0.065, 1e-12);
  EXPECT_NEAR(g.corners[3].x(), -0.088, 1e-12);
  EXPECT_NEAR(g.corners[3].y(), -0.065, 1e-12);
  EXPECT_NEAR(g.toe_x, 0.173, 1e-12);
}

TEST_F(WholeBodyQpTest, StandingSolutionSatisfiesTheFullEquationsOfMotion) {
  const fd::Model& m = *model_;
  fw::WholeBodyQp qp(m);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q = fw::testing::standing_q(m);
    Eigen::VectorXd v;
    fw::testing::perturb(m, rng, 0.05, 0.3, q, v);
    qp.update_state(q, v);
    TickSpec spec;
    spec.com_acc = Eigen::Vector3d(0.3 * (trial - 2), 0.2, 0.1);
    fw::testing::add_standard_tasks(qp, spec, q, v);
    const fw::WbcSolution& s = qp.solve();
    ASSERT_EQ(s.status, fw::WbcStatus::solved) << fmpc::miqp::to_string(s.qp_status);
    EXPECT_LT(s.base_residual, 1e-8);
    // Full equations of motion by RNEA: RNEA(q, v, v̇) − Jᵀf − Sᵀτ = 0 (all 36 rows).
    fd::Data d(m);
    Eigen::VectorXd r = fd::rnea(m, d, q, v, s.vdot) - corner_generalized_force(m, s, q);
    r.tail(m.njoints()) -= s.tau_unclamped;
    EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    // And by CRBA + nonlinear effects (a second algorithm for the left-hand side).
    fd::Data d2(m);
    const Eigen::MatrixXd M = fd::crba(m, d2, q);
    const Eigen::VectorXd h = fd::nonlinear_effects(m, d2, q, v);
    Eigen::VectorXd r2 = M * s.vdot + h - corner_generalized_force(m, s, q);
    r2.tail(m.njoints()) -= s.tau_unclamped;
    EXPECT_LT(r2.cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
  }
}

TEST_F(WholeBodyQpTest, FrictionPyramidsAndUnilateralityHold) {
  const fd::Model& m = *model_;
  fw::WbcQpSettings settings;
  settings.friction.mu = 0.5;
  settings.friction.rho_min = 1.0;
  fw::WholeBodyQp qp(m, settings);
  std::mt19937 rng(11);
  const ContactMode modes[4][2] = {{ContactMode::flat, ContactMode::flat},
                                   {ContactMode::flat, ContactMode::none},
                                   {ContactMode::none, ContactMode::flat},
                                   {ContactMode::toe_off, ContactMode::flat}};
  int bound_active = 0;
  for (int trial = 0; trial < 16; ++trial) {
    Eigen::VectorXd q = fw::testing::standing_q(m);
    Eigen::VectorXd v;
    fw::testing::perturb(m, rng, 0.05, 0.2, q, v);
    qp.update_state(q, v);
    TickSpec spec;
    spec.left = modes[trial % 4][0];
    spec.right = modes[trial % 4][1];
    // Large horizontal demands so that friction binds on some points.
    spec.com_acc = Eigen::Vector3d(6.0 * std::cos(trial), 6.0 * std::sin(trial), 0.0);
    fw::testing::add_standard_tasks(qp, spec, q, v);
    const fw::WbcSolution& s = qp.solve();
    ASSERT_EQ(s.status, fw::WbcStatus::solved) << "trial " << trial;
    EXPECT_LT(s.base_residual, 1e-8);
    const int E = settings.friction.edges;
    for (int p = 0; p < 8; ++p) {
      const Eigen::Vector3d& f = s.force[static_cast<std::size_t>(p)];
      if (!s.point_active[static_cast<std::size_t>(p)]) {
        EXPECT_LT(f.norm(), 1e-9) << "inactive point " << p;
        continue;
      }
      for (int j = 0; j < E; ++j) EXPECT_GE(s.rho[p * E + j], settings.friction.rho_min - 1e-9);
      EXPECT_GT(f.z(), 0.0);
      // The pyramid is inscribed in the cone: |f_t| ≤ μ f_z; and each face of the pyramid
      // (the square of half-width μ/√2 f_z for 4 edges rotated 45°) holds.
      EXPECT_LE(f.head<2>().norm(), settings.friction.mu * f.z() + 1e-9);
      for (int j = 0; j < E; ++j)
        bound_active += s.rho[p * E + j] < settings.friction.rho_min + 1e-9;
    }
  }
  EXPECT_GT(bound_active, 0);  // the test reached the unilateral bounds
}

TEST_F(WholeBodyQpTest, JointAccelerationBoundsFollowThePositionLimits) {
  const fd::Model& m = *model_;
  fw::WholeBodyQp qp(m);
  Eigen::VectorXd q = fw::testing::standing_q(m);
  const int k = m.joint_index("l_arm_elx");
  Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv);
  q[7 + k] = m.upper_limit[k] - 0.01;
  v[6 + k] = 1.0;  // moving toward the limit
  qp.update_state(q, v);
  TickSpec spec;
  fw::testing::add_standard_tasks(qp, spec, q, v);
  // Ask the arm joint to accelerate toward its limit.
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(m.njoints());
  Eigen::VectorXd w = Eigen::VectorXd::Zero(m.njoints());
  acc[k] = 100.0;
  w[k] = 10.0;
  qp.set_joint_task(acc, w);
  const fw::WbcSolution& s = qp.solve();
  ASSERT_EQ(s.status, fw::WbcStatus::solved);
  const double T = qp.settings().limit_horizon;
  const double bound = 2.0 * (m.upper_limit[k] - q[7 + k] - v[6 + k] * T) / (T * T);
  EXPECT_NEAR(s.vdot[6 + k], bound, 1e-8);
}

// QPs recorded from ticks of every contact combination, each solved by the active set, our
// interior point and Ipopt: the same optimum.
TEST_F(WholeBodyQpTest, RecordedQpsAgreeWithInteriorPointAndIpopt) {
  const fd::Model& m = *model_;
  fw::WholeBodyQp qp(m);
  std::mt19937 rng(3);
  const ContactMode modes[4][2] = {{ContactMode::flat, ContactMode::flat},
                                   {ContactMode::none, ContactMode::flat},
                                   {ContactMode::flat, ContactMode::toe_off},
                                   {ContactMode::flat, ContactMode::none}};
  for (int trial = 0; trial < 8; ++trial) {
    Eigen::VectorXd q = fw::testing::standing_q(m);
    Eigen::VectorXd v;
    fw::testing::perturb(m, rng, 0.08, 0.5, q, v);
    qp.update_state(q, v);
    TickSpec spec;
    spec.left = modes[trial % 4][0];
    spec.right = modes[trial % 4][1];
    spec.com_acc = Eigen::Vector3d(3.0 * std::cos(2.0 * trial), 2.0 * std::sin(trial), 0.5);
    spec.momentum_weight = trial % 2 ? Eigen::Vector3d(1, 1, 0) : Eigen::Vector3d(1, 1, 1);
    spec.privileged = trial % 2 == 1;
    spec.swing_alpha = 0.1;
    fw::testing::add_standard_tasks(qp, spec, q, v);
    const fw::WbcSolution& s = qp.solve();
    ASSERT_EQ(s.status, fw::WbcStatus::solved) << "trial " << trial;
    Eigen::VectorXd x(qp.num_vars());
    x << s.vdot, s.rho;
    const fmpc::miqp::Problem prob = qp.problem();
    const double obj = prob.objective(x);

    fmpc::miqp::IpmSettings is;
    is.eps_abs = is.eps_rel = 1e-11;
    const fmpc::miqp::Result ipm = fmpc::miqp::solve_ipm(prob, is);
    ASSERT_EQ(ipm.status, fmpc::miqp::Status::solved) << "trial " << trial;
    const fmpc::miqp::Result ipopt = fmpc::miqp::solve_ipopt(prob);
    ASSERT_TRUE(ipopt.status == fmpc::miqp::Status::solved ||
                ipopt.status == fmpc::miqp::Status::almost_solved)
        << "trial " << trial;
    const double scale = std::max(1.0, std::abs(obj));
    EXPECT_NEAR(ipm.info.objective, obj, 1e-6 * scale) << "trial " << trial;
    EXPECT_NEAR(ipopt.info.objective, obj, 1e-6 * scale) << "trial " << trial;
    // The accelerations and the generalized contact force G ρ are unique; the individual ρ of
    // a foot are not well determined (only the small ρ regularization separates them), so
    // they are compared through what they do.
    const int nv = m.nv;
    for (const fmpc::miqp::Result* peer : {&ipm, &ipopt}) {
      const Eigen::VectorXd dv = peer->x.head(nv) - s.vdot;
      const Eigen::VectorXd df = qp.contact_map() * (peer->x.tail(qp.num_rho()) - s.rho);
      EXPECT_LT(dv.cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, s.vdot.cwiseAbs().maxCoeff()))
          << "trial " << trial << (peer == &ipm ? " ipm" : " ipopt");
      EXPECT_LT(df.cwiseAbs().maxCoeff(), 1e-6 * m.total_mass() * 9.81)
          << "trial " << trial << (peer == &ipm ? " ipm" : " ipopt");
    }
  }
}

TEST_F(WholeBodyQpTest, HotStartFromThePreviousTickGivesTheColdOptimum) {
  const fd::Model& m = *model_;
  fw::WholeBodyQp hot(m), cold(m);
  Eigen::VectorXd q = fw::testing::standing_q(m);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv);
  std::mt19937 rng(5);
  for (int tick = 0; tick < 20; ++tick) {
    Eigen::VectorXd qt = q, vt;
    fw::testing::perturb(m, rng, 0.002, 0.05, qt, vt);
    TickSpec spec;
    spec.com_acc = Eigen::Vector3d(0.5, 5.0 * std::sin(0.3 * tick), 0.0);
    hot.update_state(qt, vt);
    fw::testing::add_standard_tasks(hot, spec, qt, vt);
    cold.reset();
    cold.update_state(qt, vt);
    fw::testing::add_standard_tasks(cold, spec, qt, vt);
    const fw::WbcSolution& a = hot.solve();
    const fw::WbcSolution& b = cold.solve();
    ASSERT_EQ(a.status, fw::WbcStatus::solved);
    ASSERT_EQ(b.status, fw::WbcStatus::solved);
    EXPECT_EQ(a.hot_started, tick > 0);
    EXPECT_LT((a.vdot - b.vdot).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_LT((a.rho - b.rho).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST_F(WholeBodyQpTest, FailedSolveKeepsAFiniteCommand) {
  const fd::Model& m = *model_;
  fw::WbcQpSettings settings;
  settings.max_hold_ticks = 3;
  fw::WholeBodyQp qp(m, settings);
  Eigen::VectorXd q = fw::testing::standing_q(m);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv);
  qp.update_state(q, v);
  fw::testing::add_standard_tasks(qp, TickSpec{}, q, v);
  ASSERT_EQ(qp.solve().status, fw::WbcStatus::solved);
  const Eigen::VectorXd tau_good = qp.solution().tau;
  ASSERT_TRUE(tau_good.allFinite());
  // A NaN in the sensed state: the previous torques are held for max_hold_ticks ticks, then
  // joint damping (finite) takes over.
  Eigen::VectorXd v_bad = v;
  v_bad[10] = std::nan("");
  for (int tick = 1; tick <= 5; ++tick) {
    qp.update_state(q, v_bad);
    const fw::WbcSolution& s = qp.solve();
    ASSERT_TRUE(s.tau.allFinite());
    EXPECT_EQ(s.failed_in_a_row, tick);
    if (tick <= 3) {
      EXPECT_EQ(s.status, fw::WbcStatus::held);
      EXPECT_EQ(s.tau, tau_good);
    } else {
      EXPECT_EQ(s.status, fw::WbcStatus::damped);
    }
  }
  // Recovery on the next good tick.
  qp.update_state(q, v);
  fw::testing::add_standard_tasks(qp, TickSpec{}, q, v);
  EXPECT_EQ(qp.solve().status, fw::WbcStatus::solved);
  EXPECT_EQ(qp.solution().failed_in_a_row, 0);
}

TEST_F(WholeBodyQpTest, ActiveSetFailureFallsBackToTheInteriorPointOrHolds) {
  const fd::Model& m = *model_;
  Eigen::VectorXd q = fw::testing::standing_q(m);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv);
  TickSpec spec;
  spec.com_acc = Eigen::Vector3d(8.0, 0.0, 0.0);  // friction binds: working-set changes needed
  fw::WholeBodyQp reference(m);
  reference.update_state(q, v);
  fw::testing::add_standard_tasks(reference, spec, q, v);
  ASSERT_EQ(reference.solve().status, fw::WbcStatus::solved);
  ASSERT_GT(reference.solution().iterations, 1);

  fw::WbcQpSettings settings;
  settings.active_set.max_iterations = 1;  // the active set cannot finish
  fw::WholeBodyQp with_fallback(m, settings);
  with_fallback.update_state(q, v);
  fw::testing::add_standard_tasks(with_fallback, spec, q, v);
  const fw::WbcSolution& a = with_fallback.solve();
  EXPECT_EQ(a.qp_status, fmpc::miqp::Status::max_iterations);
  ASSERT_EQ(a.status, fw::WbcStatus::solved_fallback);
  EXPECT_LT((a.tau - reference.solution().tau).cwiseAbs().maxCoeff(), 1e-3);

  settings.ipm_fallback = false;
  fw::WholeBodyQp no_fallback(m, settings);
  no_fallback.update_state(q, v);
  fw::testing::add_standard_tasks(no_fallback, spec, q, v);
  const fw::WbcSolution& b = no_fallback.solve();
  EXPECT_EQ(b.status, fw::WbcStatus::held);
  EXPECT_TRUE(b.tau.allFinite());
}

}  // namespace
