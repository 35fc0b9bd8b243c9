// The DCM one MPC solve decodes against the closed loop's own plant: sim::ReducedSimulator (the
// reduced-order simulator of `fmpc sim`) driven by the solution's VRP as its CMP, on the stairs
// and the cinder blocks. With the MPC's ω(t) (2.11, the CoM height plan over the terrain) the
// simulated DCM follows the decoded one to 1e-6 over 1 s; with the constant ω it does not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "fmpc/dynamics/com_height.hpp"
#include "fmpc/dynamics/time_varying_dcm.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/mpc/mpc_problem.hpp"
#include "fmpc/sim/reduced_sim.hpp"

namespace fmpc::mpc {
namespace {

namespace fd = fmpc::dynamics;
namespace fe = fmpc::experiments;

constexpr double kSimDt = 1e-4;  // 500 simulator steps per MPC interval
constexpr double kSpan = 1.0;    // compared over the first second of the window

struct Drive {
  double worst = 0.0;       ///< max over the MPC samples of |ξ_sim − ξ_mpc|
  double worst_cmp = 0.0;   ///< max |applied CMP − commanded CMP| (0: never clipped)
  double omega_span = 0.0;  ///< max |ω/ω_0 − 1| over the compared span
  bool fell = false;
};

// The plan's ω(t) as the MPC controller and the simulator both build it.
fd::OmegaTrajectory plan_omega(const fe::ClosedLoopConfig& c) {
  return fd::plan_omega_trajectory(fd::ComHeightPlan::from_plan(c.plan, c.robot.com_height),
                                   c.plan.duration());
}

// One MPC solve at t0 (m = 2, Table 2.2 weights) with ω(t) from `omega` (null: constant), from
// a CoM at rest at the nominal DCM of t0, then the simulator driven by the solution's VRP.
//
// The simulator starts with its CoM at that point and is held there until t0 (CMP on the CoM:
// no horizontal acceleration, ẋ = 0 exactly, so ξ_0 is the CoM and ξ'_0 = 0), its CoM height
// following the plan's profile meanwhile. From t0 every simulator step holds the CMP at the
// solution's VRP at the step's midpoint, y(t) = ξ(t) − ξ'(t)/D(t): ξ the decoded DCM (piecewise
// quadratic, its acceleration held per MPC interval), D = ω − ω'/ω of the MPC's ω (2.8). The
// CMP margin is set to 100 m and the CoP command kept inside the support, so the CMP goes through
// unclipped (checked) and the feet, which are not moved, play no part in the CoM dynamics.
Drive drive(const fe::ClosedLoopConfig& c, double t0, const fd::OmegaTrajectory* omega) {
  const MpcWeights w = [] {
    MpcWeights x = table_2_2();
    x.steps = 2;
    return x;
  }();
  MpcInput in;
  in.plan = c.plan;
  in.robot = c.robot;
  in.time = t0;
  in.omega = omega;
  MpcInput probe = in;
  const MpcProblem p0 = build_problem(probe, w);
  const MpcSolution nominal = decode(p0, p0.nominal_point());
  const Eigen::Vector2d start = nominal.dcm_reference().col(0);
  in.dcm = start;
  in.dcm_velocity.setZero();
  const MpcProblem mp = build_problem(in, w);
  const MpcSolution s = solve(mp);
  EXPECT_EQ(s.status, miqp::MipStatus::optimal);

  sim::ReducedSimSettings settings;
  settings.dt = kSimDt;
  settings.cmp_margin = 100.0;
  sim::ReducedSimulator plant(c.robot, c.plan, settings, {}, c.terrain, start);
  const fd::WalkingObservation o0 = plant.observe();
  const Eigen::Vector2d inside =
      0.5 * (o0.left_foot.position.head<2>() + o0.right_foot.position.head<2>());
  fd::WalkingCommand cmd;  // no step command: the feet stay where they are
  while (plant.time() < t0 - 0.5 * kSimDt) {
    cmd.cop = inside;
    cmd.cmp = plant.state().com.head<2>();
    plant.step(cmd);
  }
  EXPECT_EQ((plant.state().com.head<2>() - start).norm(), 0.0);
  EXPECT_EQ(plant.state().com_velocity.head<2>().norm(), 0.0);

  Drive d;
  const double dt = mp.dt;
  const double omega0 = std::sqrt(fd::kGravity / c.robot.com_height);
  const int n =
      std::min<int>(static_cast<int>(s.times.size()) - 1, static_cast<int>(std::round(kSpan / dt)));
  auto gain = [&](double t) {
    if (omega == nullptr) return omega0;
    return omega->dcm_rate_gain(t);
  };
  // The MPC's own samples of D are those of the same ω(t).
  for (int k = 0; k <= n; ++k)
    EXPECT_NEAR(mp.dcm_rate_gain()(k), gain(s.times[static_cast<std::size_t>(k)]), 1e-12);
  const fd::OmegaTrajectory sim_omega = plan_omega(c);
  int k = 0;
  while (k < n && !plant.fallen()) {
    const double tm = plant.time() + 0.5 * kSimDt;
    const double tau = tm - s.times[static_cast<std::size_t>(k)];
    const Eigen::Vector2d u = (s.dcm_velocity().col(k + 1) - s.dcm_velocity().col(k)) / dt;
    const Eigen::Vector2d xi = s.dcm().col(k) + tau * s.dcm_velocity().col(k) + 0.5 * tau * tau * u;
    const Eigen::Vector2d xid = s.dcm_velocity().col(k) + tau * u;
    cmd.cop = inside;
    cmd.cmp = xi - xid / gain(tm);
    plant.step(cmd);
    d.worst_cmp = std::max(d.worst_cmp, (plant.applied_cmp() - cmd.cmp).norm());
    d.omega_span = std::max(d.omega_span, std::abs(sim_omega.omega(tm) / omega0 - 1.0));
    const double t_next = s.times[static_cast<std::size_t>(k + 1)];
    if (plant.time() > t_next - 0.5 * kSimDt) {
      ++k;
      d.worst = std::max(d.worst, (plant.dcm().head<2>() - s.dcm().col(k)).norm());
    }
  }
  d.fell = plant.fallen();
  return d;
}

// t0 half a second before ω departs most from the constant (a rise or a drop in the window),
// on the MPC's 0.05 s grid.
double height_change_time(const fe::ClosedLoopConfig& c) {
  const fd::OmegaTrajectory omega = plan_omega(c);
  const double omega0 = std::sqrt(fd::kGravity / c.robot.com_height);
  double t_worst = 0.0, worst = 0.0;
  for (double t = 0.0; t < c.plan.duration(); t += 0.01) {
    if (std::abs(omega.omega(t) - omega0) > worst) {
      worst = std::abs(omega.omega(t) - omega0);
      t_worst = t;
    }
  }
  return std::max(0.0, std::round((t_worst - 0.5) / 0.05) * 0.05);
}

class DecodedDcm : public ::testing::TestWithParam<std::string> {};

TEST_P(DecodedDcm, SimulatorDrivenByTheVrpFollowsItWithTimeVaryingOmegaOnly) {
  const fe::ClosedLoopConfig c =
      fe::load_closed_loop_config(std::string(FMPC_SOURCE_DIR) + "/data/sims/" + GetParam());
  const double t0 = height_change_time(c);
  const fd::OmegaTrajectory omega = plan_omega(c);
  const Drive tv = drive(c, t0, &omega);
  const Drive cst = drive(c, t0, nullptr);
  std::printf(
      "%s t0 %.2f: omega departs %.1f%% over the span; DCM error over %.1f s: %.2e "
      "with omega(t), %.2e with constant omega; CMP clipping %.1e / %.1e\n",
      GetParam().c_str(), t0, 100.0 * tv.omega_span, kSpan, tv.worst, cst.worst, tv.worst_cmp,
      cst.worst_cmp);
  EXPECT_FALSE(tv.fell);
  EXPECT_FALSE(cst.fell);
  EXPECT_LE(tv.worst_cmp, 1e-12);
  EXPECT_LE(cst.worst_cmp, 1e-12);
  EXPECT_GT(tv.omega_span, 0.05);  // the window sees the height change
  EXPECT_LT(tv.worst, 1e-6);
  EXPECT_GT(cst.worst, 1e-3) << "the constant-ω MPC should not match the height-changing plant";
}

INSTANTIATE_TEST_SUITE_P(StairsAndCinderBlocks, DecodedDcm,
                         ::testing::Values("escher_mpc_stairs.yaml",
                                           "escher_mpc_cinder_blocks.yaml"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param.find("stairs") != std::string::npos ? "Stairs"
                                                                                 : "CinderBlocks";
                         });

}  // namespace
}  // namespace fmpc::mpc
