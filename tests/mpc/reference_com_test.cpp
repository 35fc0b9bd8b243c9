// mpc::ReferenceCom, the MPC's continuous reference on a whole plan (the f of 4.15 for
// `fmpc timing --reference mpc`): its VRP equals the MPC's own step-defined reference
// (vrp_reference_weights with the CoP points, 2.16) at every time, and its closed-form DCM and
// CoM equal an independent RK4 integration of ξ' = ω(ξ − y) backward from rest at the end and
// of x' = ω(ξ − x) forward from rest at the start.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/mpc/mpc_problem.hpp"
#include "fmpc/mpc/reference_com.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fm = fmpc::mpc;

// Uneven durations, a turned foot and a short transfer, so that every phase kind differs.
fd::FootstepPlan test_plan() {
  fd::FootstepPlan p;
  p.initial_left.position = {0.0, 0.125, 0.0};
  p.initial_right.position = {0.0, -0.125, 0.0};
  auto step = [&](fd::Side side, double x, double y, double yaw, double transfer, double swing) {
    fd::Step s;
    s.side = side;
    s.position = {x, y, 0.0};
    s.yaw = yaw;
    s.transfer_time = transfer;
    s.swing_time = swing;
    p.steps.push_back(s);
  };
  step(fd::Side::left, 0.6, 0.125, 0.0, 2.5, 2.5);
  step(fd::Side::right, 1.2, -0.15, 0.3, 0.21, 2.4);
  step(fd::Side::left, 1.7, 0.2, 0.4, 0.8, 3.9);
  p.final_transfer_time = 0.6;
  return p;
}

// The MPC's nominal VRP at t from its foot weights (foot ids as vrp_reference_weights).
Eigen::Vector2d mpc_vrp(const fd::FootstepPlan& plan, const fd::RobotDescription& robot, double t) {
  Eigen::Vector2d y = Eigen::Vector2d::Zero();
  for (const auto& [id, w] : fm::vrp_reference_weights(plan, t)) {
    fd::FootPose f;
    fd::Side side;
    if (id == -1) {
      f = plan.initial_left;
      side = fd::Side::left;
    } else if (id == -2) {
      f = plan.initial_right;
      side = fd::Side::right;
    } else {
      const fd::Step& s = plan.steps[static_cast<std::size_t>(id)];
      f.position = s.position;
      f.yaw = s.yaw;
      side = s.side;
    }
    y += w * fm::cop_point(f.position.head<2>(), f.yaw, side, robot, 0.02);
  }
  return y;
}

TEST(ReferenceCom, VrpIsTheMpcsStepDefinedReference) {
  const fd::FootstepPlan plan = test_plan();
  const fd::RobotDescription robot = fd::atlas_like();
  const fm::ReferenceCom ref(plan, robot);
  for (double t = -0.5; t < plan.duration() + 1.0; t += 0.0137)
    EXPECT_LT((ref.vrp(t) - mpc_vrp(plan, robot, t)).norm(), 1e-12) << "t = " << t;
}

TEST(ReferenceCom, DcmAndComMatchAnRk4Integration) {
  const fd::FootstepPlan plan = test_plan();
  const fd::RobotDescription robot = fd::atlas_like();
  const fm::ReferenceCom ref(plan, robot);
  const double w = ref.omega();
  EXPECT_NEAR(w, std::sqrt(fd::kGravity / robot.com_height), 1e-15);
  const double T = plan.duration(), h = 1e-3;
  const int n = static_cast<int>(std::round(T / h));
  ASSERT_NEAR(n * h, T, 1e-9);
  auto y = [&](double t) { return mpc_vrp(plan, robot, t); };
  // DCM backward from rest at the end (the bounded solution: ξ = y after the end).
  std::vector<Eigen::Vector2d> xi(static_cast<std::size_t>(n + 1));
  xi[static_cast<std::size_t>(n)] = y(T + 1.0);
  for (int k = n; k > 0; --k) {
    const double t = k * h;
    auto f = [&](double s, const Eigen::Vector2d& x) -> Eigen::Vector2d { return w * (x - y(s)); };
    const Eigen::Vector2d x = xi[static_cast<std::size_t>(k)];
    const Eigen::Vector2d k1 = f(t, x), k2 = f(t - h / 2, x - h / 2 * k1),
                          k3 = f(t - h / 2, x - h / 2 * k2), k4 = f(t - h, x - h * k3);
    xi[static_cast<std::size_t>(k - 1)] = x - h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  double max_dcm = 0.0;
  for (int k = 0; k <= n; k += 7)
    max_dcm = std::max(max_dcm, (ref.dcm(k * h) - xi[static_cast<std::size_t>(k)]).norm());
  EXPECT_LT(max_dcm, 1e-8);
  // CoM by RK4 of x' = w(ξ − x) with ξ from the RK4 grid (every other point as the half step).
  Eigen::Vector2d x = y(0.0);
  double max_com = 0.0;
  const double H = 2 * h;
  for (int k = 0; k + 2 <= n; k += 2) {
    const Eigen::Vector2d& a = xi[static_cast<std::size_t>(k)];
    const Eigen::Vector2d& m = xi[static_cast<std::size_t>(k + 1)];
    const Eigen::Vector2d& b = xi[static_cast<std::size_t>(k + 2)];
    const Eigen::Vector2d k1 = w * (a - x), k2 = w * (m - (x + H / 2 * k1)),
                          k3 = w * (m - (x + H / 2 * k2)), k4 = w * (b - (x + H * k3));
    x += H / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    max_com = std::max(max_com, (ref.com((k + 2) * h) - x).norm());
  }
  EXPECT_LT(max_com, 1e-8);
  // At rest at the end: the CoM comes to the final point.
  EXPECT_LT((ref.com(T + 20.0) - y(T + 1.0)).norm(), 1e-6);
  // The touchdown times are the ends of the swings.
  EXPECT_NEAR(fm::touchdown_time(plan, 1), 2.5 + 2.5 + 0.21 + 2.4, 1e-12);
}

}  // namespace
