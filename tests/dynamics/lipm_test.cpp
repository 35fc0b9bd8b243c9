#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "fmpc/dynamics/lipm.hpp"
#include "rk4.hpp"

namespace fd = fmpc::dynamics;
using fmpc::dynamics::testing::rk4;

namespace {

// LIPM 2.1 as a first-order system [x, y, xd, yd] with a constant CMP.
Eigen::VectorXd integrate_lipm(const fd::LipmState& s, const Eigen::Vector2d& cmp, double w,
                               double t) {
  Eigen::VectorXd y(4);
  y << s.com, s.com_velocity;
  auto f = [&](double, const Eigen::VectorXd& q) {
    Eigen::VectorXd d(4);
    d << q.segment<2>(2), w * w * (q.head<2>() - cmp);
    return d;
  };
  return rk4(f, 0.0, t, y, 4000);
}

}  // namespace

TEST(Lipm, ClosedFormMatchesRungeKutta) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const double w = fd::omega_from_height(0.9);
  for (int trial = 0; trial < 10; ++trial) {
    fd::LipmState s;
    s.com = Eigen::Vector2d(u(rng), u(rng));
    s.com_velocity = Eigen::Vector2d(u(rng), u(rng));
    const Eigen::Vector2d cmp(u(rng), u(rng));
    const double t = 0.8;
    const fd::LipmState c = fd::lipm_evolve(s, cmp, w, t);
    const Eigen::VectorXd r = integrate_lipm(s, cmp, w, t);
    EXPECT_NEAR((c.com - r.head<2>()).norm(), 0.0, 1e-9);
    EXPECT_NEAR((c.com_velocity - r.tail<2>()).norm(), 0.0, 1e-9);
    // The ICP of the evolved state follows 3.4 and the CoM follows 4.5.
    const Eigen::Vector2d xi0 = fd::dcm_from_com(s.com, s.com_velocity, w);
    EXPECT_NEAR(
        (fd::dcm_from_com(c.com, c.com_velocity, w) - fd::dcm_evolve(xi0, cmp, w, t)).norm(), 0.0,
        1e-10);
    EXPECT_NEAR((fd::com_constant_cmp(s.com, xi0, cmp, w, t) - c.com).norm(), 0.0, 1e-10);
  }
}

TEST(Lipm, StateTransformsRoundTripAndCmpFromIcpRecoversTheCmp) {
  const double w = 3.3;
  const Eigen::Vector2d x(0.1, -0.2), xd(0.4, 0.3), cmp(0.05, 0.02);
  const Eigen::Vector2d xi = fd::dcm_from_com(x, xd, w);
  EXPECT_NEAR((fd::com_velocity_from_dcm(x, xi, w) - xd).norm(), 0.0, 1e-14);
  // The ICP velocity implied by the LIPM acceleration (d/dt of 2.2) equals 3.2.
  const Eigen::Vector2d xidot = xd + fd::lipm_acceleration(x, cmp, w) / w;
  EXPECT_NEAR((xidot - fd::dcm_velocity(xi, cmp, w)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((fd::cmp_from_icp(xi, xidot, w) - cmp).norm(), 0.0, 1e-14);
}

TEST(Lipm, CubicIcpComSolutionMatchesIntegration) {
  const double w = 3.1;
  Eigen::Matrix<double, 2, 4> c;
  c << 0.1, 0.5, -0.8, 0.9, -0.05, 0.2, 0.4, -0.6;
  const Eigen::Vector2d x0(0.02, -0.1);
  auto f = [&](double t, const Eigen::VectorXd& x) {
    const Eigen::Vector2d xi = c.col(0) + c.col(1) * t + c.col(2) * t * t + c.col(3) * t * t * t;
    Eigen::VectorXd d = w * (xi - x.head<2>());  // eq. 4.6
    return d;
  };
  for (double t : {0.0, 0.1, 0.37, 0.9}) {
    const Eigen::VectorXd ref = t == 0.0 ? Eigen::VectorXd(x0) : rk4(f, 0.0, t, x0, 2000);
    EXPECT_NEAR((fd::com_cubic_icp(x0, c, w, t) - ref).norm(), 0.0, 1e-11) << "t = " << t;
  }
}

TEST(Lipm, DcmPredictionMatchesTheIcpClosedForm) {
  const double w = fd::omega_from_height(1.0);
  const Eigen::Vector3d xi(0.1, 0.05, 1.0), vrp(0.0, 0.02, 1.0);
  const Eigen::Vector3d p = fd::predict_dcm(xi, vrp, w, 0.05);
  const Eigen::Vector2d ref = fd::dcm_evolve(xi.head<2>(), vrp.head<2>(), w, 0.05);
  EXPECT_NEAR((p.head<2>() - ref).norm(), 0.0, 1e-14);
  // Integrated 2.3 with the VRP held.
  auto f = [&](double, const Eigen::VectorXd& y) {
    Eigen::VectorXd d = w * (y - vrp);
    return d;
  };
  EXPECT_NEAR((rk4(f, 0.0, 0.05, xi, 200) - p).norm(), 0.0, 1e-12);
  EXPECT_THROW(fd::predict_dcm(xi, vrp, w, -0.1), std::invalid_argument);
  EXPECT_THROW(fd::omega_from_height(0.0), std::invalid_argument);
}
