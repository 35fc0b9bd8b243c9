#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "fmpc/dynamics/com_height.hpp"
#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/dynamics/time_varying_dcm.hpp"
#include "rk4.hpp"

namespace fd = fmpc::dynamics;
using fmpc::dynamics::testing::rk4;

TEST(ComHeightPlan, MinimumJerkRampsBetweenSupportHeights) {
  const fd::FootstepPlan plan = fd::stairs(2, 0.3, 0.25);
  const fd::ComHeightPlan h = fd::ComHeightPlan::from_plan(plan, 0.9);
  const std::vector<fd::Phase> phases = fd::timeline(plan);
  for (const fd::Phase& p : phases) {
    if (p.kind != fd::PhaseKind::swing) continue;
    EXPECT_NEAR(h.support(0.5 * (p.t_begin + p.t_end)).z, p.stance.position.z(), 1e-12);
    if (p.step_index + 1 == plan.steps.size()) continue;  // the last ramp ends at the plan's end
    // By the end of a swing the CoM rests the offset above the stance foot, the eCMP on it.
    const fd::HeightSample s = h.com(p.t_end);
    EXPECT_NEAR(s.z, p.stance.position.z() + 0.9, 1e-12);
    EXPECT_NEAR(s.zd, 0.0, 1e-12);
    EXPECT_NEAR(s.zdd, 0.0, 1e-12);
  }
  // Derivatives agree with finite differences inside a ramp.
  const double t = phases[2].t_begin + 0.37 * (phases[2].t_end - phases[2].t_begin);
  const double e = 1e-5;
  EXPECT_NEAR((h.com(t + e).z - h.com(t - e).z) / (2 * e), h.com(t).zd, 1e-6);
  EXPECT_NEAR((h.com(t + e).zd - h.com(t - e).zd) / (2 * e), h.com(t).zdd, 1e-5);
  EXPECT_GT(std::abs(h.com(t).zdd), 0.1);                 // really inside a ramp
  EXPECT_LT(std::abs(h.com(t).zdd), 0.5 * fd::kGravity);  // and a feasible one
  EXPECT_NEAR(h.com(plan.duration() + 1.0).z, 2 * 0.19685 + 0.9, 1e-12);
}

TEST(OmegaTrajectory, ConstantHeightGivesTheLipmFrequency) {
  const fd::FootstepPlan plan = fd::straight_walking(3, 0.25, 0.25);
  const double z = 0.925;
  const fd::ComHeightPlan h = fd::ComHeightPlan::from_plan(plan, z);
  const fd::OmegaTrajectory w = fd::OmegaTrajectory::from_height_plan(h, 0.0, plan.duration());
  for (double t = 0.0; t <= plan.duration(); t += 0.013) {
    EXPECT_NEAR(w.omega(t), std::sqrt(fd::kGravity / z), 1e-10) << t;
    EXPECT_NEAR(w.omega_dot(t), 0.0, 1e-9) << t;
  }
  EXPECT_GT(w.rhs_calls(), 0);
}

TEST(OmegaTrajectory, VaryingHeightMatchesAnIndependentBackwardIntegration) {
  const fd::FootstepPlan plan = fd::stairs(2, 0.3, 0.25);
  const fd::ComHeightPlan h = fd::ComHeightPlan::from_plan(plan, 0.9);
  const double tf = plan.duration();
  const fd::OmegaTrajectory w = fd::OmegaTrajectory::from_height_plan(h, 0.0, tf);
  auto alpha2 = [&](double t) {
    return (h.com(t).zdd + fd::kGravity) / (h.com(t).z - h.support(t).z);
  };
  auto f = [&](double t, const Eigen::VectorXd& y) {
    Eigen::VectorXd d(1);
    d[0] = y[0] * y[0] - alpha2(t);
    return d;
  };
  // RK4 backward from the terminal rest value, step by step between the check times.
  Eigen::VectorXd y = Eigen::VectorXd::Constant(1, std::sqrt(alpha2(tf)));
  double t = tf;
  double max_err = 0.0;
  double max_dev = 0.0;
  while (t > 0.05) {
    const double t_next = t - 0.05;
    y = rk4(f, t, t_next, y, 500);
    t = t_next;
    max_err = std::max(max_err, std::abs(y[0] - w.omega(t)));
    max_dev = std::max(max_dev, std::abs(y[0] - std::sqrt(fd::kGravity / 0.9)));
  }
  EXPECT_LT(max_err, 1e-7);
  EXPECT_GT(max_dev, 1e-2);  // the height changes really do move omega away from sqrt(g/z)
}

TEST(OmegaTrajectory, VerticalDcmObeysTheTimeVaryingDynamics) {
  // With omega from 2.11, the vertical DCM z + zd/omega and VRP z_ecmp + g/(omega^2 - omega')
  // of the planned height must satisfy 2.8: d/dt xi_z = D (xi_z - vrp_z).
  const fd::FootstepPlan plan = fd::cinder_blocks({0.15, 0.3, 0.1}, 0.3, 0.25);
  const fd::ComHeightPlan h = fd::ComHeightPlan::from_plan(plan, 0.95);
  const fd::OmegaTrajectory w = fd::OmegaTrajectory::from_height_plan(h, 0.0, plan.duration());
  auto xi_z = [&](double t) { return h.com(t).z + h.com(t).zd / w.omega(t); };
  const double e = 1e-5;
  for (double t = 0.05; t < plan.duration() - 0.05; t += 0.0371) {
    const Eigen::Vector3d ecmp(0, 0, h.support(t).z);
    const Eigen::Vector3d vrp = fd::vrp_from_ecmp(ecmp, w.omega(t), w.omega_dot(t));
    const double lhs = (xi_z(t + e) - xi_z(t - e)) / (2 * e);
    const double rhs = w.dcm_rate_gain(t) * (xi_z(t) - vrp.z());
    EXPECT_NEAR(lhs, rhs, 2e-6) << "t = " << t;
  }
}

TEST(OmegaTrajectory, RejectsANonPositiveAlpha) {
  auto bad = [](double t) { return 1.0 - t; };
  EXPECT_THROW(fd::OmegaTrajectory(bad, 0.0, 2.0), std::invalid_argument);
  EXPECT_THROW(fd::OmegaTrajectory([](double) { return 9.0; }, 1.0, 1.0), std::invalid_argument);
}
