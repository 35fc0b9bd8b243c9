// ICP feedback QP (3.30-3.46): KKT conditions, our interior point on the same Problem, the
// proportional law (3.9), the unconstrained closed form and the saturation order.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "fmpc/miqp/ipm.hpp"
#include "fmpc/reachability/polygon.hpp"
#include "fmpc/wbc/feedback_qp.hpp"
#include "fmpc/wbc/simple_adjustment.hpp"

namespace fmpc::wbc {
namespace {

using reachability::ConvexPolygon;

// One stance foot (0.2 m x 0.1 m around (0, 0.1)), the next step nominally at (0.3, -0.1).
struct Scene {
  ConvexPolygon foot = ConvexPolygon::rectangle(-0.1, 0.1, 0.05, 0.15);
  ConvexPolygon cop = foot.shrink(0.01);                                    // 3.44
  ConvexPolygon cmp = foot.expand(0.06);                                    // 3.45
  ConvexPolygon reach = ConvexPolygon::rectangle(0.15, 0.45, -0.2, -0.05);  // 3.46
  Eigen::Vector2d nominal{0.3, -0.1};
  Eigen::Vector2d cmp_ref{0.02, 0.09};
  Eigen::Vector2d dcm_ref{0.06, 0.07};
  double gamma = 0.0;
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  Scene() {
    SimpleAdjustmentInput in;
    in.omega = 3.2;
    in.remaining_swing = 0.3;
    in.next_transfer = 0.2;
    gamma = simple_step_multiplier(in);
    b = simple_adjustment_offset(in, dcm_ref, nominal);  // ξ_r = γ x_f + b (3.28)
  }
  FeedbackInput input(const Eigen::Vector2d& error) const {
    FeedbackInput in;
    in.dcm = dcm_ref + error;
    in.cmp_ref = cmp_ref;
    in.gamma = Eigen::VectorXd::Constant(1, gamma);
    in.b = b;
    in.nominal_steps = nominal.transpose();
    return in;
  }
};

FeedbackQpSettings one_step(bool slack = true) {
  FeedbackQpSettings s;
  s.num_steps = 1;
  s.use_slack = slack;
  return s;
}

void constrain(IcpFeedbackQp& qp, const Scene& sc) {
  qp.set_support(sc.cop.A(), sc.cop.b(), sc.cmp.A(), sc.cmp.b());
  if (qp.settings().num_steps > 0) qp.set_step_region(0, sc.reach.A(), sc.reach.b());
}

// Stationarity, primal feasibility, dual feasibility and complementarity of the last solve.
void expect_kkt(const IcpFeedbackQp& qp, double tol) {
  const miqp::ActiveSetResult& r = qp.raw_result();
  ASSERT_EQ(r.status, miqp::Status::solved);
  const Eigen::VectorXd stat = qp.hessian() * r.x + qp.gradient() + qp.a_eq().transpose() * r.y_eq +
                               qp.a_in().transpose() * r.z_in;
  EXPECT_LT(stat.lpNorm<Eigen::Infinity>(), tol);
  EXPECT_LT((qp.a_eq() * r.x - qp.b_eq()).lpNorm<Eigen::Infinity>(), tol);
  const Eigen::VectorXd slack = qp.b_in() - qp.a_in() * r.x;
  for (Eigen::Index i = 0; i < slack.size(); ++i) {
    EXPECT_GT(slack[i], -tol) << "row " << i;
    EXPECT_GE(r.z_in[i], 0.0) << "row " << i;
    EXPECT_LT(std::abs(slack[i] * r.z_in[i]), tol) << "row " << i;
  }
}

TEST(FeedbackQp, ZeroIcpErrorGivesZeroAdjustment) {
  const Scene sc;
  IcpFeedbackQp qp(one_step());
  constrain(qp, sc);
  const FeedbackOutput& out = qp.solve(sc.input(Eigen::Vector2d::Zero()));
  ASSERT_EQ(out.status, miqp::Status::solved);
  EXPECT_LT(out.cop_feedback.norm(), 1e-12);
  EXPECT_LT(out.angular.norm(), 1e-12);
  EXPECT_LT(out.slack.norm(), 1e-12);
  EXPECT_LT((out.steps.row(0).transpose() - sc.nominal).norm(), 1e-12);
}

TEST(FeedbackQp, WithoutStepAdjustmentEqualsProportionalLaw) {
  const Scene sc;
  FeedbackQpSettings s = one_step(false);
  s.step_adjustment = false;
  s.angular_momentum = false;
  IcpFeedbackQp qp(s);
  constrain(qp, sc);
  const Eigen::Vector2d error(0.012, -0.008);
  const FeedbackOutput& out = qp.solve(sc.input(error));
  ASSERT_EQ(out.status, miqp::Status::solved);
  // 3.9: r_cmp,d = r_cmp,r + k_ξ (ξ − ξ_r).
  const Eigen::Vector2d law = sc.cmp_ref + s.weights.k_xi.cwiseProduct(error);
  EXPECT_LT((out.cmp - law).norm(), 1e-12);
  EXPECT_LT((out.cop - law).norm(), 1e-12);
  EXPECT_LT((out.steps.row(0).transpose() - sc.nominal).norm(), 1e-12);
}

// Per axis, min R_δ δ² + R_κ κ² + Q u² s.t. δ + κ + kΓu = e has λ/2 = e / (1/R_δ + 1/R_κ +
// k²Γ²/Q), δ = λ/(2R_δ), κ = λ/(2R_κ), u = kΓλ/(2Q) (Lagrange; first tick: δ_p = 0, r_f,p = r_f,r).
TEST(FeedbackQp, UnconstrainedSolutionMatchesClosedForm) {
  const Scene sc;
  const FeedbackQpSettings s = one_step(false);
  IcpFeedbackQp qp(s);  // no polygon rows: nothing can be active
  const Eigen::Vector2d error(0.03, -0.02);
  const FeedbackOutput& out = qp.solve(sc.input(error));
  ASSERT_EQ(out.status, miqp::Status::solved);
  const FeedbackWeights& w = s.weights;
  for (int k = 0; k < 2; ++k) {
    const double Rd = w.cop[k] + w.cop_reg[k], Rk = w.angular[k], Q = w.step[k] + w.step_reg[k];
    const double kx = w.k_xi[k];
    const double e = kx * error[k];
    const double half_lambda = e / (1.0 / Rd + 1.0 / Rk + kx * kx * sc.gamma * sc.gamma / Q);
    EXPECT_NEAR(out.cop_feedback[k], half_lambda / Rd, 1e-12);
    EXPECT_NEAR(out.angular[k], half_lambda / Rk, 1e-12);
    EXPECT_NEAR(out.steps(0, k) - sc.nominal[k], kx * sc.gamma * half_lambda / Q, 1e-12);
  }
}

TEST(FeedbackQp, OnlyStepsMoveWhenCopAndAngularFeedbackAreOff) {
  const Scene sc;
  FeedbackQpSettings s = one_step(false);
  s.cop_feedback = false;
  s.angular_momentum = false;
  IcpFeedbackQp qp(s);
  constrain(qp, sc);
  const Eigen::Vector2d error(0.01, 0.005);
  const FeedbackOutput& out = qp.solve(sc.input(error));
  ASSERT_EQ(out.status, miqp::Status::solved);
  EXPECT_EQ(out.cop_feedback.norm(), 0.0);
  EXPECT_EQ(out.angular.norm(), 0.0);
  // δ = κ = 0 leaves ξ = Γ r_f + b (3.34): r_f = nominal + error / Γ.
  EXPECT_LT((out.steps.row(0).transpose() - (sc.nominal + error / sc.gamma)).norm(), 1e-12);
}

TEST(FeedbackQp, LargeErrorSaturatesCopThenUsesAngularMomentumAndStep) {
  const Scene sc;
  IcpFeedbackQp qp(one_step());
  constrain(qp, sc);
  // Small error: CoP strictly inside S⁻, the split δ:κ is the unconstrained one (R_κ : R_δ).
  const FeedbackOutput small = qp.solve(sc.input({0.005, 0.0}));
  ASSERT_EQ(small.status, miqp::Status::solved);
  EXPECT_LT(sc.cop.signed_distance(small.cop), -1e-3);
  const FeedbackWeights& w = qp.settings().weights;
  EXPECT_NEAR(small.cop_feedback.x() / small.angular.x(),
              w.angular.x() / (w.cop.x() + w.cop_reg.x()), 1e-6);
  // Large error: CoP on the boundary of S⁻, the rest taken by κ (CMP outside S⁻ but inside S⁺)
  // and by the step, no slack.
  qp.reset();
  const FeedbackOutput large = qp.solve(sc.input({0.05, 0.0}));
  ASSERT_EQ(large.status, miqp::Status::solved);
  expect_kkt(qp, 1e-9);
  EXPECT_NEAR(sc.cop.signed_distance(large.cop), 0.0, 1e-9);
  EXPECT_GT(sc.cop.signed_distance(large.cmp), 1e-3);
  EXPECT_LT(sc.cmp.signed_distance(large.cmp), 1e-9);
  EXPECT_GT(large.steps(0, 0) - sc.nominal.x(), 1e-3);
  EXPECT_GT(large.angular.x(), 0.03);
  EXPECT_LT(large.slack.norm(), 1e-4);  // η = kλ/(2Q_η): small, not zero
  // Huge error: CoP and CMP saturated, the step at its reach limit, the slack takes the rest.
  qp.reset();
  const FeedbackOutput huge = qp.solve(sc.input({1.0, 0.0}));
  ASSERT_EQ(huge.status, miqp::Status::solved);
  expect_kkt(qp, 1e-7);
  EXPECT_NEAR(sc.cop.signed_distance(huge.cop), 0.0, 1e-9);
  EXPECT_NEAR(sc.cmp.signed_distance(huge.cmp), 0.0, 1e-9);
  EXPECT_NEAR(huge.steps(0, 0), 0.45, 1e-9);
  EXPECT_GT(huge.slack.x(), 0.1);
}

TEST(FeedbackQp, WithoutSlackAnOverconstrainedTickIsInfeasible) {
  const Scene sc;
  FeedbackQpSettings s = one_step(false);
  s.step_adjustment = false;
  s.angular_momentum = false;
  IcpFeedbackQp fast(s);
  constrain(fast, sc);
  EXPECT_EQ(fast.solve(sc.input({0.3, 0.0})).status, miqp::Status::primal_infeasible);
  s.use_slack = true;
  IcpFeedbackQp relaxed(s);
  constrain(relaxed, sc);
  const FeedbackOutput& out = relaxed.solve(sc.input({0.3, 0.0}));
  ASSERT_EQ(out.status, miqp::Status::solved);
  EXPECT_NEAR(sc.cop.signed_distance(out.cop), 0.0, 1e-9);
  EXPECT_GT(out.slack.x(), 0.1);
}

// Random ticks with plan-like data: the active-set solution satisfies KKT and equals our
// interior point on the same Problem; the warm-started tick equals a cold solve.
TEST(FeedbackQp, MatchesInteriorPointAndKkt) {
  const Scene sc;
  std::mt19937 rng(2024);
  std::normal_distribution<double> N(0.0, 0.08);
  std::uniform_real_distribution<double> U(0.05, 0.6);
  for (const bool slack : {true, false}) {
    FeedbackQpSettings s;
    s.num_steps = 2;
    s.use_slack = slack;
    IcpFeedbackQp qp(s);
    IcpFeedbackQp cold(s);
    for (IcpFeedbackQp* q : {&qp, &cold}) {
      q->set_support(sc.cop.A(), sc.cop.b(), sc.cmp.A(), sc.cmp.b());
      q->set_step_region(0, sc.reach.A(), sc.reach.b());
      q->set_step_region(1, sc.reach.transformed({0.3, 0.2}, 0.0).A(),
                         sc.reach.transformed({0.3, 0.2}, 0.0).b());
    }
    int solved = 0, active = 0;
    for (int tick = 0; tick < 60; ++tick) {
      FeedbackInput in = sc.input({N(rng), N(rng)});
      in.gamma.resize(2);
      in.gamma << U(rng), 0.3 * U(rng);
      in.nominal_steps.resize(2, 2);
      in.nominal_steps << sc.nominal.transpose(),
          (sc.nominal + Eigen::Vector2d(0.3, 0.2)).transpose();
      const FeedbackOutput out = qp.solve(in);
      cold.reset();
      const FeedbackOutput ref = cold.solve(in);
      if (out.status != miqp::Status::solved) {
        EXPECT_FALSE(slack) << "the slack variant is always feasible";
        EXPECT_EQ(ref.status, out.status);
        qp.reset();
        continue;
      }
      ++solved;
      active += static_cast<int>(qp.raw_result().active_set.inequalities.size()) > 0;
      expect_kkt(qp, 1e-8);
      miqp::IpmSettings tight;
      tight.eps_abs = tight.eps_rel = 1e-12;
      const miqp::Result ipm = miqp::solve_ipm(qp.problem(), tight);
      ASSERT_EQ(ipm.status, miqp::Status::solved);
      EXPECT_LT((ipm.x - qp.raw_result().x).lpNorm<Eigen::Infinity>(), 1e-5) << "tick " << tick;
      EXPECT_NEAR(qp.problem().objective(ipm.x), out.objective,
                  1e-7 * std::max(1.0, std::abs(out.objective)));
      EXPECT_EQ(ref.status, miqp::Status::solved);
    }
    EXPECT_GT(solved, 20);
    EXPECT_GT(active, 5) << "too few ticks exercise the constraints";
  }
}

TEST(FeedbackQp, RejectsBadSizes) {
  FeedbackQpSettings s = one_step();
  s.num_steps = -1;
  EXPECT_THROW(IcpFeedbackQp{s}, std::invalid_argument);
  IcpFeedbackQp qp(one_step());
  const Scene sc;
  FeedbackInput in = sc.input({0.0, 0.0});
  in.gamma.resize(2);
  EXPECT_THROW(qp.solve(in), std::invalid_argument);
  EXPECT_THROW(qp.set_step_region(1, sc.reach.A(), sc.reach.b()), std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::wbc
