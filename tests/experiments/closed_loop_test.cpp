// The closed-loop runner with the ICP controllers in the reduced-order simulator: nominal walks,
// pushes, falls, determinism, latency, the files of ARCHITECTURE.md and the config reader.
#include "fmpc/experiments/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/experiments/yaml_util.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fe = fmpc::experiments;
namespace fs = std::filesystem;

fe::ClosedLoopConfig walk_config(int steps = 4, double length = 0.3) {
  fe::ClosedLoopConfig c;
  c.scenario = "test_walk";
  c.robot = fd::atlas_like();
  fd::GaitTiming g;
  g.swing_time = 0.7;
  g.transfer_time = 0.25;
  g.final_transfer_time = 1.0;
  c.plan = length > 0.0 ? fd::straight_walking(steps, length, 0.25, g)
                        : fd::stepping_in_place(steps, 0.25, g);
  c.settle_time = 0.5;
  return c;
}

std::size_t column(const fe::TimeSeries& ts, const std::string& name) {
  for (std::size_t i = 0; i < ts.columns.size(); ++i)
    if (ts.columns[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

double max_tracking_error(const fe::TimeSeries& ts) {
  const std::size_t nc = ts.columns.size(), x = column(ts, "dcm_x"), rx = column(ts, "dcm_ref_x");
  double e = 0.0;
  for (std::size_t r = 0; r < ts.rows(); ++r) {
    const double* row = &ts.values[r * nc];
    e = std::max(e, std::hypot(row[x] - row[rx], row[x + 1] - row[rx + 1]));
  }
  return e;
}

TEST(ClosedLoop, NominalWalkWithIcpFeedbackFollowsThePlan) {
  const fe::ClosedLoopConfig c = walk_config();
  const fe::ClosedLoopResult r = fe::run_closed_loop(c);
  const fe::ClosedLoopSummary& s = r.summary;
  EXPECT_FALSE(s.fell) << s.fall_reason;
  EXPECT_EQ(s.controller, "icp[feedback]");
  ASSERT_EQ(s.steps.size(), c.plan.steps.size());
  for (const fe::StepRecord& st : s.steps) {
    EXPECT_TRUE(st.landed);
    EXPECT_LT((st.achieved - st.nominal).norm(), 1e-9) << st.index;  // no step adjustment
  }
  // The reference starts where the robot stands, so the ICP error stays small.
  EXPECT_LT(max_tracking_error(r.timeseries), 0.01);
  EXPECT_EQ(s.failed_solves, 0);
  EXPECT_EQ(s.solves, static_cast<long>(r.timeseries.rows()));
  // Touchdowns at the planner's times: the plan's timeline.
  const double end = c.plan.duration() + c.settle_time;
  EXPECT_NEAR(s.simulated_time_s, end, 1e-9);
  // The DCM ends at the planner's final rest point.
  const fd::IcpPlanner planner(c.plan, fd::IcpPlannerSettings::for_robot(c.robot));
  const fe::TimeSeries& ts = r.timeseries;
  const double* last = &ts.values[(ts.rows() - 1) * ts.columns.size()];
  EXPECT_LT(std::hypot(last[4] - planner.final_dcm().x(), last[5] - planner.final_dcm().y()), 5e-3);
}

TEST(ClosedLoop, EveryVariantWalksUndisturbedWithoutFalling) {
  using fmpc::wbc::SpeedUpMode;
  using fmpc::wbc::StepAdjustmentMode;
  for (const bool am : {false, true}) {
    for (const SpeedUpMode su :
         {SpeedUpMode::none, SpeedUpMode::dynamics, SpeedUpMode::optimization}) {
      for (const StepAdjustmentMode sa : {StepAdjustmentMode::none, StepAdjustmentMode::simple,
                                          StepAdjustmentMode::plan_inversion}) {
        fe::ClosedLoopConfig c = walk_config(3);
        c.icp()->angular_momentum = am;
        c.icp()->speed_up = su;
        c.icp()->step_adjustment = sa;
        const fe::ClosedLoopSummary s = fe::run_closed_loop_summary(c);
        EXPECT_FALSE(s.fell) << c.icp()->variant_name() << " " << s.fall_reason;
        EXPECT_LT(s.max_step_adjustment_m, 0.02) << c.icp()->variant_name();
        EXPECT_EQ(s.failed_solves, 0) << c.icp()->variant_name();
      }
    }
  }
}

fe::ClosedLoopConfig pushed(fe::ClosedLoopConfig c, double force, double direction_deg,
                            std::size_t step = 1) {
  c.pushes = {fmpc::sim::Push::from_polar(force, direction_deg * std::numbers::pi / 180.0,
                                          fe::push_start_time(c.plan, step, "mid_swing"), 0.1)};
  return c;
}

TEST(ClosedLoop, BigPushMakesItFallAndTheFallIsDetected) {
  const fe::ClosedLoopConfig c = pushed(walk_config(), 1500.0, 90.0);
  const fe::ClosedLoopSummary s = fe::run_closed_loop_summary(c);
  ASSERT_TRUE(s.fell);
  ASSERT_TRUE(s.fall_time_s.has_value());
  EXPECT_GT(*s.fall_time_s, c.pushes[0].start);
  EXPECT_LT(*s.fall_time_s, c.plan.duration());
  EXPECT_NE(s.fall_reason, "none");
  // The run stops at the fall.
  EXPECT_NEAR(s.simulated_time_s, *s.fall_time_s, 1e-9);
}

TEST(ClosedLoop, StepAdjustmentRecoversAPushThatFeedbackAloneCannot) {
  // Find (by bisection) the feedback-only limit of a push toward the swing foot's side (step 2
  // swings the left foot; +y); 1.5 times that push must then be recovered with step adjustment,
  // the steps moved, and 1.2 times with angular momentum.
  fe::ClosedLoopConfig base = walk_config(4, 0.0);
  fe::PushSearch search;
  search.direction = std::numbers::pi / 2;
  search.step_index = 2;
  search.tolerance = 10.0;
  search.max_force = 2000.0;
  const fe::PushSearchResult f = fe::max_recoverable_push(base, search);
  ASSERT_FALSE(f.fell_unpushed);
  ASSERT_FALSE(f.recovered_at_max);
  EXPECT_LE(f.min_failing_force_n - f.max_force_n, search.tolerance);
  EXPECT_FALSE(fe::run_closed_loop_summary(pushed(base, f.max_force_n, 90.0, 2)).fell);
  EXPECT_TRUE(fe::run_closed_loop_summary(pushed(base, f.min_failing_force_n, 90.0, 2)).fell);

  fe::ClosedLoopConfig adj = base;
  adj.icp()->step_adjustment = fmpc::wbc::StepAdjustmentMode::plan_inversion;
  const fe::ClosedLoopSummary s =
      fe::run_closed_loop_summary(pushed(adj, 1.5 * f.max_force_n, 90.0, 2));
  EXPECT_FALSE(s.fell) << s.fall_reason << " at " << 1.5 * f.max_force_n << " N";
  EXPECT_GT(s.max_step_adjustment_m, 0.02);
  EXPECT_EQ(s.max_cmp_outside_support_m, 0.0);  // no angular momentum: the CMP is the CoP
  // With angular momentum the CMP leaves the support polygon, within the robot's margin.
  fe::ClosedLoopConfig am = base;
  am.icp()->angular_momentum = true;
  const fe::ClosedLoopSummary a =
      fe::run_closed_loop_summary(pushed(am, 1.2 * f.max_force_n, 90.0, 2));
  EXPECT_FALSE(a.fell) << a.fall_reason;
  EXPECT_GT(a.max_cmp_outside_support_m, 0.01);
  EXPECT_LE(a.max_cmp_outside_support_m, base.robot.cmp_margin + 1e-9);
}

TEST(ClosedLoop, TwoRunsAreBitwiseIdentical) {
  fe::ClosedLoopConfig c = pushed(walk_config(3), 250.0, 60.0);
  c.icp()->step_adjustment = fmpc::wbc::StepAdjustmentMode::plan_inversion;
  c.icp()->speed_up = fmpc::wbc::SpeedUpMode::optimization;
  c.icp()->angular_momentum = true;
  const fe::ClosedLoopResult a = fe::run_closed_loop(c), b = fe::run_closed_loop(c);
  ASSERT_EQ(a.timeseries.values.size(), b.timeseries.values.size());
  EXPECT_EQ(std::memcmp(a.timeseries.values.data(), b.timeseries.values.data(),
                        a.timeseries.values.size() * sizeof(double)),
            0);
  EXPECT_EQ(fe::summary_to_json(a.summary).dump(), fe::summary_to_json(b.summary).dump());
}

TEST(ClosedLoop, LatencyDelaysTheAppliedCommand) {
  // Stand still with the DCM off the reference: the CoP answers the error; with a latency of L
  // the first non-initial CoP appears L later.
  fe::ClosedLoopConfig c = walk_config(1);
  c.pushes = {fmpc::sim::Push{Eigen::Vector2d(0.0, 300.0), 0.0, 0.02}};
  const auto first_cop_move = [&](double latency) {
    fe::ClosedLoopConfig cc = c;
    cc.latency = latency;
    const fe::ClosedLoopResult r = fe::run_closed_loop(cc);
    const fe::TimeSeries& ts = r.timeseries;
    const std::size_t nc = ts.columns.size(), cy = column(ts, "cop_y");
    const double y0 = ts.values[cy];
    for (std::size_t k = 0; k < ts.rows(); ++k)
      if (std::abs(ts.values[k * nc + cy] - y0) > 1e-6) return ts.values[k * nc];
    return -1.0;
  };
  const double t0 = first_cop_move(0.0), t1 = first_cop_move(0.02);
  ASSERT_GE(t0, 0.0);
  EXPECT_NEAR(t1 - t0, 0.02, 1e-9);
}

TEST(ClosedLoop, WritesTheFilesOfTheSharedSchema) {
  const fe::ClosedLoopResult r = fe::run_closed_loop(pushed(walk_config(2), 100.0, 0.0));
  const fs::path dir = fs::path(FMPC_BINARY_DIR) / "closed_loop_test_out";
  fs::remove_all(dir);
  fe::write_closed_loop(r, dir.string());
  std::ifstream sf(dir / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(sf);
  for (const char* k :
       {"controller", "scenario", "fell", "fall_time_s", "steps", "max_step_adjustment_m", "solves",
        "failed_solves", "max_cmp_outside_support_m"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_TRUE(s["fall_time_s"].is_null());
  ASSERT_EQ(s["steps"].size(), 2u);
  for (const auto& st : s["steps"]) {
    for (const char* k : {"index", "side", "nominal", "planned", "achieved"})
      EXPECT_TRUE(st.contains(k)) << k;
    EXPECT_EQ(st["achieved"].size(), 3u);
  }
  std::ifstream cf(dir / "timeseries.csv");
  std::string header;
  std::getline(cf, header);
  EXPECT_EQ(header.rfind("t,com_x,com_y,com_z,dcm_x,dcm_y,dcm_ref_x,dcm_ref_y,vrp_x,vrp_y,cop_x,"
                         "cop_y,cmp_x,cmp_y,",
                         0),
            0u)
      << header;
  std::size_t rows = 0;
  for (std::string line; std::getline(cf, line);) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','),
              std::count(header.begin(), header.end(), ','));
  }
  EXPECT_EQ(rows, r.timeseries.rows());
  std::ifstream tf(dir / "timings.json");
  const nlohmann::json t = nlohmann::json::parse(tf);
  EXPECT_EQ(t["tick_seconds"].size(), rows);
}

TEST(ClosedLoop, ShippedSimConfigsLoad) {
  const fs::path dir = fs::path(FMPC_SOURCE_DIR) / "data" / "sims";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const fe::ClosedLoopConfig c = fe::load_closed_loop_config(e.path().string());
    if (c.standalone_rigid_body()) continue;  // a drop or a posture hold: no plan
    EXPECT_FALSE(c.plan.steps.empty());
    ++n;
  }
  EXPECT_GE(n, 3);
}

TEST(ClosedLoop, ConfigErrorsNameFileLineAndKey) {
  const std::string text =
      "scenario: x\nrobot: atlas\nplan:\n  generator: stepping_in_place\n  steps: 2\n"
      "  step_width: 0.25\ncontroller:\n  type: icp\n  speed_up: fastest\n";
  try {
    fe::parse_closed_loop_config(text, "bad.yaml", ".");
    FAIL() << "no error";
  } catch (const fmpc::experiments::ConfigError& e) {
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_EQ(e.line(), 9);
    EXPECT_EQ(e.key(), "controller.speed_up");
  }
  EXPECT_THROW(fe::parse_closed_loop_config(text + "  bogus: 1\n", "bad.yaml", "."),
               fmpc::experiments::ConfigError);
  fe::ClosedLoopConfig c = walk_config(1);
  c.control_dt = 0.0045;  // not a multiple of 1 ms
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

}  // namespace

namespace {

TEST(ClosedLoop, ShippedIcpConfigsKeepWalking) {
  const fs::path dir = fs::path(FMPC_SOURCE_DIR) / "data" / "sims";
  for (const char* name : {"atlas_icp_walk.yaml", "atlas_icp_push_lateral.yaml",
                           "atlas_icp_push_forward.yaml", "atlas_icp_slow_speedup.yaml"}) {
    const fe::ClosedLoopSummary s =
        fe::run_closed_loop_summary(fe::load_closed_loop_config((dir / name).string()));
    EXPECT_FALSE(s.fell) << name << ": " << s.fall_reason;
    EXPECT_EQ(s.failed_solves, 0) << name;
  }
}

TEST(ClosedLoop, DynamicsSpeedUpLandsSoonerButNotBelowTheMinimumSwing) {
  // A sideways push toward the swing foot puts the ICP ahead on its path: the speed-up advances
  // the plan clock, so step 2 lands before its nominal touchdown, its swing no shorter than 0.6 s.
  fe::ClosedLoopConfig c = walk_config(4, 0.0);
  c.icp()->speed_up = fmpc::wbc::SpeedUpMode::dynamics;
  c.icp()->min_swing_time = 0.6;
  c = pushed(c, 500.0, 90.0, 2);
  const fe::ClosedLoopResult r = fe::run_closed_loop(c);
  ASSERT_FALSE(r.summary.fell) << r.summary.fall_reason;
  const fe::TimeSeries& ts = r.timeseries;
  const std::size_t nc = ts.columns.size(), shift = column(ts, "plan_time_shift"),
                    done = column(ts, "steps_completed");
  double shift_at_td = 0.0, t_td = 0.0;
  for (std::size_t k = 1; k < ts.rows(); ++k) {
    if (ts.values[(k - 1) * nc + done] == 2.0 && ts.values[k * nc + done] == 3.0) {
      shift_at_td = ts.values[(k - 1) * nc + shift];
      t_td = ts.values[k * nc];
    }
  }
  ASSERT_GT(t_td, 0.0);
  const std::vector<fd::Phase> phases = fd::timeline(c.plan);
  double swing_begin = 0.0, swing_end = 0.0;
  for (const fd::Phase& p : phases)
    if (p.step_index == 2 && p.kind == fd::PhaseKind::swing) {
      swing_begin = p.t_begin;
      swing_end = p.t_end;
    }
  EXPECT_GT(shift_at_td, 0.01);
  EXPECT_LT(t_td, swing_end - 0.01);
  EXPECT_GE(t_td - swing_begin, 0.6 - c.control_dt);
}

}  // namespace
