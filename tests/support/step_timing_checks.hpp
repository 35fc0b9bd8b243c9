#pragma once
/// @file step_timing_checks.hpp
/// Shared pieces of the chapter 4 step-timing tests (flat ground and stairs): the Atlas-like
/// leg, the slow gait their plans use, and the CoM at a touchdown integrated independently of the
/// planner's closed forms (4.5, 4.7).

#include <cmath>
#include <cstddef>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/wbc/step_timing.hpp"

namespace fmpc_test {

/// The leg of the Atlas-like robot description.
inline fmpc::wbc::LegGeometry atlas_leg() {
  return fmpc::wbc::LegGeometry::from_robot(fmpc::dynamics::atlas_like());
}

/// A slow gait (2.5 s swing and transfers): the CoM settles over each foot, so a touchdown's
/// knee bend is set by the step geometry.
inline fmpc::dynamics::GaitTiming slow_gait() {
  fmpc::dynamics::GaitTiming g;
  g.swing_time = 2.5;
  g.transfer_time = 2.5;
  g.final_transfer_time = 2.5;
  return g;
}

/// CoM at the touchdown of `step` integrated by RK4 (1 ms steps) on x' = ω(ξ − x) from the
/// planner's ICP, the CoM starting at rest on the initial ICP.
inline Eigen::Vector2d integrated_touchdown_com(const fmpc::dynamics::IcpPlanner& planner,
                                                std::size_t step) {
  const double omega = planner.settings().omega;
  const double t_end = planner.transfer_start(step + 1);
  const int n = static_cast<int>(std::ceil(t_end / 1e-3));
  const double dt = t_end / n;
  Eigen::Vector2d x = planner.initial_dcm();
  auto rate = [&](double t, const Eigen::Vector2d& p) -> Eigen::Vector2d {
    return omega * (planner.sample(t).dcm - p);
  };
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const Eigen::Vector2d k1 = rate(t, x);
    const Eigen::Vector2d k2 = rate(t + 0.5 * dt, x + 0.5 * dt * k1);
    const Eigen::Vector2d k3 = rate(t + 0.5 * dt, x + 0.5 * dt * k2);
    const Eigen::Vector2d k4 = rate(t + dt, x + dt * k3);
    x += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

}  // namespace fmpc_test
