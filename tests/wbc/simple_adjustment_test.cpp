// Simple step adjustment (3.22-3.29) against the LIPM closed form (cosh/sinh CoM solution).

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "fmpc/dynamics/lipm.hpp"
#include "fmpc/wbc/simple_adjustment.hpp"

namespace fmpc::wbc {
namespace {

SimpleAdjustmentInput input() {
  SimpleAdjustmentInput in;
  in.omega = 3.3;
  in.remaining_swing = 0.37;
  in.next_transfer = 0.25;
  in.transfer_split = 0.4;
  return in;
}

// ICP of a LIPM state (3.1) that starts with ICP dcm and evolves under a constant CMP for T.
Eigen::Vector2d lipm_icp_after(const Eigen::Vector2d& com, const Eigen::Vector2d& dcm,
                               const Eigen::Vector2d& cmp, double omega, double T) {
  dynamics::LipmState s;
  s.com = com;
  s.com_velocity = omega * (dcm - com);
  const dynamics::LipmState e = dynamics::lipm_evolve(s, cmp, omega, T);
  return e.com + e.com_velocity / omega;
}

TEST(SimpleAdjustment, CornerPredictionMatchesLipm) {
  const SimpleAdjustmentInput in = input();
  const Eigen::Vector2d dcm(0.12, 0.05), cmp(0.03, 0.08), com(0.05, 0.07);
  const double T = in.remaining_swing + in.transfer_split * in.next_transfer;
  EXPECT_LT(
      (predicted_corner_icp(in, dcm, cmp) - lipm_icp_after(com, dcm, cmp, in.omega, T)).norm(),
      1e-12);
}

TEST(SimpleAdjustment, ShiftedCornerRecursedBackMatchesGammaTimesShift) {
  const SimpleAdjustmentInput in = input();
  const Eigen::Vector2d dcm(0.12, 0.05), cmp(0.03, 0.08), com(0.0, 0.0);
  const double T = in.remaining_swing + in.transfer_split * in.next_transfer;
  const Eigen::Vector2d shift(0.07, -0.11);  // x_f - x_f,r (3.24)
  const Eigen::Vector2d corner = predicted_corner_icp(in, dcm, cmp) + shift;
  // Backward in time with the LIPM closed form (3.25): negative duration.
  const Eigen::Vector2d adjusted = lipm_icp_after(com, corner, cmp, in.omega, -T);
  const double gamma = simple_step_multiplier(in);
  EXPECT_LT((adjusted - (dcm + gamma * shift)).norm(), 1e-12);
  const Eigen::Vector2d nominal(0.3, 0.12);
  const Eigen::Vector2d b = simple_adjustment_offset(in, dcm, nominal);
  EXPECT_LT((gamma * (nominal + shift) + b - adjusted).norm(), 1e-12);  // 3.27-3.28
}

TEST(SimpleAdjustment, SafetyFactorScalesGamma) {
  SimpleAdjustmentInput in = input();
  const double g1 = simple_step_multiplier(in);
  in.safety_factor = 1.3;
  EXPECT_NEAR(simple_step_multiplier(in), 1.3 * g1, 1e-15);
  EXPECT_NEAR(g1, std::exp(-in.omega * (0.37 + 0.4 * 0.25)), 1e-15);
}

TEST(SimpleAdjustment, RejectsInvalidInput) {
  SimpleAdjustmentInput in = input();
  in.remaining_swing = -0.1;
  EXPECT_THROW(simple_step_multiplier(in), std::invalid_argument);
  in = input();
  in.transfer_split = 1.5;
  EXPECT_THROW(simple_step_multiplier(in), std::invalid_argument);
  in = input();
  in.safety_factor = 0.0;
  EXPECT_THROW(simple_step_multiplier(in), std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::wbc
