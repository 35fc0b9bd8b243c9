// Chapter 4's adjusted step timings in the reduced-order closed loop: the shipped plans written by
// `fmpc timing --write-plans` hold the timing the optimization chooses (recomputed here), both
// controllers walk nominal and adjusted plans (flat 0.6 m steps and stairs up and down) to the
// end without falling, the touchdowns and lift-offs of the loop happen at the adjusted times,
// and with the ICP controller the closed-loop CoM at the adjusted touchdowns needs far less knee
// bend than at the nominal ones.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/mpc_timing_reference.hpp"
#include "fmpc/experiments/plan_io.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "fmpc/wbc/step_timing.hpp"

namespace {

namespace fs = std::filesystem;
namespace fd = fmpc::dynamics;
namespace fe = fmpc::experiments;
namespace fw = fmpc::wbc;

fs::path data_dir() { return fs::path(FMPC_SOURCE_DIR) / "data"; }

// The timing `fmpc timing PLAN --max-knee-bend BOUND --step all` chooses: every touchdown in
// order, the current transfer frozen after the first; with each touchdown's status.
struct Adjusted {
  Eigen::VectorXd timing;
  std::vector<fw::TimingStatus> status;
};

Adjusted adjusted_timing(const fd::FootstepPlan& plan, double bound, int max_iterations = 60) {
  const fd::RobotDescription robot = fd::atlas_like();
  fd::IcpPlanner planner(plan, fd::IcpPlannerSettings::for_robot(robot));
  fw::TimingSettings s;
  s.knee.max_bend = bound;
  s.max_iterations = max_iterations;
  Adjusted out;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    s.adjust_current_transfer = i == 0;
    out.status.push_back(
        fw::optimize_step_timing(planner, plan, fw::LegGeometry::from_robot(robot), i, s).status);
  }
  out.timing = fw::extended_timing(planner);
  return out;
}

// Knee bend the planner's CoM needs at the touchdown of `step` (4.8-4.12).
double planner_bend(const fd::FootstepPlan& plan, const Eigen::VectorXd& timing, std::size_t step,
                    double bound) {
  const fd::RobotDescription robot = fd::atlas_like();
  fd::IcpPlanner planner(plan, fd::IcpPlannerSettings::for_robot(robot));
  fw::set_extended_timing(planner, timing);
  const fw::LegGeometry leg = fw::LegGeometry::from_robot(robot);
  return fw::touchdown_region(leg, fw::KneeBounds{bound, 0.0}, plan, step)
      .required_knee_bend(leg, fw::touchdown_com(planner, step));
}

struct Case {
  std::string plan, adjusted;
  double bound;
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {{"slow_0.6m", "slow_0.6m_knee0.6", 0.6},
                                      {"slow_stairs_0.15m", "slow_stairs_0.15m_knee1", 1.0}};
  return c;
}

TEST(TimingLoop, ShippedAdjustedPlansHoldTheOptimizedTiming) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.adjusted);
    const fd::FootstepPlan nominal =
        fe::load_plan((data_dir() / "timing" / (c.plan + ".yaml")).string());
    const fd::FootstepPlan shipped =
        fe::load_plan((data_dir() / "timing" / (c.adjusted + ".yaml")).string());
    const Adjusted A = adjusted_timing(nominal, c.bound);
    const Eigen::VectorXd& T = A.timing;
    // The planner on the shipped file reproduces the four durations of every step.
    const fd::IcpPlanner p(shipped, fd::IcpPlannerSettings::for_robot(fd::atlas_like()));
    const Eigen::VectorXd shipped_T = fw::extended_timing(p);
    ASSERT_EQ(shipped_T.size(), T.size());
    // A touchdown the loop brought onto the bound (from a start that every earlier touchdown
    // also settled) is a KKT point it stops at when |e∥| < 1e-6 m and ΔT moved less than
    // 1e-7 s: rounding can only move that stop by about one last update, so its durations (this
    // step's swing and the next transfer, plus the first step's own transfer) are checked to
    // 1e-6 s. Where the loop stops at its iteration limit short of the bound, its last iterate
    // is wherever 60 QPs got (a rounding change moves it along the still-moving path), and so
    // is every later touchdown that starts from it: there the knee bend the touchdown CoM needs
    // is compared instead, to the bend's own drift over the loop's last ten QPs (measured
    // below, at least 1e-4 rad).
    const Adjusted early = adjusted_timing(nominal, c.bound, 50);
    bool settled = true;
    for (std::size_t i = 0; i < nominal.steps.size(); ++i) {
      SCOPED_TRACE("touchdown " + std::to_string(i) + ", " + fw::to_string(A.status[i]));
      const bool on_bound =
          A.status[i] == fw::TimingStatus::converged || A.status[i] == fw::TimingStatus::unchanged;
      settled = settled && on_bound;
      if (settled) {
        const int base = 4 * static_cast<int>(i);
        for (int k = i == 0 ? base : base + 2; k < base + 6; ++k) {
          EXPECT_NEAR(shipped_T[k], T[k], 1e-6) << "duration " << k;
        }
      } else {
        const double bend = planner_bend(nominal, T, i, c.bound);
        const double drift = std::abs(bend - planner_bend(nominal, early.timing, i, c.bound));
        std::cout << c.adjusted << " touchdown " << i << ": bend " << bend << " rad, drift over "
                  << "the last ten QPs " << drift << " rad, shipped "
                  << planner_bend(shipped, shipped_T, i, c.bound) << " rad\n";
        EXPECT_NEAR(planner_bend(shipped, shipped_T, i, c.bound), bend, std::max(drift, 1e-4))
            << "drift over the last ten QPs " << drift;
      }
      // A converged touchdown stays on the bound in the shipped plan; the later touchdowns'
      // adjustments (not iterated, docs/step_timing.md) move its CoM slightly (4e-5 rad here).
      if (A.status[i] == fw::TimingStatus::converged) {
        EXPECT_NEAR(planner_bend(shipped, shipped_T, i, c.bound), c.bound, 1e-4);
      }
    }
    // And the timing moved (it is not the nominal one), the footsteps did not.
    const Eigen::VectorXd T0 = fw::extended_timing(
        fd::IcpPlanner(nominal, fd::IcpPlannerSettings::for_robot(fd::atlas_like())));
    EXPECT_GT((T - T0).cwiseAbs().maxCoeff(), 0.5);
    ASSERT_EQ(shipped.steps.size(), nominal.steps.size());
    for (std::size_t i = 0; i < nominal.steps.size(); ++i)
      EXPECT_EQ(shipped.steps[i].position, nominal.steps[i].position);
  }
}

TEST(TimingLoop, PlanSplitsRoundTripAndBadOnesNameTheirLine) {
  fd::FootstepPlan plan = fe::load_plan((data_dir() / "timing" / "slow_0.6m.yaml").string());
  plan.steps[1].transfer_split = 0.1048;
  plan.steps[1].swing_split = 0.3;
  plan.final_transfer_split = 0.25;
  const fd::FootstepPlan back = fe::parse_plan(fe::plan_to_yaml(plan), "mem.yaml");
  EXPECT_EQ(back.steps[1].transfer_split, 0.1048);
  EXPECT_EQ(back.steps[1].swing_split, 0.3);
  EXPECT_EQ(back.final_transfer_split, 0.25);
  EXPECT_TRUE(std::isnan(back.steps[0].transfer_split));  // unset stays unset
  // The planner uses a step's own split, and the settings' one elsewhere.
  const fd::IcpPlanner p(back, fd::IcpPlannerSettings::for_robot(fd::atlas_like()));
  EXPECT_DOUBLE_EQ(p.step_durations(1).initial_transfer, 0.1048 * 2.5);
  EXPECT_DOUBLE_EQ(p.step_durations(1).initial_swing, 0.3 * 2.5);
  EXPECT_DOUBLE_EQ(p.step_durations(0).initial_transfer, 0.5 * 2.5);
  EXPECT_DOUBLE_EQ(p.final_transfer_durations()[0], 0.25 * 2.5);
  const std::string bad =
      "initial_left: {position: [0, 0.125, 0]}\n"
      "initial_right: {position: [0, -0.125, 0]}\n"
      "steps:\n"
      "  - {side: left, position: [0.3, 0.125, 0], swing_split: 1.5}\n";
  try {
    fe::parse_plan(bad, "bad.yaml");
    ADD_FAILURE() << "a swing split of 1.5 was accepted";
  } catch (const fe::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.yaml:4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("swing_split"), std::string::npos) << msg;
  }
}

// Column index of a time series.
std::size_t column(const fe::TimeSeries& ts, const std::string& name) {
  for (std::size_t j = 0; j < ts.columns.size(); ++j)
    if (ts.columns[j] == name) return j;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// Knee bend the closed-loop CoM needs at each touchdown: the row where steps_completed grows,
// the feet where the simulator has them, the region of 4.8-4.10 recomputed from them.
std::vector<double> loop_touchdown_bends(const fe::ClosedLoopResult& r,
                                         const fd::FootstepPlan& plan, double bound) {
  const fe::TimeSeries& ts = r.timeseries;
  const std::size_t nc = ts.columns.size(), sc = column(ts, "steps_completed");
  const fw::LegGeometry leg = fw::LegGeometry::from_robot(fd::atlas_like());
  std::vector<double> out;
  for (std::size_t k = 1; k < ts.rows(); ++k) {
    const double* row = &ts.values[k * nc];
    if (row[sc] == ts.values[(k - 1) * nc + sc]) continue;
    const std::size_t i = static_cast<std::size_t>(row[sc]) - 1;  // the step that landed
    auto foot = [&](const char* p) {
      fd::FootPose f;
      f.position = {row[column(ts, std::string(p) + "_x")], row[column(ts, std::string(p) + "_y")],
                    row[column(ts, std::string(p) + "_z")]};
      return f;
    };
    const bool left_landed = plan.steps[i].side == fd::Side::left;
    const fd::FootPose lead = foot(left_landed ? "left" : "right");
    const fd::FootPose trail = foot(left_landed ? "right" : "left");
    const fw::FeasibilityRegion region =
        fw::feasibility_region(leg, fw::KneeBounds{bound, 0.0}, trail,
                               left_landed ? fd::Side::right : fd::Side::left, lead);
    out.push_back(region.required_knee_bend(
        leg, Eigen::Vector2d(row[column(ts, "com_x")], row[column(ts, "com_y")])));
  }
  return out;
}

// Times at which steps_completed grows (touchdowns) and a contact flag drops (lift-offs).
void events(const fe::TimeSeries& ts, std::vector<double>& touchdowns,
            std::vector<double>& liftoffs) {
  const std::size_t nc = ts.columns.size(), sc = column(ts, "steps_completed"), t = column(ts, "t"),
                    lc = column(ts, "left_contact"), rc = column(ts, "right_contact");
  for (std::size_t k = 1; k < ts.rows(); ++k) {
    const double* a = &ts.values[(k - 1) * nc];
    const double* b = &ts.values[k * nc];
    if (b[sc] != a[sc]) touchdowns.push_back(b[t]);
    if (b[lc] < a[lc] || b[rc] < a[rc]) liftoffs.push_back(b[t]);
  }
}

class TimingLoopRun : public ::testing::TestWithParam<std::string> {};

TEST_P(TimingLoopRun, NominalAndAdjustedWalkToTheEndAtTheirTimes) {
  const std::string name = GetParam();  // e.g. "icp_timing_0.6m"
  const bool stairs = name.find("stairs") != std::string::npos;
  const Case& c = cases()[stairs ? 1 : 0];
  std::vector<double> first_bends[2];
  for (int adjusted = 0; adjusted < 2; ++adjusted) {
    const std::string file =
        "atlas_" + name + (adjusted ? "_adjusted" : "_nominal") + std::string(".yaml");
    SCOPED_TRACE(file);
    const fe::ClosedLoopConfig cfg =
        fe::load_closed_loop_config((data_dir() / "sims" / file).string());
    const fe::ClosedLoopResult r = fe::run_closed_loop(cfg);
    EXPECT_FALSE(r.summary.fell) << r.summary.fall_reason;
    EXPECT_EQ(r.summary.failed_solves, 0);
    ASSERT_EQ(r.summary.steps.size(), cfg.plan.steps.size());
    for (const fe::StepRecord& s : r.summary.steps) EXPECT_TRUE(s.landed) << "step " << s.index;
    // The loop's lift-offs and touchdowns are the plan's phase boundaries (to a control tick).
    std::vector<double> td, lo;
    events(r.timeseries, td, lo);
    const std::vector<fd::Phase> phases = fd::timeline(cfg.plan);
    std::vector<double> plan_td, plan_lo;
    for (const fd::Phase& p : phases) {
      if (p.kind != fd::PhaseKind::swing) continue;
      plan_lo.push_back(p.t_begin);
      plan_td.push_back(p.t_end);
    }
    ASSERT_EQ(td.size(), plan_td.size());
    ASSERT_EQ(lo.size(), plan_lo.size());
    for (std::size_t i = 0; i < td.size(); ++i) {
      EXPECT_NEAR(td[i], plan_td[i], cfg.control_dt + 1e-9) << "touchdown " << i;
      EXPECT_NEAR(lo[i], plan_lo[i], cfg.control_dt + 1e-9) << "lift-off " << i;
    }
    if (adjusted) {
      // The adjusted file's durations are what the loop walked: the touchdown of step 1 moved
      // by more than a second from the nominal 10 s (the shortened transfer before it).
      EXPECT_LT(plan_td[1], 10.0 - 1.0);
    }
    first_bends[adjusted] = loop_touchdown_bends(r, cfg.plan, c.bound);
  }
  ASSERT_FALSE(first_bends[0].empty());
  ASSERT_FALSE(first_bends[1].empty());
  for (int a = 0; a < 2; ++a) {
    for (double b : first_bends[a]) EXPECT_TRUE(std::isfinite(b));  // both feet always in reach
  }
  if (name.rfind("icp", 0) == 0) {
    // The ICP controller tracks the heel/toe ICP plan the timing was optimized on: at the first
    // touchdown its CoM needs more than the bound with the nominal timing and stays within
    // 0.05 rad of it with the adjusted one. (The MPC plans its own DCM reference, on which the
    // same durations do not move the touchdown CoM the same way: docs/step_timing.md.)
    EXPECT_GT(first_bends[0][0], c.bound + 0.09);
    EXPECT_LT(first_bends[1][0], c.bound + 0.05);
    EXPECT_LT(first_bends[1][0], first_bends[0][0] - 0.09);
  }
}

// The timing optimized on the MPC's own reference (`fmpc timing --reference mpc`): the shipped
// plan holds it, and the chapter 2 MPC walking it lands with the knee bend the optimization
// promised (the closed-loop CoM and feet of the simulator, region recomputed here).
TEST(TimingLoop, MpcReferenceTimingBringsTheMpcsTouchdownsToTheBound) {
  const double bound = 0.6;
  const fd::RobotDescription robot = fd::atlas_like();
  const fw::LegGeometry leg = fw::LegGeometry::from_robot(robot);
  const fd::FootstepPlan nominal =
      fe::load_plan((data_dir() / "timing" / "slow_0.6m.yaml").string());
  const fd::FootstepPlan shipped =
      fe::load_plan((data_dir() / "timing" / "slow_0.6m_mpc_knee0.6.yaml").string());
  fe::MpcTimingReference ref(nominal, robot);
  fw::TimingSettings s;
  s.knee.max_bend = bound;
  std::vector<fw::TimingStatus> status;
  for (std::size_t i = 0; i < nominal.steps.size(); ++i) {
    s.adjust_current_transfer = i == 0;
    status.push_back(fw::optimize_step_timing(ref, nominal, leg, i, s).status);
  }
  const Eigen::VectorXd T = ref.timing();
  fe::MpcTimingReference on_shipped(shipped, robot);
  const Eigen::VectorXd shipped_T = on_shipped.timing();
  ASSERT_EQ(T.size(), shipped_T.size());
  auto bend = [&](const fe::MpcTimingReference& r, std::size_t i) {
    return fw::touchdown_region(leg, fw::KneeBounds{bound, 0.0}, nominal, i)
        .required_knee_bend(leg, r.touchdown_com(i));
  };
  // As for the ICP plans above: the settled touchdowns' durations to 1e-6 s (on the MPC's
  // reference only each phase's sum matters, and the shipped splits are the optimizer's), the
  // last one (its final transfer at the 2 x 0.05 s bound) by its knee bend.
  ASSERT_EQ(status[0], fw::TimingStatus::converged);
  ASSERT_EQ(status[1], fw::TimingStatus::converged);
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(shipped_T[k], T[k], 1e-6) << "duration " << k;
  // The later touchdowns' changes move the earlier touchdown CoM more than on the ICP plan (the
  // reverse-time DCM sees the shortened transfers ahead): 2e-4 rad here.
  EXPECT_NEAR(bend(on_shipped, 0), bound, 1e-3);
  EXPECT_NEAR(bend(on_shipped, 1), bound, 1e-3);
  EXPECT_NEAR(bend(on_shipped, 2), bend(ref, 2), 1e-3);
  EXPECT_GT(bend(on_shipped, 2), bound + 0.3);  // out of reach within the segment bounds
  // Nominal vs the MPC-adjusted timing in the MPC's reduced-order loop.
  std::vector<double> loop_bends[2];
  const char* files[2] = {"atlas_mpc_timing_0.6m_nominal.yaml",
                          "atlas_mpc_timing_0.6m_mpc_adjusted.yaml"};
  for (int a = 0; a < 2; ++a) {
    SCOPED_TRACE(files[a]);
    const fe::ClosedLoopConfig cfg =
        fe::load_closed_loop_config((data_dir() / "sims" / files[a]).string());
    const fe::ClosedLoopResult r = fe::run_closed_loop(cfg);
    EXPECT_FALSE(r.summary.fell) << r.summary.fall_reason;
    EXPECT_EQ(r.summary.failed_solves, 0);
    for (const fe::StepRecord& st : r.summary.steps) EXPECT_TRUE(st.landed) << st.index;
    loop_bends[a] = loop_touchdown_bends(r, cfg.plan, bound);
    ASSERT_EQ(loop_bends[a].size(), 3u);
  }
  for (std::size_t i = 0; i < 2; ++i) {
    // The MPC tracks the reference the timing was shaped on: its closed-loop CoM at the first
    // two touchdowns needs the bound to 0.03 rad (it lands slightly inside: 0.58-0.59 rad), where
    // the nominal timing needs more than 1.5 rad.
    EXPECT_GT(loop_bends[0][i], 1.5) << "touchdown " << i;
    EXPECT_NEAR(loop_bends[1][i], bound, 0.03) << "touchdown " << i;
  }
  EXPECT_LT(loop_bends[1][2], loop_bends[0][2] - 0.3);
}

INSTANTIATE_TEST_SUITE_P(Controllers, TimingLoopRun,
                         ::testing::Values("icp_timing_0.6m", "mpc_timing_0.6m",
                                           "icp_timing_stairs", "mpc_timing_stairs"));

}  // namespace
