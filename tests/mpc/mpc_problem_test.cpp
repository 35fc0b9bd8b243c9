// Tests of the chapter 2 MPC problem data (mpc::build_problem), its decoding and its solve.
#include "fmpc/mpc/mpc_problem.hpp"
#include "fmpc/mpc/receding_horizon.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "fmpc/dynamics/time_varying_dcm.hpp"
#include "fmpc/miqp/bonmin_adapter.hpp"
#include "fmpc/miqp/cbf_reader.hpp"
#include "fmpc/miqp/cbf_writer.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/reachability/two_circle.hpp"

namespace fmpc::mpc {
namespace {

using dynamics::FootstepPlan;
using dynamics::PhaseKind;
using dynamics::Side;

dynamics::GaitTiming slow_timing() {
  dynamics::GaitTiming t;
  t.swing_time = 1.125;
  t.transfer_time = 0.375;
  t.final_transfer_time = 0.375;
  return t;
}

FootstepPlan straight_plan() { return dynamics::straight_walking(4, 0.2, 0.25, slow_timing()); }

// Independent CoP/VRP reference (2.16) from the plan's timeline: each swing holds the stance
// foot's CoP point, each transfer blends with a quintic from the previous point to the next.
Eigen::Vector2d cop_of(const dynamics::FootPose& f, Side side,
                       const dynamics::RobotDescription& robot, double offset) {
  const double c = std::cos(f.yaw), s = std::sin(f.yaw);
  const double lx = robot.sole_center_x();
  const double ly = robot.sole_center_y() + (side == Side::left ? -offset : offset);
  return f.position.head<2>() + Eigen::Vector2d(c * lx - s * ly, s * lx + c * ly);
}

Eigen::Vector2d vrp_direct(const FootstepPlan& plan, const dynamics::RobotDescription& robot,
                           double offset, double t) {
  const std::vector<dynamics::Phase> phases = dynamics::timeline(plan);
  const std::size_t n = plan.steps.size();
  const Eigen::Vector2d start = 0.5 * (cop_of(plan.initial_left, Side::left, robot, offset) +
                                       cop_of(plan.initial_right, Side::right, robot, offset));
  const Eigen::Vector2d end =
      0.5 * (cop_of(plan.foot_before(Side::left, n), Side::left, robot, offset) +
             cop_of(plan.foot_before(Side::right, n), Side::right, robot, offset));
  Eigen::Vector2d previous = start;
  for (std::size_t p = 0; p < phases.size(); ++p) {
    const dynamics::Phase& ph = phases[p];
    Eigen::Vector2d target = end;
    if (ph.kind != PhaseKind::final_transfer) {
      target = cop_of(ph.stance, ph.stance_side, robot, offset);
    }
    if (t < ph.t_end) {
      if (ph.kind == PhaseKind::swing) return target;
      const double tau = std::clamp((t - ph.t_begin) / (ph.t_end - ph.t_begin), 0.0, 1.0);
      const double beta = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
      return (1.0 - beta) * previous + beta * target;
    }
    previous = target;
  }
  return end;
}

// Nominal DCM at t by reverse Heun integration (ERRATA 2.21) of the independent reference from
// the plan's end at rest, written as an explicit loop.
Eigen::Vector2d nominal_dcm(const FootstepPlan& plan, const dynamics::RobotDescription& robot,
                            double offset, double t, double dt) {
  const double omega = std::sqrt(dynamics::kGravity / robot.com_height);
  const double T = plan.duration();
  const int n = static_cast<int>(std::ceil((T - t) / dt));
  Eigen::Vector2d xi = vrp_direct(plan, robot, offset, T + 1.0);
  for (int k = n; k >= 1; --k) {
    const Eigen::Vector2d yk = k == n ? vrp_direct(plan, robot, offset, T + 1.0)
                                      : vrp_direct(plan, robot, offset, t + k * dt);
    const Eigen::Vector2d yk1 = vrp_direct(plan, robot, offset, t + (k - 1) * dt);
    const Eigen::Vector2d pred = xi - dt * omega * (xi - yk);
    xi = xi - 0.5 * dt * (omega * (xi - yk) + omega * (pred - yk1));
  }
  return xi;
}

struct Scenario {
  MpcInput input;
  MpcWeights weights;
  MpcOptions options;
};

// Midway through the first swing of the straight 4-step walk, on the nominal DCM.
Scenario nominal_scenario(int steps = 2) {
  Scenario s;
  s.input.plan = straight_plan();
  s.input.robot = dynamics::escher_like();
  s.input.time = 0.375 + 0.5;
  s.weights = table_2_1(1);
  s.options.integral_weights = false;  // the direct costs below sum per sample
  s.weights.steps = steps;
  const double omega = std::sqrt(dynamics::kGravity / s.input.robot.com_height);
  s.input.dcm = nominal_dcm(s.input.plan, s.input.robot, s.options.cop_inward_offset, s.input.time,
                            s.options.dt);
  s.input.dcm_velocity =
      omega * (s.input.dcm -
               vrp_direct(s.input.plan, s.input.robot, s.options.cop_inward_offset, s.input.time));
  return s;
}

// Direct cost of 2.35 from a forward simulation of 2.17-2.18 (explicit loop, no operators).
double direct_cost(const MpcProblem& mp, const Scenario& s, const Eigen::VectorXd& x) {
  const int N = mp.samples;
  const double dt = mp.dt;
  const double omega0 = std::sqrt(dynamics::kGravity / s.input.robot.com_height);
  const MpcWeights& w = s.weights;
  FootstepPlan moved = s.input.plan;
  for (const StepVars& v : mp.steps) {
    moved.steps[v.plan_index].position.x() = x[v.px];
    moved.steps[v.plan_index].position.y() = x[v.py];
  }
  double cost = 0.0;
  for (int axis = 0; axis < 2; ++axis) {
    const int u0 = axis == 0 ? mp.ux : mp.uy;
    double xi = axis == 0 ? s.input.dcm.x() : s.input.dcm.y();
    double xid = axis == 0 ? s.input.dcm_velocity.x() : s.input.dcm_velocity.y();
    for (int k = 0; k < N; ++k) {
      const double u = x[u0 + k];
      xi += dt * xid + 0.5 * dt * dt * u;
      xid += dt * u;
      const double t = mp.t0 + (k + 1) * dt;
      const double om = s.input.omega ? s.input.omega->omega(t) : omega0;
      const double omd = s.input.omega ? s.input.omega->omega_dot(t) : 0.0;
      const double y = xi - om / (om * om - omd) * xid;  // 2.18
      const double yref = vrp_direct(moved, s.input.robot, s.options.cop_inward_offset, t)[axis];
      cost +=
          0.5 * w.q_v * (y - yref) * (y - yref) + 0.5 * w.q_xi * xid * xid + 0.5 * w.r_xi * u * u;
    }
    cost += 0.5 * w.q_f * std::pow(xi - mp.dcm_final[axis], 2);
  }
  for (std::size_t i = 0; i < mp.steps.size(); ++i) {
    const StepVars& v = mp.steps[i];
    const Eigen::Vector2d p(x[v.px], x[v.py]);
    cost += 0.5 * w.r_f * (p - mp.nominal_steps[i]).squaredNorm() +
            0.5 * w.q_fp * (p - mp.previous_steps[i]).squaredNorm() +
            0.5 * w.r_theta * std::pow(x[v.theta] - mp.nominal_yaws[i], 2);
  }
  return cost;
}

TEST(MpcProblem, BuiltCostEqualsDirectTrajectoryCost) {
  Scenario s = nominal_scenario(2);
  s.input.previous_steps = {Eigen::Vector2d(0.21, 0.11), Eigen::Vector2d(0.38, -0.14)};
  s.options.eliminate_accelerations = false;  // the accelerations are variables here
  const MpcProblem mp = build_problem(s.input, s.weights, s.options);
  ASSERT_EQ(mp.steps.size(), 2u);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd x = mp.nominal_point();
    for (int k = 0; k < 2 * mp.samples; ++k) x[k] = 0.3 * noise(rng);
    for (const StepVars& v : mp.steps) {
      x[v.px] += 0.05 * noise(rng);
      x[v.py] += 0.05 * noise(rng);
      x[v.theta] += 0.1 * noise(rng);
    }
    const double built = mp.problem.objective(x);
    const double direct = direct_cost(mp, s, x);
    EXPECT_NEAR(built, direct, 1e-9 * std::max(1.0, std::abs(direct))) << "trial " << trial;
  }
}

TEST(MpcProblem, BuiltCostEqualsDirectCostWithTimeVaryingOmega) {
  // ω(t) from a CoM height that varies in time (CVODE, 2.11 backward): C_k varies with k.
  Scenario s = nominal_scenario(2);
  const double h = s.input.robot.com_height;
  const double T = s.input.plan.duration();
  const dynamics::OmegaTrajectory omega(
      [h](double t) { return dynamics::kGravity / (h + 0.05 * std::sin(2.0 * t)); }, 0.0, T + 1.0);
  s.input.omega = &omega;
  s.options.eliminate_accelerations = false;
  const MpcProblem mp = build_problem(s.input, s.weights, s.options);
  ASSERT_GT(std::abs(mp.omega_dot()[3]), 1e-3);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  Eigen::VectorXd x = mp.nominal_point();
  for (int k = 0; k < 2 * mp.samples; ++k) x[k] = 0.3 * noise(rng);
  for (const StepVars& v : mp.steps) {
    x[v.px] += 0.05 * noise(rng);
    x[v.py] += 0.05 * noise(rng);
  }
  const double direct = direct_cost(mp, s, x);
  EXPECT_NEAR(mp.problem.objective(x), direct, 1e-9 * std::max(1.0, std::abs(direct)));
}

TEST(MpcProblem, TerminalDcmMatchesContinuousReverseIntegration) {
  // ξ_f (Heun on Δt) against CVODE reverse integration of 2.13 (corrected) of the same VRP.
  const Scenario s = nominal_scenario(1);
  const MpcProblem mp = build_problem(s.input, s.weights, s.options);
  const double h = s.input.robot.com_height;
  const double T = s.input.plan.duration();
  const dynamics::OmegaTrajectory omega([h](double) { return dynamics::kGravity / h; }, 0.0,
                                        T + 1.0);
  std::vector<double> breaks;
  for (const dynamics::Phase& ph : dynamics::timeline(s.input.plan)) breaks.push_back(ph.t_end);
  const double t_end = mp.t0 + mp.samples * mp.dt;
  const auto vrp = [&](double t) {
    const Eigen::Vector2d y = vrp_direct(s.input.plan, s.input.robot, 0.02, t);
    return Eigen::Vector3d(y.x(), y.y(), 0.0);
  };
  const Eigen::Vector2d rest = vrp_direct(s.input.plan, s.input.robot, 0.02, T + 1.0);
  const Eigen::Matrix3Xd xi = dynamics::reverse_dcm_trajectory(
      omega, vrp, Eigen::Vector3d(rest.x(), rest.y(), 0.0), T, {t_end}, breaks);
  EXPECT_NEAR(mp.dcm_final.x(), xi(0, 0), 5e-3);
  EXPECT_NEAR(mp.dcm_final.y(), xi(1, 0), 5e-3);
}

TEST(MpcProblem, WindowEndsAfterDoubleSupportOfStepMPlusOneAndShrinksAtPlanEnd) {
  Scenario s = nominal_scenario(2);
  MpcProblem mp = build_problem(s.input, s.weights, s.options);
  // Steps 0, 1 adjustable; the window ends at the swing start of step 3.
  const double expected_end = 0.375 + 3 * 1.5;
  EXPECT_NEAR(mp.t0 + mp.samples * mp.dt, expected_end, mp.dt);
  s.weights.steps = 8;
  mp = build_problem(s.input, s.weights, s.options);
  EXPECT_EQ(mp.steps.size(), 4u);
  EXPECT_NEAR(mp.t0 + mp.samples * mp.dt, s.input.plan.duration(), mp.dt);
}

MpcSolution solve_tight(const MpcProblem& mp) {
  miqp::BnbSettings settings = default_bnb_settings();
  settings.rel_gap = 1e-8;
  // The relaxations too: a root whose rounded relaxation closes the gap returns that point, as
  // accurate as the node solve, and the expanded forms are flat enough in the steps that 1e-8
  // leaves ~1e-5 m in them.
  settings.ipm.eps_abs = settings.ipm.eps_rel = 1e-10;
  return solve(mp, settings);
}

Scenario pushed_scenario(const Eigen::Vector2d& push) {
  Scenario s = nominal_scenario(2);
  s.input.dcm += push;
  return s;
}

TEST(MpcProblem, FixedNominalSegmentMatchesDirectConvexSolveAndEnumeration) {
  const Scenario s = pushed_scenario(Eigen::Vector2d(0.05, 0.12));
  const MpcProblem mp = build_problem(s.input, s.weights, s.options);
  const StepVars& v = mp.steps[0];
  ASSERT_GE(v.c, 0);
  const int L = mp.sin_cos[0].segments();
  ASSERT_EQ(v.num_binaries, 2 * L);
  miqp::IpmSettings ipm;
  ipm.eps_abs = ipm.eps_rel = 1e-9;
  auto fixed = [&](int ls, int lc) {
    miqp::Problem p = mp.problem;
    for (int l = 0; l < L; ++l) {
      p.lb[v.first_binary + l] = p.ub[v.first_binary + l] = l == ls ? 1.0 : 0.0;
      p.lb[v.first_binary + L + l] = p.ub[v.first_binary + L + l] = l == lc ? 1.0 : 0.0;
    }
    return p;
  };
  // Binaries fixed to the nominal yaw's segment: B&B against a direct convex solve.
  const int nominal_seg = mp.sin_cos[0].segment_of(mp.nominal_yaws[0]);
  miqp::Problem fixed_mip = fixed(nominal_seg, nominal_seg);
  miqp::Problem fixed_convex = fixed_mip;
  fixed_convex.integer_vars.clear();
  const miqp::BnbResult bnb_fixed = miqp::solve_bnb(fixed_mip);
  const miqp::Result direct = miqp::solve_ipm(fixed_convex, ipm);
  ASSERT_EQ(bnb_fixed.status, miqp::MipStatus::optimal);
  ASSERT_EQ(direct.status, miqp::Status::solved);
  const double scale = std::max(1.0, std::abs(fixed_convex.objective(direct.x) - mp.problem.r));
  EXPECT_NEAR(bnb_fixed.objective, fixed_convex.objective(direct.x), 1e-6 * scale);
  // Full B&B against the enumeration of every (S, C) segment pair.
  double best = std::numeric_limits<double>::infinity();
  for (int ls = 0; ls < L; ++ls) {
    for (int lc = 0; lc < L; ++lc) {
      miqp::Problem p = fixed(ls, lc);
      p.integer_vars.clear();
      const miqp::Result r = miqp::solve_ipm(p, ipm);
      if (r.status == miqp::Status::solved || r.status == miqp::Status::almost_solved) {
        best = std::min(best, p.objective(r.x));
      }
    }
  }
  const MpcSolution sol = solve_tight(mp);
  ASSERT_EQ(sol.status, miqp::MipStatus::optimal);
  EXPECT_NEAR(sol.objective, best, 1e-6 * std::max(1.0, std::abs(best - mp.problem.r)));
}

TEST(MpcProblem, EliminatedAccelerationsGiveTheFullProblemOptimum) {
  // Second method: the MIQCP with the accelerations as variables against the one where they are
  // minimized in closed form (Schur complement); same optimum, steps and accelerations.
  Scenario s = pushed_scenario(Eigen::Vector2d(0.04, -0.1));
  s.input.previous_steps = {Eigen::Vector2d(0.19, 0.12), Eigen::Vector2d(0.41, -0.13)};
  s.options.eliminate_accelerations = false;
  const MpcProblem full = build_problem(s.input, s.weights, s.options);
  s.options.eliminate_accelerations = true;
  const MpcProblem reduced = build_problem(s.input, s.weights, s.options);
  // The reduced problem drops the 2N accelerations and adds 3m residual variables.
  EXPECT_EQ(full.problem.num_vars() + reduced.residuals,
            reduced.problem.num_vars() + 2 * full.samples);
  const MpcSolution a = solve_tight(full);
  const MpcSolution b = solve_tight(reduced);
  ASSERT_EQ(a.status, miqp::MipStatus::optimal);
  ASSERT_EQ(b.status, miqp::MipStatus::optimal);
  EXPECT_NEAR(a.objective, b.objective, 1e-6 * std::max(1.0, std::abs(a.objective)));
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_LT((a.steps[i] - b.steps[i]).norm(), 1e-5) << "step " << i;
  }
  EXPECT_LT((a.accelerations() - b.accelerations()).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((a.dcm() - b.dcm()).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(MpcProblem, SharedSegmentBinariesGiveTheSameOptimum) {
  // ERRATA: one binary per segment for both sin and cos is an allowed variant with the same
  // feasible (θ, c, s) set, hence the same optimum. A 3-step window with a lateral push.
  Scenario s = pushed_scenario(Eigen::Vector2d(0.02, 0.15));
  s.weights.steps = 3;
  const MpcProblem separate = build_problem(s.input, s.weights, s.options);
  s.options.binaries = reachability::SinCosBinaries::shared;
  const MpcProblem shared = build_problem(s.input, s.weights, s.options);
  EXPECT_LT(shared.problem.integer_vars.size(), separate.problem.integer_vars.size());
  const MpcSolution a = solve_tight(separate);
  const MpcSolution b = solve_tight(shared);
  ASSERT_EQ(a.status, miqp::MipStatus::optimal);
  ASSERT_EQ(b.status, miqp::MipStatus::optimal);
  EXPECT_NEAR(a.objective, b.objective, 1e-6 * std::max(1.0, std::abs(a.objective)));
}

TEST(MpcProblem, PreviousSolutionAsIncumbentKeepsTheOptimum) {
  const Scenario s = pushed_scenario(Eigen::Vector2d(0.05, 0.1));
  const MpcProblem mp = build_problem(s.input, s.weights, s.options);
  const MpcSolution cold = solve_tight(mp);
  ASSERT_EQ(cold.status, miqp::MipStatus::optimal);
  // A neighbouring tick's solution (slightly different push) as the incumbent.
  const Scenario t = pushed_scenario(Eigen::Vector2d(0.06, 0.09));
  const MpcSolution other = solve_tight(build_problem(t.input, t.weights, t.options));
  miqp::BnbSettings settings;  // the miqp defaults (SOS1 branching): a second search strategy
  settings.rel_gap = 1e-8;
  const MpcSolution warm = solve(mp, settings, &other.x);
  ASSERT_EQ(warm.status, miqp::MipStatus::optimal);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-6 * std::max(1.0, std::abs(cold.objective)));
}

TEST(MpcProblem, OptimalStepsStayInsideTheReachLens) {
  for (const Eigen::Vector2d& push :
       {Eigen::Vector2d(0.0, 0.25), Eigen::Vector2d(0.3, 0.0), Eigen::Vector2d(-0.1, -0.2)}) {
    const Scenario s = pushed_scenario(push);
    const MpcProblem mp = build_problem(s.input, s.weights, s.options);
    const MpcSolution sol = solve_tight(mp);
    ASSERT_EQ(sol.status, miqp::MipStatus::optimal);
    for (std::size_t i = 0; i < mp.steps.size(); ++i) {
      const dynamics::Step& st = s.input.plan.steps[mp.steps[i].plan_index];
      const reachability::TwoCircleReach reach =
          reachability::two_circle_reach(reach_limits(s.input.robot, st.side));
      Eigen::Vector2d stance;
      double c = 0.0, sn = 0.0, bound = 0.0;
      if (i == 0) {
        const dynamics::FootPose f =
            s.input.plan.foot_before(dynamics::opposite(st.side), mp.steps[i].plan_index);
        stance = f.position.head<2>();
        c = std::cos(f.yaw);
        sn = std::sin(f.yaw);
      } else {
        stance = sol.steps[i - 1];
        c = sol.x[mp.steps[i - 1].c];
        sn = sol.x[mp.steps[i - 1].s];
        bound = mp.sin_cos[i - 1].rotation_error_bound();
        // The exact rotation of the optimal yaw is within the approximation bound of (c, s).
        EXPECT_LE(std::hypot(c - std::cos(sol.yaws[i - 1]), sn - std::sin(sol.yaws[i - 1])),
                  bound + 1e-6);
      }
      // In the (c, s)-rotated stance frame the step is inside both discs.
      const Eigen::Vector2d d = sol.steps[i] - stance;
      for (const Eigen::Vector2d& centre : reach.centres) {
        // ‖d − R(c, s) centre‖ ≤ r is what the rows say; check it in the world frame.
        const Eigen::Vector2d rc(c * centre.x() - sn * centre.y(),
                                 sn * centre.x() + c * centre.y());
        EXPECT_LE((d - rc).norm(), reach.radius + 1e-6) << "step " << i;
      }
    }
  }
}

TEST(MpcProblem, UndisturbedNominalWalkingKeepsNominalSteps) {
  Scenario s = nominal_scenario(2);
  s.weights.r_f = 1e4;
  const MpcProblem mp = build_problem(s.input, s.weights, s.options);
  const MpcSolution sol = solve_tight(mp);
  ASSERT_EQ(sol.status, miqp::MipStatus::optimal);
  for (std::size_t i = 0; i < sol.steps.size(); ++i) {
    EXPECT_LT((sol.steps[i] - mp.nominal_steps[i]).norm(), 5e-3) << "step " << i;
    EXPECT_NEAR(sol.yaws[i], mp.nominal_yaws[i], 1e-4);
  }
}

TEST(MpcProblem, NominalDcmTrajectoryMatchesReverseReferenceUpToDiscretization) {
  // Zero DCM error, R_f and R_θ very large, Q_ξ, R_ξ negligible: the optimal DCM follows the
  // reverse-integrated nominal reference up to the forward (2.17) / Heun (2.21) mismatch, which
  // shrinks with Δt.
  std::vector<double> errors;
  for (const double dt : {0.05, 0.025}) {
    Scenario s = nominal_scenario(2);
    s.options.dt = dt;
    const double omega = std::sqrt(dynamics::kGravity / s.input.robot.com_height);
    s.input.dcm = nominal_dcm(s.input.plan, s.input.robot, 0.02, s.input.time, dt);
    s.input.dcm_velocity =
        omega * (s.input.dcm - vrp_direct(s.input.plan, s.input.robot, 0.02, s.input.time));
    s.weights.r_f = 1e8;
    s.weights.r_theta = 1e8;
    // Q_ξ and R_ξ trade VRP tracking for smoothness (a deviation that does not vanish with Δt);
    // made negligible here so only the discretization remains.
    s.weights.q_xi = 1e-9;
    s.weights.r_xi = 1e-9;
    const MpcProblem mp = build_problem(s.input, s.weights, s.options);
    const MpcSolution sol = solve_tight(mp);
    ASSERT_EQ(sol.status, miqp::MipStatus::optimal);
    for (std::size_t i = 0; i < sol.steps.size(); ++i) {
      EXPECT_LT((sol.steps[i] - mp.nominal_steps[i]).norm(), 1e-5);
    }
    errors.push_back((sol.dcm() - sol.dcm_reference()).cwiseAbs().maxCoeff());
  }
  std::printf("max |dcm - reference|: dt 0.05 -> %.3e, dt 0.025 -> %.3e\n", errors[0], errors[1]);
  EXPECT_LT(errors[0], 2e-3);
  EXPECT_LT(errors[1], 0.4 * errors[0]);  // second order: about a quarter
}

TEST(MpcProblem, PushMovesTheStepInThePushDirection) {
  const Scenario nominal = nominal_scenario(2);
  const MpcSolution base = solve_tight(build_problem(nominal.input, nominal.weights));
  ASSERT_EQ(base.status, miqp::MipStatus::optimal);
  for (const Eigen::Vector2d& dir :
       {Eigen::Vector2d(0.0, 1.0), Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, -1.0)}) {
    const Scenario s = pushed_scenario(0.08 * dir);
    const MpcSolution sol = solve_tight(build_problem(s.input, s.weights));
    ASSERT_EQ(sol.status, miqp::MipStatus::optimal);
    const Eigen::Vector2d moved = sol.steps[0] - base.steps[0];
    EXPECT_GT(moved.dot(dir), 0.01) << "push " << dir.transpose() << " moved " << moved.transpose();
  }
}

// Loop-like problems: a random time in the plan's swings, a random DCM error, random previous
// steps, for a window of m steps (seeded).
std::vector<Scenario> sampled_problems(int steps, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Scenario> out;
  const FootstepPlan plan = dynamics::straight_walking(6, 0.3, 0.25, slow_timing());
  const double omega = std::sqrt(dynamics::kGravity / dynamics::escher_like().com_height);
  while (static_cast<int>(out.size()) < count) {
    Scenario s;
    s.input.plan = plan;
    s.input.robot = dynamics::escher_like();
    s.weights = table_2_2();
    s.weights.steps = steps;
    s.input.time = 0.2 + 0.5 * (1.0 + unit(rng)) * (plan.duration() - 3.0);
    s.input.dcm = nominal_dcm(plan, s.input.robot, 0.02, s.input.time, s.options.dt) +
                  Eigen::Vector2d(0.06 * unit(rng), 0.06 * unit(rng));
    s.input.dcm_velocity =
        omega * (s.input.dcm - vrp_direct(plan, s.input.robot, 0.02, s.input.time));
    const MpcProblem probe = build_problem(s.input, s.weights, s.options);
    if (static_cast<int>(probe.steps.size()) != steps) continue;  // past the plan's middle
    for (const Eigen::Vector2d& p : probe.nominal_steps) {
      s.input.previous_steps.push_back(p + Eigen::Vector2d(0.03 * unit(rng), 0.03 * unit(rng)));
    }
    out.push_back(s);
  }
  return out;
}

// B&B settings whose gap closes far below the 1e-6 relative agreement checked.
miqp::BnbSettings exact_bnb() {
  miqp::BnbSettings settings = default_bnb_settings();
  settings.rel_gap = 1e-11;
  settings.abs_gap = 1e-12;
  settings.ipm.eps_abs = 1e-11;
  settings.ipm.eps_rel = 1e-10;
  return settings;
}

TEST(MpcResidualForm, CostEqualsTheExpandedFormAtRandomSteps) {
  // Second method: the residual form (square-root sweep) against the expanded Schur complement
  // at random step positions and yaws, both read as problem.objective.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (const int steps : {1, 2, 4}) {
    for (const Scenario& s : sampled_problems(steps, 4, 20 + steps)) {
      MpcOptions expanded_options = s.options;
      expanded_options.residual_cost = false;
      const MpcProblem res = build_problem(s.input, s.weights, s.options);
      const MpcProblem exp = build_problem(s.input, s.weights, expanded_options);
      ASSERT_TRUE(res.residual_form);
      ASSERT_FALSE(exp.residual_form);
      EXPECT_NEAR(res.problem.r, 0.0, 1.0);  // no large constant
      for (int trial = 0; trial < 3; ++trial) {
        Eigen::VectorXd xr = res.nominal_point();
        Eigen::VectorXd xe = exp.nominal_point();
        for (std::size_t i = 0; i < res.steps.size(); ++i) {
          const double dx = 0.05 * noise(rng), dy = 0.05 * noise(rng), dt = 0.05 * noise(rng);
          xr[res.steps[i].px] += dx;
          xr[res.steps[i].py] += dy;
          xr[res.steps[i].theta] += dt;
          xe[exp.steps[i].px] += dx;
          xe[exp.steps[i].py] += dy;
          xe[exp.steps[i].theta] += dt;
        }
        res.fill_residuals(xr);
        const double a = res.problem.objective(xr);
        const double b = exp.problem.objective(xe);
        EXPECT_NEAR(a, b, 1e-7 * std::abs(b) + 1e-10) << "m " << steps << " trial " << trial;
      }
    }
  }
}

TEST(MpcResidualForm, OptimumEqualsTheExpandedFormsOnSampledLoopProblems) {
  for (const int steps : {1, 2, 3}) {
    for (const Scenario& s : sampled_problems(steps, 4, 40 + steps)) {
      MpcOptions expanded_options = s.options;
      expanded_options.residual_cost = false;
      const MpcProblem res = build_problem(s.input, s.weights, s.options);
      const MpcProblem exp = build_problem(s.input, s.weights, expanded_options);
      const MpcSolution a = solve(res, exact_bnb());
      const MpcSolution b = solve(exp, exact_bnb());
      ASSERT_EQ(a.status, miqp::MipStatus::optimal);
      ASSERT_EQ(b.status, miqp::MipStatus::optimal);
      // The expanded form's own optimum is only as accurate as its cancellation allows; its
      // steps evaluated in residual form are the comparison.
      Eigen::VectorXd xb = res.nominal_point();
      for (std::size_t i = 0; i < res.steps.size(); ++i) {
        xb[res.steps[i].px] = b.steps[i].x();
        xb[res.steps[i].py] = b.steps[i].y();
        xb[res.steps[i].theta] = b.yaws[i];
      }
      res.fill_residuals(xb);
      const double cost_b = res.problem.objective(xb);
      EXPECT_LE(a.objective, cost_b * (1.0 + 1e-6) + 1e-12) << "m " << steps;
      EXPECT_NEAR(a.objective, b.objective, 1e-6 * a.objective + 1e-9) << "m " << steps;
      for (std::size_t i = 0; i < a.steps.size(); ++i) {
        EXPECT_LT((a.steps[i] - b.steps[i]).norm(), 1e-4) << "m " << steps << " step " << i;
      }
      // The decoded trajectories of the two forms agree (feedback rollout vs. u = u_c + K v).
      EXPECT_LT((a.dcm() - b.dcm()).cwiseAbs().maxCoeff(), 1e-5);
      EXPECT_LT((a.vrp() - b.vrp()).cwiseAbs().maxCoeff(), 1e-4);
    }
  }
}

// Minimum over every assignment of the segment binaries, each convex problem solved by `solver`.
template <class Solver>
double enumerate_binaries(const MpcProblem& mp, Solver solver, int* solved) {
  std::vector<const StepVars*> with_binaries;
  for (const StepVars& v : mp.steps) {
    if (v.c >= 0) with_binaries.push_back(&v);
  }
  const int L = mp.sin_cos[0].segments();
  // One segment per family: the S and C families of a step (separate) or its one family (shared).
  std::vector<std::pair<int, int>> families;  // (first binary, size)
  for (const StepVars* v : with_binaries) {
    for (int f = 0; f < v->num_binaries / L; ++f) families.emplace_back(v->first_binary + f * L, L);
  }
  std::vector<int> choice(families.size(), 0);
  double best = std::numeric_limits<double>::infinity();
  *solved = 0;
  while (true) {
    miqp::Problem p = mp.problem;
    p.integer_vars.clear();
    for (std::size_t f = 0; f < families.size(); ++f) {
      for (int l = 0; l < L; ++l) {
        p.lb[families[f].first + l] = p.ub[families[f].first + l] = l == choice[f] ? 1.0 : 0.0;
      }
    }
    const miqp::Result r = solver(p);
    if (r.status == miqp::Status::solved) {
      ++*solved;
      best = std::min(best, p.objective(r.x));
    }
    std::size_t f = 0;
    while (f < choice.size() && ++choice[f] == L) choice[f++] = 0;
    if (f == choice.size()) break;
  }
  return best;
}

TEST(MpcResidualForm, BranchAndBoundAgreesWithEnumerationByIpmAndIpopt) {
  // m = 2 with separate S and C binaries (25 assignments), m = 3 with shared ones (25).
  for (const int steps : {2, 3}) {
    for (const Scenario& base : sampled_problems(steps, 2, 60 + steps)) {
      Scenario s = base;
      if (steps == 3) s.options.binaries = reachability::SinCosBinaries::shared;
      const MpcProblem mp = build_problem(s.input, s.weights, s.options);
      const MpcSolution sol = solve(mp, exact_bnb());
      ASSERT_EQ(sol.status, miqp::MipStatus::optimal);
      miqp::IpmSettings ipm;
      ipm.eps_abs = 1e-12;
      ipm.eps_rel = 1e-11;
      miqp::IpoptSettings ipopt;
      ipopt.tol = 1e-11;
      int ipm_solved = 0, ipopt_solved = 0;
      // At these tolerances a few assignments stop short of `solved`: those are solved again at
      // the IPM's default tolerances (1e-8, still well below the 1e-6 relative checked).
      const double by_ipm = enumerate_binaries(
          mp,
          [&](const miqp::Problem& p) {
            const miqp::Result r = miqp::solve_ipm(p, ipm);
            return r.status == miqp::Status::solved ? r : miqp::solve_ipm(p);
          },
          &ipm_solved);
      const double by_ipopt = enumerate_binaries(
          mp, [&](const miqp::Problem& p) { return miqp::solve_ipopt(p, ipopt); }, &ipopt_solved);
      EXPECT_GT(ipm_solved, 0);
      EXPECT_GT(ipopt_solved, 0);
      std::printf("m %d: bnb %.12e, enumeration ipm %.12e (%d), ipopt %.12e (%d), nodes %ld\n",
                  steps, sol.objective, by_ipm, ipm_solved, by_ipopt, ipopt_solved, sol.nodes);
      EXPECT_NEAR(sol.objective, by_ipm, 1e-6 * by_ipm) << "m " << steps;
      EXPECT_NEAR(sol.objective, by_ipopt, 1e-6 * by_ipopt) << "m " << steps;
    }
  }
}

TEST(MpcResidualForm, ExportedConicFormKeepsTheOptimumAndBonminAgrees) {
  // The CBF text export_cbf writes (the epigraph of ½‖w‖², written and read back) solved by our
  // B&B gives the loop's optimum; Bonmin (Ipopt relaxations at its 1e-8 tolerance, which leave
  // its optimum about 5e-9 below) agrees to 1e-6 relative.
  for (const int steps : {2, 3}) {
    for (const Scenario& s : sampled_problems(steps, 2, 80 + steps)) {
      const MpcProblem mp = build_problem(s.input, s.weights, s.options);
      const MpcSolution loop = solve(mp, exact_bnb());
      ASSERT_EQ(loop.status, miqp::MipStatus::optimal);
      const miqp::Problem back = miqp::parse_cbf(miqp::format_cbf(miqp::epigraph_form(mp.problem)));
      EXPECT_EQ(back.num_vars(), mp.problem.num_vars() + 1);
      miqp::BnbSettings tight = exact_bnb();
      tight.sos1_branching = true;  // the file carries no groups: detected ones, miqp defaults
      const miqp::BnbResult ours = miqp::solve_bnb(back, tight);
      ASSERT_EQ(ours.status, miqp::MipStatus::optimal);
      EXPECT_NEAR(ours.objective, loop.objective, 1e-8 * loop.objective) << "m " << steps;
      miqp::BonminSettings bs;
      bs.rel_gap = 1e-10;
      bs.abs_gap = 1e-12;
      const miqp::BnbResult bonmin = miqp::solve_bonmin(back, bs);
      ASSERT_EQ(bonmin.status, miqp::MipStatus::optimal);
      std::printf("m %d: loop %.12e, cbf bnb %.12e, cbf bonmin %.12e\n", steps, loop.objective,
                  ours.objective, bonmin.objective);
      EXPECT_NEAR(bonmin.objective, loop.objective, 1e-6 * loop.objective) << "m " << steps;
    }
  }
}

TEST(MpcProblem, NominalStepOutOfReachIsRefusedNamingTheStep) {
  FootstepPlan plan = dynamics::straight_walking(6, 0.3, 0.25, slow_timing());
  const dynamics::RobotDescription robot = dynamics::escher_like();
  EXPECT_NO_THROW(check_nominal_reach(plan, robot));
  for (std::size_t j = 3; j < plan.steps.size(); ++j) plan.steps[j].position.x() += 5.0;
  try {
    check_nominal_reach(plan, robot);
    ADD_FAILURE() << "a 5 m step was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("plan.steps[3]"), std::string::npos) << what;
    EXPECT_NE(what.find("steps[2]"), std::string::npos) << what;  // its stance foot
  }
  EXPECT_THROW(RecedingHorizonController(plan, robot, RecedingHorizonSettings{}),
               std::invalid_argument);
}

TEST(MpcProblem, InvalidInputThrows) {
  Scenario s = nominal_scenario(2);
  MpcWeights w = s.weights;
  w.q_v = -1.0;
  EXPECT_THROW(build_problem(s.input, w), std::invalid_argument);
  MpcOptions o;
  o.dt = 0.0;
  EXPECT_THROW(build_problem(s.input, s.weights, o), std::invalid_argument);
  s.input.time = s.input.plan.duration();
  EXPECT_THROW(build_problem(s.input, s.weights), std::invalid_argument);
  EXPECT_THROW(table_2_1(4), std::invalid_argument);
}

TEST(MpcProblem, BuildCacheGivesTheSameProblemAndIsReusedWithinAWindow) {
  // The cache holds the plan's timeline and VRP table (2.16) and ξ_f (the backward integration
  // to the plan's end); a problem built with it equals the one built without, exactly, and the
  // next tick of the same window reuses both.
  Scenario s = pushed_scenario(Eigen::Vector2d(0.03, -0.05));
  MpcBuildCache cache;
  const MpcProblem plain = build_problem(s.input, s.weights, s.options);
  const MpcProblem first = build_problem(s.input, s.weights, s.options, &cache);
  EXPECT_EQ(cache.misses, 1);
  EXPECT_EQ(cache.hits, 0);
  EXPECT_EQ(cache.plan_misses, 1);
  EXPECT_EQ(cache.plan_hits, 0);
  EXPECT_EQ(first.dcm_final, plain.dcm_final);
  EXPECT_EQ(first.vrp_const(), plain.vrp_const());
  EXPECT_EQ(first.vrp_steps(), plain.vrp_steps());
  // One solve period later, same window: a hit, and the same ξ_f as a fresh build.
  s.input.time += s.options.dt;
  const MpcProblem later = build_problem(s.input, s.weights, s.options, &cache);
  const MpcProblem later_plain = build_problem(s.input, s.weights, s.options);
  EXPECT_EQ(cache.hits, 1);
  EXPECT_EQ(cache.plan_hits, 1);
  EXPECT_EQ(later.dcm_final, later_plain.dcm_final);
  EXPECT_EQ(later.vrp_const(), later_plain.vrp_const());
  EXPECT_EQ(later.vrp_steps(), later_plain.vrp_steps());
  EXPECT_EQ(Eigen::MatrixXd(later.problem.P), Eigen::MatrixXd(later_plain.problem.P));
  EXPECT_EQ(later.problem.b, later_plain.problem.b);
  EXPECT_EQ(Eigen::MatrixXd(later.problem.A), Eigen::MatrixXd(later_plain.problem.A));
  EXPECT_EQ(later.problem.r, later_plain.problem.r);
  // A step beyond the window moved: ξ_f changes and the cache is not used.
  s.input.plan.steps.back().position.y() += 0.05;
  const MpcProblem moved = build_problem(s.input, s.weights, s.options, &cache);
  const MpcProblem moved_plain = build_problem(s.input, s.weights, s.options);
  EXPECT_EQ(cache.misses, 2);
  EXPECT_EQ(cache.plan_misses, 2);
  EXPECT_EQ(moved.dcm_final, moved_plain.dcm_final);
  EXPECT_EQ(moved.vrp_const(), moved_plain.vrp_const());
  EXPECT_GT((moved.dcm_final - later.dcm_final).norm(), 1e-6);
}

// Every entry of two problems' data and of the per-solve data decode reads, exactly.
void expect_same_problem(const MpcProblem& a, const MpcProblem& b) {
  EXPECT_EQ(Eigen::MatrixXd(a.problem.A), Eigen::MatrixXd(b.problem.A));
  EXPECT_EQ(a.problem.b, b.problem.b);
  EXPECT_EQ(Eigen::MatrixXd(a.problem.P), Eigen::MatrixXd(b.problem.P));
  EXPECT_EQ(a.problem.q, b.problem.q);
  EXPECT_EQ(a.problem.r, b.problem.r);
  EXPECT_EQ(a.problem.cones, b.problem.cones);
  EXPECT_EQ(a.problem.lb, b.problem.lb);
  EXPECT_EQ(a.problem.ub, b.problem.ub);
  EXPECT_EQ(a.problem.integer_vars, b.problem.integer_vars);
  ASSERT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.t0, b.t0);
  EXPECT_EQ(a.dcm_final, b.dcm_final);
  EXPECT_EQ(a.vrp_const(), b.vrp_const());
  EXPECT_EQ(a.vrp_steps(), b.vrp_steps());
  EXPECT_EQ(a.omega(), b.omega());
  EXPECT_EQ(a.feedback(), b.feedback());
  EXPECT_EQ(a.nominal_point(), b.nominal_point());
}

// The receding-horizon controller prepares the problem of a later window layout before the
// stance foot of its first step has landed (docs/mpc.md). Updated in place once that step
// lands elsewhere (moved and turned by the solves before its touchdown), at a later time and
// from another DCM, the kept problem equals the one built from scratch for that input, entry
// for entry, and its solve gives the same optimum, bit for bit; its fixed stance foot's reach
// rows did move. A window step whose nominal yaw changed is another layout: built anew.
TEST(MpcProblem, KeptLayoutUpdatedForALandedStanceFootEqualsAFreshBuild) {
  for (int steps : {1, 2}) {
    Scenario s = nominal_scenario(steps);
    double touchdown = 0.0;
    for (const dynamics::Phase& ph : dynamics::timeline(s.input.plan)) {
      if (ph.kind == dynamics::PhaseKind::swing && ph.step_index == 0) touchdown = ph.t_end;
    }
    s.input.time = touchdown;  // the window starts at step 1, whose stance is step 0
    MpcBuildCache cache;
    MpcProblem kept;
    build_problem_in_place(s.input, s.weights, s.options, cache, kept);
    ASSERT_EQ(kept.steps.front().plan_index, 1u);
    EXPECT_EQ(cache.layout_misses, 1);
    const Eigen::VectorXd b_before = kept.problem.b;

    s.input.plan.steps[0].position += Eigen::Vector3d(0.04, 0.03, 0.0);
    s.input.plan.steps[0].yaw += 0.05;
    s.input.time += 0.13;
    s.input.dcm += Eigen::Vector2d(0.02, -0.01);
    build_problem_in_place(s.input, s.weights, s.options, cache, kept);
    EXPECT_EQ(cache.layout_hits, 1) << "m = " << steps;
    EXPECT_EQ(cache.layout_misses, 1) << "m = " << steps;
    EXPECT_EQ(cache.plan_misses, 2) << "m = " << steps;
    const MpcProblem fresh = build_problem(s.input, s.weights, s.options);
    expect_same_problem(kept, fresh);
    ASSERT_EQ(b_before.size(), kept.problem.b.size());
    // The residual rows (first) move with the DCM; the stance foot's reach rows with the pose.
    const int from = kept.residuals;
    EXPECT_GT((kept.problem.b - b_before).tail(b_before.size() - from).cwiseAbs().maxCoeff(), 0.01)
        << "m = " << steps;
    const MpcSolution a = solve(kept);
    const MpcSolution b = solve(fresh);
    ASSERT_EQ(a.status, miqp::MipStatus::optimal);
    EXPECT_EQ(a.objective, b.objective);
    EXPECT_EQ(a.x, b.x);

    s.input.plan.steps[1].yaw += 0.1;
    build_problem_in_place(s.input, s.weights, s.options, cache, kept);
    EXPECT_EQ(cache.layout_misses, 2) << "m = " << steps;
    expect_same_problem(kept, build_problem(s.input, s.weights, s.options));
  }
}

// The preview window of 2.4.7 (Figure 2.7): midway through step 0's swing with one adjustable
// step (step 0), initial DCM offsets of 0-9 cm to the left move step 0 by 0 to several cm.
// With the window ending after the double support of step m + 1 (the default) the terminal
// DCM ξ_f is the nominal plan's reverse-time DCM at the window end, whatever the adjustment;
// with a 1.5 s sliding window (ending in step 1's swing, on step 0) it is the reverse-time
// DCM of the plan with step 0 where the solve put it. Both references are the test's own
// explicit reverse Heun loop over its own CoP reference (nominal_dcm, vrp_direct).
std::vector<std::pair<MpcProblem, MpcSolution>> window_solves(PreviewWindow window) {
  std::vector<std::pair<MpcProblem, MpcSolution>> out;
  for (double dy : {0.0, 0.03, 0.06, 0.09}) {
    Scenario s = nominal_scenario(1);
    s.input.dcm.y() += dy;
    s.options.preview_window = window;
    s.options.sliding_window_s = 1.5;
    MpcProblem mp = build_problem(s.input, s.weights, s.options);
    MpcSolution sol = solve_tight(mp);
    EXPECT_EQ(sol.status, miqp::MipStatus::optimal);
    out.emplace_back(std::move(mp), std::move(sol));
  }
  return out;
}

TEST(MpcPreviewWindow, FixedEndKeepsTheTerminalDcmOfThePlanWhateverTheAdjustment) {
  const auto solves = window_solves(PreviewWindow::fixed_end);
  const Scenario s = nominal_scenario(1);
  for (const auto& [mp, sol] : solves) {
    const double t_end = mp.t0 + mp.samples * mp.dt;
    EXPECT_NEAR(t_end, 0.375 + 2 * 1.5, 1e-9);  // swing start of step 2
    const Eigen::Vector2d plan_dcm =
        nominal_dcm(s.input.plan, s.input.robot, s.options.cop_inward_offset, t_end, mp.dt);
    EXPECT_LT((sol.dcm_reference().col(mp.samples) - plan_dcm).norm(), 1e-9);
    EXPECT_EQ(mp.dcm_final_steps.size(), 0);
  }
  const double moved = (solves.back().second.steps[0] - solves.front().second.steps[0]).norm();
  EXPECT_GT(moved, 0.01) << "the offsets adjust the step";
}

TEST(MpcPreviewWindow, SlidingWindowTerminalDcmMovesWithTheAdjustedStep) {
  const auto solves = window_solves(PreviewWindow::sliding);
  const Scenario s = nominal_scenario(1);
  for (const auto& [mp, sol] : solves) {
    const double t_end = mp.t0 + mp.samples * mp.dt;
    EXPECT_NEAR(t_end, s.input.time + 1.5, 1e-9);
    dynamics::FootstepPlan adjusted = s.input.plan;
    adjusted.steps[0].position.head<2>() = sol.steps[0];
    const Eigen::Vector2d adjusted_dcm =
        nominal_dcm(adjusted, s.input.robot, s.options.cop_inward_offset, t_end, mp.dt);
    EXPECT_LT((sol.dcm_reference().col(mp.samples) - adjusted_dcm).norm(), 1e-9);
  }
  const Eigen::Vector2d first =
      solves.front().second.dcm_reference().col(solves.front().first.samples);
  const Eigen::Vector2d last =
      solves.back().second.dcm_reference().col(solves.back().first.samples);
  EXPECT_GT((last - first).norm(), 0.005) << "the final DCM moves with the step";
}

TEST(MpcPreviewWindow, SlidingWindowResidualFormEqualsTheExpandedForm) {
  // Second method for the step-dependent ξ_f: the square-root sweep against the expanded
  // Schur complement and the full layout, same steps and optimum.
  Scenario s = nominal_scenario(2);
  s.input.dcm.y() += 0.06;
  s.options.preview_window = PreviewWindow::sliding;
  s.options.sliding_window_s = 2.0;
  const MpcSolution residual = solve_tight(build_problem(s.input, s.weights, s.options));
  s.options.residual_cost = false;
  const MpcSolution expanded = solve_tight(build_problem(s.input, s.weights, s.options));
  s.options.eliminate_accelerations = false;
  const MpcSolution full = solve_tight(build_problem(s.input, s.weights, s.options));
  for (const MpcSolution* o : {&expanded, &full}) {
    ASSERT_EQ(o->status, miqp::MipStatus::optimal);
    EXPECT_NEAR(o->objective, residual.objective, 1e-6 * std::max(1.0, residual.objective));
    for (std::size_t i = 0; i < residual.steps.size(); ++i)
      EXPECT_LT((o->steps[i] - residual.steps[i]).norm(), 1e-5);
    EXPECT_LT((o->dcm_reference().col(o->dcm_reference().cols() - 1) -
               residual.dcm_reference().col(residual.dcm_reference().cols() - 1))
                  .norm(),
              1e-5);
  }
}

TEST(MpcPreviewWindow, InvalidSlidingWindowIsRefused) {
  Scenario s = nominal_scenario(1);
  s.options.preview_window = PreviewWindow::sliding;
  s.options.sliding_window_s = 0.0;
  EXPECT_THROW(build_problem(s.input, s.weights, s.options), std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::mpc
