// Swing-time gradient descent (3.47-3.51 with ERRATA 3.49, 3.51): closed-form minima, resuming
// across ticks, the minimum swing time, and the feedback-QP cost against grid enumeration.

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "fmpc/reachability/polygon.hpp"
#include "fmpc/wbc/feedback_qp.hpp"
#include "fmpc/wbc/simple_adjustment.hpp"
#include "fmpc/wbc/swing_descent.hpp"

namespace fmpc::wbc {
namespace {

SwingDescentSettings many(int iterations) {
  SwingDescentSettings s;
  s.iterations_per_tick = iterations;
  return s;
}

TEST(SwingDescent, ReachesQuadraticMinimum) {
  SwingTimeDescent d(many(500));
  d.start(1.4);
  const auto cost = [](double T) { return 3.0 * (T - 0.75) * (T - 0.75) + 0.1; };
  // Ends by a small gradient or because no halving decreases the cost any more (at the
  // rounding level); the forward difference is biased by 3 δT, the fixed point is 0.75 − δT/2.
  EXPECT_NE(d.iterate(cost), DescentStatus::budget_exhausted);
  EXPECT_NEAR(d.time(), 0.75, 1e-4);
}

TEST(SwingDescent, ResumingTickByTickEqualsOneLongRun) {
  const auto cost = [](double T) { return std::exp(2.0 * (0.6 - T)) + 4.0 * T; };
  SwingTimeDescent once(many(7));
  once.start(1.2);
  EXPECT_EQ(once.iterate(cost), DescentStatus::budget_exhausted);
  SwingTimeDescent ticks(many(1));
  ticks.start(1.2);
  for (int k = 0; k < 7; ++k) ticks.iterate(cost);
  EXPECT_EQ(ticks.time(), once.time());
  EXPECT_LT(once.time(), 1.2);
}

TEST(SwingDescent, StopsAtMinimumSwingTime) {
  SwingDescentSettings s = many(200);
  s.min_time = 0.6;
  SwingTimeDescent d(s);
  d.start(0.9);
  const DescentStatus st = d.iterate([](double T) { return (T - 0.2) * (T - 0.2); });
  EXPECT_NE(st, DescentStatus::budget_exhausted);
  EXPECT_EQ(d.time(), 0.6);
}

// J_total(T) = feedback QP optimum with the simple adjustment at swing time T (3.47) plus
// R_t (T − T_desired)² (3.48), for a forward push during swing; the reference ICP and γ follow
// the constant-CMP closed form (3.22-3.29). The descent must find the grid minimum.
TEST(SwingDescent, FeedbackQpCostMatchesGridMinimum) {
  const double omega = 3.2, elapsed = 0.2, transfer = 0.25, T_desired = 0.8, R_t = 0.5;
  const Eigen::Vector2d cmp_ref(0.02, 0.09), nominal(0.35, -0.1), corner(0.25, 0.0);
  const Eigen::Vector2d push(0.06, 0.0);
  FeedbackQpSettings s;
  s.num_steps = 1;
  IcpFeedbackQp qp(s);
  const auto foot = reachability::ConvexPolygon::rectangle(-0.1, 0.1, 0.05, 0.15);
  qp.set_support(foot.shrink(0.01).A(), foot.shrink(0.01).b(), foot.expand(0.05).A(),
                 foot.expand(0.05).b());
  const auto cost = [&](double T) {
    SimpleAdjustmentInput in;
    in.omega = omega;
    in.remaining_swing = std::max(0.0, T - elapsed);
    in.next_transfer = transfer;
    const double gamma = simple_step_multiplier(in);
    // Reference ICP now: the corner recursed back through the constant CMP (3.25).
    const Eigen::Vector2d ref = cmp_ref + gamma * (corner - cmp_ref);
    FeedbackInput fi;
    fi.dcm = cmp_ref + std::exp(omega * elapsed) * (Eigen::Vector2d(0.03, 0.09) - cmp_ref) + push;
    fi.cmp_ref = cmp_ref;
    fi.gamma = Eigen::VectorXd::Constant(1, gamma);
    fi.b = ref - gamma * nominal;
    fi.nominal_steps = nominal.transpose();
    qp.reset();
    const FeedbackOutput& out = qp.solve(fi);
    EXPECT_EQ(out.status, miqp::Status::solved);
    return out.objective + R_t * (T - T_desired) * (T - T_desired);
  };
  double best_T = 0.0, best = 1e300;
  for (double T = 0.3; T <= 1.2; T += 1e-4) {
    const double v = cost(T);
    if (v < best) best = v, best_T = T;
  }
  SwingDescentSettings ds = many(400);
  ds.gain = 0.02;
  SwingTimeDescent d(ds);
  d.start(T_desired);
  d.iterate(cost);
  EXPECT_NEAR(d.time(), best_T, 2e-3);
  EXPECT_LT(best_T, T_desired - 0.02) << "the push should shorten the swing";
  EXPECT_LT(cost(d.time()), cost(T_desired));
}

TEST(SwingDescent, RejectsInvalidSettings) {
  SwingDescentSettings s;
  s.max_time = s.min_time;
  EXPECT_THROW(SwingTimeDescent{s}, std::invalid_argument);
  s = SwingDescentSettings{};
  s.gain = -1.0;
  EXPECT_THROW(SwingTimeDescent{s}, std::invalid_argument);
  EXPECT_EQ(to_string(DescentStatus::stalled), "stalled");
}

}  // namespace
}  // namespace fmpc::wbc
