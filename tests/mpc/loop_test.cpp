// Tests of the chapter 2 MPC in the closed loop: ω(t) of the CoM height plan in every solve
// (2.11, time-varying operators, ERRATA 2.21) and the CMP leaving the CoP by the configured
// margin when the MPC's VRP leaves the support (Figure 2.23, 2.15; mpc/src/angular_momentum.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "fmpc/dynamics/com_height.hpp"
#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/time_varying_dcm.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/mpc_config.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "fmpc/mpc/angular_momentum.hpp"
#include "fmpc/mpc/mpc_problem.hpp"
#include "fmpc/mpc/walking_controller.hpp"
#include "fmpc/reachability/polygon.hpp"

namespace fmpc::mpc {
namespace {

namespace fd = fmpc::dynamics;
namespace fe = fmpc::experiments;

std::string sim_config(const std::string& name) {
  return std::string(FMPC_SOURCE_DIR) + "/data/sims/" + name;
}

fe::ClosedLoopConfig with_mpc(fe::ClosedLoopConfig c, OmegaMode mode, double cmp_margin) {
  MpcControllerOptions* o = c.mpc();
  EXPECT_NE(o, nullptr);
  o->omega_mode = mode;
  o->cmp_margin = cmp_margin;
  return c;
}

// One MPC solve at time t on `plan`, started from the nominal plan's reverse-time DCM there plus
// `offset` (as `fmpc plan` does), with the given ω (null: constant).
MpcSolution solve_at(const fd::FootstepPlan& plan, const fd::RobotDescription& robot, double t,
                     const fd::OmegaTrajectory* omega, const Eigen::Vector2d& offset,
                     MpcProblem* problem = nullptr) {
  MpcInput in;
  in.plan = plan;
  in.robot = robot;
  in.time = t;
  in.omega = omega;
  const MpcWeights w = table_2_2();
  const MpcOptions o;
  MpcInput probe = in;
  probe.dcm = Eigen::Vector2d::Zero();
  const MpcProblem p0 = build_problem(probe, w, o);
  const MpcSolution nominal = decode(p0, p0.nominal_point());
  in.dcm = nominal.dcm_reference().col(0) + offset;
  const double gain = p0.dcm_rate_gain()(0);
  in.dcm_velocity = gain * (in.dcm - nominal.vrp_reference().col(0));
  const MpcProblem mp = build_problem(in, w, o);
  if (problem != nullptr) *problem = mp;
  return solve(mp);
}

// The cinder-block plan and robot of data/sims/escher_mpc_cinder_blocks.yaml.
fe::ClosedLoopConfig cinder_config() {
  return fe::load_closed_loop_config(sim_config("escher_mpc_cinder_blocks.yaml"));
}

TEST(MpcLoopOmega, CinderBlockOmegaDiffersFromTheConstantOneByMoreThanFivePercent) {
  const fe::ClosedLoopConfig c = cinder_config();
  MpcWalkingController ctl(c.mpc() ? *c.mpc() : MpcControllerOptions{}, c.terrain);
  fd::ControllerContext ctx;
  ctx.robot = c.robot;
  ctx.plan = c.plan;
  double max_rel = 0.0;
  const double constant = std::sqrt(fd::kGravity / c.robot.com_height);
  ctl.set_observer([&](const MpcProblem& p, const MpcSolution&, const SolveRecord&) {
    for (Eigen::Index k = 0; k < p.omega().size(); ++k)
      max_rel = std::max(max_rel, std::abs(p.omega()(k) / constant - 1.0));
  });
  ctl.reset(ctx);
  ASSERT_NE(ctl.omega(), nullptr);
  // Ticks over the first 4 s (the blocks start with the first step) at rest: the MPC's samples.
  for (int i = 0; i * 0.05 < 4.0; ++i) {
    fd::WalkingObservation obs;
    obs.time = i * 0.05;
    obs.com = Eigen::Vector3d(0.0, 0.0, c.robot.com_height);
    obs.left_foot = c.plan.initial_left;
    obs.right_foot = c.plan.initial_right;
    ctl.tick(obs);
  }
  std::printf("cinder blocks, first 4 s: max |omega/omega_0 - 1| over the MPC's samples %.2f%%\n",
              100.0 * max_rel);
  EXPECT_GT(max_rel, 0.05);
  // omega: constant keeps the constant ω (no trajectory handed to the MPC).
  MpcControllerOptions constant_options = *c.mpc();
  constant_options.omega_mode = OmegaMode::constant;
  MpcWalkingController ctl_c(constant_options, c.terrain);
  ctl_c.reset(ctx);
  EXPECT_EQ(ctl_c.omega(), nullptr);
}

// The decoded DCM of one solve against the CoM model the reduced-order simulator integrates:
// x'' = α²(t)(x − r_cmp) with α² = (z'' + g)/(z − z_support) of the plan's height profile, the
// CMP being the decoded VRP y(t) = ξ(t) − ξ'(t)/D(t) (the DCM piecewise quadratic, its
// acceleration held over each interval, D the MPC's samples) and ξ = x + ẋ/ω. With the MPC's
// ω(t) they agree to 1e-6 over 1 s; with the constant ω they do not (the model/plant mismatch
// on the blocks).
double max_dcm_mismatch(const fd::ComHeightPlan& heights, const fd::OmegaTrajectory& sim_omega,
                        const MpcSolution& s, const fd::OmegaSamples& mpc_omega, double span) {
  const double dt = s.times[1] - s.times[0];
  const int n =
      std::min<int>(static_cast<int>(s.times.size()) - 1, static_cast<int>(std::round(span / dt)));
  auto alpha2 = [&](double t) {
    return (heights.com(t).zdd + fd::kGravity) / (heights.com(t).z - heights.support(t).z);
  };
  auto vrp = [&](double t) {
    const int k = std::clamp(static_cast<int>(std::floor((t - s.times[0]) / dt)), 0, n - 1);
    const double tau = t - s.times[static_cast<std::size_t>(k)];
    const Eigen::Vector2d u = (s.dcm_velocity().col(k + 1) - s.dcm_velocity().col(k)) / dt;
    const Eigen::Vector2d xi = s.dcm().col(k) + tau * s.dcm_velocity().col(k) + 0.5 * tau * tau * u;
    const Eigen::Vector2d xid = s.dcm_velocity().col(k) + tau * u;
    // D(t) as the MPC has it: its samples D_k (those of its VRP 2.18), joined by the plant's
    // shape between them (the plant's D plus the linear interpolation of the differences).
    const double a = tau / dt;
    const double tk = s.times[static_cast<std::size_t>(k)];
    const double r0 = mpc_omega.dcm_rate_gain(k) - sim_omega.dcm_rate_gain(tk);
    const double r1 = mpc_omega.dcm_rate_gain(k + 1) - sim_omega.dcm_rate_gain(tk + dt);
    const double gain = sim_omega.dcm_rate_gain(t) + (1.0 - a) * r0 + a * r1;
    return Eigen::Vector2d(xi - xid / gain);
  };
  // At the samples this is the VRP the MPC decoded (2.18 with its C_k).
  for (int k = 1; k <= n; ++k) {
    const Eigen::Vector2d y = s.dcm().col(k) - s.dcm_velocity().col(k) / mpc_omega.dcm_rate_gain(k);
    EXPECT_LT((y - s.vrp().col(k)).norm(), 1e-9) << k;
  }
  // CoM start: ẋ = 0, x = ξ_0 (any state with ξ_0 = x + ẋ/ω would do).
  Eigen::Vector2d x = s.dcm().col(0), v = Eigen::Vector2d::Zero();
  double t = s.times[0];
  const int sub = 200;
  const double h = dt / sub;
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < sub; ++j) {
      auto f = [&](double tt, const Eigen::Vector2d& p) -> Eigen::Vector2d {
        return alpha2(tt) * (p - vrp(tt));
      };
      const Eigen::Vector2d k1x = v, k1v = f(t, x);
      const Eigen::Vector2d k2x = v + 0.5 * h * k1v, k2v = f(t + 0.5 * h, x + 0.5 * h * k1x);
      const Eigen::Vector2d k3x = v + 0.5 * h * k2v, k3v = f(t + 0.5 * h, x + 0.5 * h * k2x);
      const Eigen::Vector2d k4x = v + h * k3v, k4v = f(t + h, x + h * k3x);
      x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
      v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
      t += h;
    }
    const Eigen::Vector2d xi = x + v / sim_omega.omega(t);
    worst = std::max(worst, (xi - s.dcm().col(k + 1)).norm());
  }
  return worst;
}

TEST(MpcLoopOmega, DecodedDcmMatchesTheSimulatorsTimeVaryingModel) {
  const fe::ClosedLoopConfig c = cinder_config();
  const fd::ComHeightPlan heights = fd::ComHeightPlan::from_plan(c.plan, c.robot.com_height);
  const fd::OmegaTrajectory omega = fd::plan_omega_trajectory(heights, c.plan.duration());
  // Where ω departs most from the constant one (a height change), minus half a second.
  const double constant = std::sqrt(fd::kGravity / c.robot.com_height);
  double t_worst = 0.0, worst = 0.0;
  for (double t = 0.0; t < c.plan.duration(); t += 0.01) {
    if (std::abs(omega.omega(t) - constant) > worst) {
      worst = std::abs(omega.omega(t) - constant);
      t_worst = t;
    }
  }
  const double t0 = std::max(0.0, std::round((t_worst - 0.5) / 0.05) * 0.05);
  MpcProblem p_tv, p_c;
  const Eigen::Vector2d offset(0.02, -0.01);
  const MpcSolution tv = solve_at(c.plan, c.robot, t0, &omega, offset, &p_tv);
  ASSERT_EQ(tv.status, miqp::MipStatus::optimal);
  const double err_tv = max_dcm_mismatch(heights, omega, tv, p_tv.omega_samples(), 1.0);
  EXPECT_LT(err_tv, 1e-6) << "t0 = " << t0;
  const MpcSolution cst = solve_at(c.plan, c.robot, t0, nullptr, offset, &p_c);
  ASSERT_EQ(cst.status, miqp::MipStatus::optimal);
  const double err_c = max_dcm_mismatch(heights, omega, cst, p_c.omega_samples(), 1.0);
  std::printf(
      "cinder blocks t0 %.2f: decoded DCM against the plant model over 1 s: %.2e with "
      "omega(t), %.2e with constant omega\n",
      t0, err_tv, err_c);
  EXPECT_GT(err_c, 1e-3) << "the constant-ω MPC should not match the height-changing plant";
}

TEST(MpcLoopOmega, FlatGroundTimeVaryingEqualsConstantInTheLoop) {
  // On flat ground α is constant, so ω(t) = √(g/z) and both modes walk the same steps.
  fe::ClosedLoopConfig c =
      fe::load_closed_loop_config(sim_config("escher_mpc_push_forward_270n.yaml"));
  const fe::ClosedLoopResult a = fe::run_closed_loop(with_mpc(c, OmegaMode::time_varying, 0.0));
  const fe::ClosedLoopResult b = fe::run_closed_loop(with_mpc(c, OmegaMode::constant, 0.0));
  EXPECT_EQ(a.summary.omega_mode, "time_varying");
  EXPECT_EQ(b.summary.omega_mode, "constant");
  ASSERT_EQ(a.summary.steps.size(), b.summary.steps.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.summary.steps.size(); ++i) {
    const double d = (a.summary.steps[i].achieved - b.summary.steps[i].achieved).norm();
    worst = std::max(worst, d);
    EXPECT_LT(d, 1e-6) << i;
  }
  std::printf(
      "270 N, flat ground: achieved steps of the two omega modes differ by at most %.2e m\n",
      worst);
}

TEST(MpcLoopAngularMomentum, SplitKeepsTheCopOnTheSupportAndTheCmpWithinTheMargin) {
  const reachability::ConvexPolygon sq = reachability::ConvexPolygon::rectangle(0, 1, 0, 1);
  const CopCmpSplit in = split_vrp(Eigen::Vector2d(0.3, 0.4), sq, 0.1);
  EXPECT_EQ(in.cop, Eigen::Vector2d(0.3, 0.4));
  EXPECT_EQ(in.cmp, in.cop);
  EXPECT_EQ(in.cmp_outside_support, 0.0);
  // 0.05 beyond the right edge: the CoP on the edge, the CMP at the VRP.
  const CopCmpSplit near = split_vrp(Eigen::Vector2d(1.05, 0.5), sq, 0.1);
  EXPECT_NEAR((near.cop - Eigen::Vector2d(1.0, 0.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((near.cmp - Eigen::Vector2d(1.05, 0.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(near.cmp_outside_support, 0.05, 1e-12);
  // 0.3 beyond: the CMP stops at the margin.
  const CopCmpSplit far = split_vrp(Eigen::Vector2d(1.3, 0.5), sq, 0.1);
  EXPECT_NEAR((far.cmp - Eigen::Vector2d(1.1, 0.5)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(far.cmp_outside_support, 0.1, 1e-9);
  // No margin: the CMP stays on the CoP.
  const CopCmpSplit none = split_vrp(Eigen::Vector2d(1.3, 0.5), sq, 0.0);
  EXPECT_EQ(none.cmp, none.cop);
  EXPECT_THROW(split_vrp(Eigen::Vector2d(1.3, 0.5), sq, -0.1), std::invalid_argument);
  EXPECT_THROW(split_vrp(Eigen::Vector2d(NAN, 0.5), sq, 0.1), std::invalid_argument);
}

TEST(MpcLoopAngularMomentum, PushOf270NUsesTheMarginAndNeedsASmallerStepAdjustment) {
  const fe::ClosedLoopConfig c =
      fe::load_closed_loop_config(sim_config("escher_mpc_push_forward_270n.yaml"));
  const fe::ClosedLoopResult off = fe::run_closed_loop(with_mpc(c, OmegaMode::time_varying, 0.0));
  const fe::ClosedLoopResult on = fe::run_closed_loop(with_mpc(c, OmegaMode::time_varying, -1.0));
  std::printf(
      "270 N: largest step adjustment %.2f cm with the CMP margin off, %.2f cm with it "
      "on (CMP up to %.2f cm outside the support, margin %.2f cm)\n",
      100.0 * off.summary.max_step_adjustment_m, 100.0 * on.summary.max_step_adjustment_m,
      100.0 * on.summary.max_cmp_outside_support_m, 100.0 * c.robot.cmp_margin);
  EXPECT_FALSE(off.summary.fell);
  EXPECT_FALSE(on.summary.fell);
  EXPECT_EQ(off.summary.max_cmp_outside_support_m, 0.0);
  EXPECT_GT(on.summary.max_cmp_outside_support_m, 0.01);
  EXPECT_LE(on.summary.max_cmp_outside_support_m, c.robot.cmp_margin + 1e-9);
  EXPECT_LT(on.summary.max_step_adjustment_m, off.summary.max_step_adjustment_m - 0.005)
      << "on " << on.summary.max_step_adjustment_m << " off " << off.summary.max_step_adjustment_m;
}

TEST(MpcLoopConfig, OmegaAndCmpMarginKeysAreReadAndCheckedWithTheirLine) {
  auto parse = [](const std::string& text) {
    return fe::parse_mpc_controller_options(fe::load_yaml_string(text, "c.yaml"), "c.yaml");
  };
  EXPECT_EQ(parse("{type: mpc}").omega_mode, OmegaMode::time_varying);
  EXPECT_EQ(parse("{type: mpc, omega: constant}").omega_mode, OmegaMode::constant);
  EXPECT_EQ(parse("{type: mpc, cmp_margin: robot}").cmp_margin, -1.0);
  EXPECT_EQ(parse("{type: mpc, cmp_margin: 0}").cmp_margin, 0.0);
  EXPECT_EQ(parse("{type: mpc, cmp_margin: 0.05}").cmp_margin, 0.05);
  try {
    parse("type: mpc\nomega: varying\n");
    FAIL() << "expected a ConfigError";
  } catch (const fe::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("c.yaml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("omega"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse("{type: mpc, cmp_margin: -0.1}"), fe::ConfigError);
}

}  // namespace
}  // namespace fmpc::mpc
