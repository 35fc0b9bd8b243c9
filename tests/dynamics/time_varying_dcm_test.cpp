#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "fmpc/dynamics/com_height.hpp"
#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/time_varying_dcm.hpp"
#include "rk4.hpp"

namespace fd = fmpc::dynamics;
using fmpc::dynamics::testing::rk4;

namespace {

// A smooth alpha^2 (CoM bobbing 3 cm at 1.2 Hz over a 0.9 m pendulum), so the Heun order is clean.
fd::OmegaTrajectory smooth_omega(double tf) {
  auto a2 = [](double t) {
    const double z = 0.9 + 0.03 * std::sin(7.5 * t);
    const double zdd = -0.03 * 7.5 * 7.5 * std::sin(7.5 * t);
    return (zdd + fd::kGravity) / z;
  };
  return fd::OmegaTrajectory(a2, 0.0, tf);
}

Eigen::Vector3d vrp_path(double t) {
  return Eigen::Vector3d(0.3 * std::sin(2.0 * t) + 0.1 * t, 0.08 * std::cos(3.0 * t), 1.0);
}

// Max error of the Heun operators against CVODE on [0, tf] with N intervals (x and y axes).
double heun_error(const fd::OmegaTrajectory& w, double tf, int n) {
  const fd::OmegaSamples s = fd::sample_omega(w, 0.0, tf / n, n);
  const fd::ReverseDcmOperators op = fd::reverse_dcm_operators(s);
  const Eigen::Vector3d xi_f = vrp_path(tf) + Eigen::Vector3d(0.02, -0.01, 0.0);
  Eigen::MatrixXd y(n + 1, 2);
  std::vector<double> times;
  for (int k = n; k >= 0; --k) times.push_back(k * s.dt);
  for (int k = 0; k <= n; ++k) y.row(k) = vrp_path(k * s.dt).head<2>().transpose();
  const Eigen::MatrixXd xi = op.phi_final * xi_f.head<2>().transpose() + op.phi_vrp * y;
  const Eigen::Matrix3Xd ref = fd::reverse_dcm_trajectory(w, vrp_path, xi_f, tf, times);
  double err = 0.0;
  for (int k = 0; k <= n; ++k) {
    err = std::max(err, (xi.row(k).transpose() - ref.col(n - k).head<2>()).norm());
  }
  return err;
}

}  // namespace

TEST(Heun, CoefficientsReproduceThePredictorCorrectorStep) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(2.0, 4.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double d0 = u(rng), d1 = u(rng), dt = 0.01 * u(rng);
    const double xi = u(rng) - 3.0, y0 = u(rng) - 3.0, y1 = u(rng) - 3.0;
    // The backward Heun step written out (ERRATA 2.21).
    const double pred = xi - dt * d1 * (xi - y1);
    const double ref = xi - 0.5 * dt * (d1 * (xi - y1) + d0 * (pred - y0));
    const fd::HeunCoefficients h = fd::heun_reverse_step(d0, d1, dt);
    EXPECT_NEAR(h.a * xi + h.b * y0 + h.c * y1, ref, 1e-14);
    EXPECT_NEAR(h.a + h.b + h.c, 1.0, 1e-14);  // a DCM resting on its VRP stays there
  }
}

TEST(Heun, ReverseOperatorsConvergeToCvodeAtSecondOrder) {
  const double tf = 1.6;
  const fd::OmegaTrajectory w = smooth_omega(tf);
  const double e1 = heun_error(w, tf, 40);
  const double e2 = heun_error(w, tf, 80);
  const double e3 = heun_error(w, tf, 160);
  EXPECT_LT(e3, 2e-4);
  EXPECT_GT(e1 / e2, 3.5);
  EXPECT_LT(e1 / e2, 4.5);
  EXPECT_GT(e2 / e3, 3.5);
  EXPECT_LT(e2 / e3, 4.5);
}

TEST(Heun, ReverseOperatorsTrackCvodeOnAStairPlan) {
  const fd::FootstepPlan plan = fd::stairs(2, 0.3, 0.25);
  const fd::ComHeightPlan h = fd::ComHeightPlan::from_plan(plan, 0.9);
  const double tf = plan.duration();
  const fd::OmegaTrajectory w = fd::OmegaTrajectory::from_height_plan(h, 0.0, tf);
  const double e1 = heun_error(w, tf, 100);
  const double e2 = heun_error(w, tf, 200);
  EXPECT_LT(e2, 1e-4);
  EXPECT_GT(e1 / e2, 3.0);
}

TEST(ForwardOperators, MatchTheDirectRecursion) {
  const fd::FootstepPlan plan = fd::cinder_blocks({0.1, 0.25}, 0.3, 0.25);
  const fd::ComHeightPlan h = fd::ComHeightPlan::from_plan(plan, 0.9);
  const fd::OmegaTrajectory w = fd::OmegaTrajectory::from_height_plan(h, 0.0, plan.duration());
  const int n = 60;
  const fd::OmegaSamples s = fd::sample_omega(w, 0.4, 0.02, n);
  const fd::ForwardDcmOperators op = fd::forward_dcm_operators(s);
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd u(n);
  for (int k = 0; k < n; ++k) u[k] = g(rng);
  const Eigen::Vector2d s0(0.1, 0.3);
  const Eigen::VectorXd state = op.phi0_state * s0 + op.phiu_state * u;
  const Eigen::VectorXd vrp = op.phi0_vrp * s0 + op.phiu_vrp * u;
  // Direct simulation: DCM under piecewise-constant acceleration, VRP from 2.8 solved for r.
  double xi = s0[0], xid = s0[1];
  for (int k = 0; k < n; ++k) {
    xi += xid * s.dt + 0.5 * s.dt * s.dt * u[k];
    xid += s.dt * u[k];
    EXPECT_NEAR(state[2 * k], xi, 1e-12);
    EXPECT_NEAR(state[2 * k + 1], xid, 1e-12);
    const double d = s.omega[k + 1] - s.omega_dot[k + 1] / s.omega[k + 1];
    EXPECT_NEAR(vrp[k], xi - xid / d, 1e-12);
  }
  EXPECT_NEAR((op.select_position() * state).tail(1)[0], xi, 1e-12);
  EXPECT_NEAR((op.select_velocity() * state).tail(1)[0], xid, 1e-12);
}

TEST(TimeVaryingDcm, MomentumRateFromTheVrpReproducesTheContactForce) {
  const double m = 77.5, w = 3.4, wd = 0.7;
  const Eigen::Vector3d x(0.1, 0.0, 0.95), f(12.0, -5.0, 800.0);
  const Eigen::Vector3d ecmp = fd::ecmp_from_force(x, f, m, w, wd);
  const Eigen::Vector3d vrp = fd::vrp_from_ecmp(ecmp, w, wd);
  const Eigen::Vector3d idot = fd::momentum_rate(m, x, vrp, w, wd);
  EXPECT_NEAR((idot - (f - Eigen::Vector3d(0, 0, m * fd::kGravity))).norm(), 0.0, 1e-9);
}

TEST(TimeVaryingDcm, TrackingLawDrivesTheErrorToZeroAtTheGainRate) {
  const fd::FootstepPlan plan = fd::stairs(2, 0.3, 0.25);
  const fd::ComHeightPlan h = fd::ComHeightPlan::from_plan(plan, 0.9);
  const fd::OmegaTrajectory w = fd::OmegaTrajectory::from_height_plan(h, 0.0, plan.duration());
  const double m = 156.0;
  auto ref = [](double t) {
    return Eigen::Vector3d(0.1 * std::sin(t), 0.05 * std::cos(2 * t), 1.0 + 0.02 * std::sin(3 * t));
  };
  auto ref_dot = [](double t) {
    return Eigen::Vector3d(0.1 * std::cos(t), -0.1 * std::sin(2 * t), 0.06 * std::cos(3 * t));
  };
  const fd::DcmTrackingGains gains{4.0, 0.0};
  // The CoM under the commanded momentum rate (2.15): m xdd = idot.
  auto f = [&](double t, const Eigen::VectorXd& q) {
    const Eigen::Vector3d x = q.head<3>(), xd = q.tail<3>();
    const double om = w.omega(t), omd = w.omega_dot(t);
    const Eigen::Vector3d xi = fd::dcm_from_com(x, xd, om);
    const Eigen::Vector3d vrp =
        fd::dcm_tracking_vrp(xi, ref(t), ref_dot(t), Eigen::Vector3d::Zero(), om, omd, gains);
    Eigen::VectorXd d(6);
    d << xd, fd::momentum_rate(m, x, vrp, om, omd) / m;
    return d;
  };
  const Eigen::Vector3d e0(0.05, -0.03, 0.02);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q.head<3>() = ref(0.0) + e0;  // CoM at rest: xi = x
  double t = 0.0;
  for (int i = 1; i <= 4; ++i) {
    q = rk4(f, t, 0.5 * i, q, 500);
    t = 0.5 * i;
    const Eigen::Vector3d e = fd::dcm_from_com(q.head<3>(), q.tail<3>(), w.omega(t)) - ref(t);
    EXPECT_NEAR(e.norm() / e0.norm(), std::exp(-gains.kp * t), 1e-6) << "t = " << t;
  }
  // With an integral term: e' = -kp e - ki int e, so e'' + kp e' + ki e = 0 with e'(0) = -kp e0;
  // for kp = 4, ki = 3 the roots are -1 and -3 and e(t) = e0 (-0.5 e^{-t} + 1.5 e^{-3t}).
  const fd::DcmTrackingGains pi{4.0, 3.0};
  auto fpi = [&](double tt, const Eigen::VectorXd& qq) {
    const Eigen::Vector3d x = qq.head<3>(), xd = qq.segment<3>(3), integral = qq.tail<3>();
    const double om = w.omega(tt), omd = w.omega_dot(tt);
    const Eigen::Vector3d xi = fd::dcm_from_com(x, xd, om);
    const Eigen::Vector3d vrp =
        fd::dcm_tracking_vrp(xi, ref(tt), ref_dot(tt), integral, om, omd, pi);
    Eigen::VectorXd d(9);
    d << xd, fd::momentum_rate(m, x, vrp, om, omd) / m, ref(tt) - xi;
    return d;
  };
  Eigen::VectorXd qq = Eigen::VectorXd::Zero(9);
  qq.head<3>() = ref(0.0) + e0;
  t = 0.0;
  for (int i = 1; i <= 4; ++i) {
    qq = rk4(fpi, t, 0.5 * i, qq, 500);
    t = 0.5 * i;
    const Eigen::Vector3d e = fd::dcm_from_com(qq.head<3>(), qq.segment<3>(3), w.omega(t)) - ref(t);
    const Eigen::Vector3d expected = e0 * (-0.5 * std::exp(-t) + 1.5 * std::exp(-3.0 * t));
    EXPECT_NEAR((e - expected).norm(), 0.0, 1e-7 * e0.norm()) << "t = " << t;
  }
}
