// Chapter 4's adjusted step timing on the full body (Figure 4.5's experiment): the ICP feedback
// controller drives the whole-body controller with straight legs on the rigid-body Atlas-like
// robot over three slow 0.4 m steps (2.5 s swing + 2.5 s transfer), once with the nominal timing
// and once with the timing adjusted for at most 0.4 rad of knee bend at each touchdown
// (data/sims/atlas_wbc_timing_0.4m_{nominal,adjusted}.yaml). Both must walk to the end (no fall,
// footholds within 3 cm, no stance slip of 2 cm), and at every detected touchdown the trailing
// knee of the simulated joint state must need far less bend with the adjusted timing: near the
// geometric bound the timing was optimized for, where the nominal timing needs much more. The
// same with the chapter 2 MPC driving the whole-body controller on the timing optimized for the
// MPC's own reference (atlas_mpc_wbc_timing_0.4m_{nominal,adjusted}.yaml).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "support/closed_loop_runs.hpp"

namespace {

namespace fe = fmpc::experiments;
namespace fd = fmpc::dynamics;

using fmpc_test::run_once;
using fmpc_test::sims;

void expect_walks(const std::string& name) {
  const fe::ClosedLoopSummary& s = run_once(name).summary;
  fmpc_test::expect_rigid_walk(name, s);
  ASSERT_TRUE(s.wbc.has_value());
  EXPECT_EQ(s.steps.size(), 3u);
  EXPECT_GT(s.wbc->min_base_height_m, 0.8 * s.wbc->standing_base_height_m);
}

std::size_t column(const fe::TimeSeries& ts, const std::string& name) {
  for (std::size_t j = 0; j < ts.columns.size(); ++j)
    if (ts.columns[j] == name) return j;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// The trailing knee angle (the stance leg of the swing that just ended) at each detected
// touchdown, from the summary's steps.
std::vector<double> touchdown_trailing_knees(const fe::ClosedLoopResult& r) {
  std::vector<double> out;
  for (const fe::StepRecord& st : r.summary.steps)
    if (st.stance_knee_at_touchdown_rad) out.push_back(*st.stance_knee_at_touchdown_rad);
  return out;
}

// The summary's touchdowns against the timeseries, which has a row per walking-controller tick
// written before that tick's whole-body update: the steps_completed column counts step i as
// landed from the first row after its detection, so the detection lies in the control period
// before that row; and where the detection tick has a row (every tick when the walking
// controller runs at the whole-body controller's rate), that row's knee column of the other
// leg is the summary's stance knee, to the bit (`row_per_tick`: every detection has one).
void expect_touchdowns_match_timeseries(const fe::ClosedLoopResult& r, const fd::FootstepPlan& plan,
                                        double control_dt, bool row_per_tick) {
  const fe::TimeSeries& ts = r.timeseries;
  const std::size_t nc = ts.columns.size(), tc = column(ts, "t"),
                    sc = column(ts, "steps_completed"), lk = column(ts, "left_knee"),
                    rk = column(ts, "right_knee");
  std::size_t exact = 0;
  for (const fe::StepRecord& st : r.summary.steps) {
    ASSERT_EQ(st.touchdown_s.has_value(), st.landed) << "step " << st.index;
    if (!st.touchdown_s) continue;
    ASSERT_TRUE(st.stance_knee_at_touchdown_rad.has_value()) << "step " << st.index;
    const double t = *st.touchdown_s;
    std::size_t k = 0;  // the first row that counts the step as landed
    while (k < ts.rows() && ts.values[k * nc + sc] < static_cast<double>(st.index + 1)) ++k;
    ASSERT_LT(k, ts.rows()) << "step " << st.index << " never counted in steps_completed";
    ASSERT_GT(k, 0u);
    const double t_row = ts.values[k * nc + tc];
    EXPECT_LT(t, t_row) << "step " << st.index;
    EXPECT_GE(t, t_row - control_dt - 1e-9) << "step " << st.index;
    const std::size_t knee = plan.steps.at(st.index).side == fd::Side::left ? rk : lk;
    for (std::size_t q = 0; q < k; ++q) {
      if (ts.values[q * nc + tc] != t) continue;
      EXPECT_EQ(ts.values[q * nc + knee], *st.stance_knee_at_touchdown_rad) << "step " << st.index;
      ++exact;
    }
  }
  if (row_per_tick) {
    std::size_t landed = 0;
    for (const fe::StepRecord& st : r.summary.steps) landed += st.landed ? 1 : 0;
    EXPECT_EQ(exact, landed) << "a row at every detection";
  }
}

// summary.json's touchdown fields on a walk whose walking controller runs at the whole-body
// controller's 1 kHz (atlas_wbc_walk, four steps), so that the timeseries has a row at every
// detection: each touchdown's time and stance knee are that row's.
TEST(RigidTiming, SummaryTouchdownsAreTheTimeseriesTouchdowns) {
  const std::string file = sims("atlas_wbc_walk.yaml");
  YAML::Node c = YAML::LoadFile(file);
  c["plan"]["steps"] = 4;
  c["simulator"]["control_dt"] = 0.001;
  const fe::ClosedLoopConfig cfg =
      fe::parse_closed_loop_config(c, file, std::string(FMPC_SOURCE_DIR) + "/data/sims");
  const fe::ClosedLoopResult r = fe::run_closed_loop(cfg);
  ASSERT_EQ(r.summary.steps.size(), 4u);
  for (const fe::StepRecord& st : r.summary.steps) EXPECT_TRUE(st.landed) << "step " << st.index;
  expect_touchdowns_match_timeseries(r, cfg.plan, cfg.control_dt, true);
}

constexpr double kBound = 0.4;  // the knee bend the adjusted plan was optimized for [rad]

TEST(RigidTiming, NominalSlowWalkReachesTheEnd) {
  expect_walks("atlas_wbc_timing_0.4m_nominal.yaml");
}

TEST(RigidTiming, AdjustedSlowWalkReachesTheEnd) {
  expect_walks("atlas_wbc_timing_0.4m_adjusted.yaml");
}

// Trailing knees at the touchdowns of a nominal and an adjusted run (and the mean stance knee).
struct KneePair {
  std::vector<double> knees[2];
  double mean_stance[2] = {0.0, 0.0};
};

KneePair knee_pair(const std::string& nominal, const std::string& adjusted) {
  KneePair out;
  const std::string names[2] = {nominal, adjusted};
  for (int a = 0; a < 2; ++a) {
    const fe::ClosedLoopConfig cfg = fe::load_closed_loop_config(sims(names[a]));
    const fe::ClosedLoopResult& r = run_once(names[a]);
    EXPECT_TRUE(r.summary.wbc.has_value());
    if (r.summary.wbc) out.mean_stance[a] = r.summary.wbc->mean_stance_knee_angle_rad;
    out.knees[a] = touchdown_trailing_knees(r);
    expect_touchdowns_match_timeseries(r, cfg.plan, cfg.control_dt, false);
    EXPECT_EQ(out.knees[a].size(), 3u) << names[a];
  }
  std::cout << "touchdown trailing knee [rad], nominal";
  for (double k : out.knees[0]) std::cout << ' ' << k;
  std::cout << ", adjusted";
  for (double k : out.knees[1]) std::cout << ' ' << k;
  std::cout << "; mean stance knee " << out.mean_stance[0] << " / " << out.mean_stance[1] << "\n";
  return out;
}

TEST(RigidTiming, AdjustedTimingStraightensTheTrailingKneeAtTouchdown) {
  const KneePair p =
      knee_pair("atlas_wbc_timing_0.4m_nominal.yaml", "atlas_wbc_timing_0.4m_adjusted.yaml");
  ASSERT_EQ(p.knees[0].size(), 3u);
  ASSERT_EQ(p.knees[1].size(), 3u);
  const std::vector<double>* knees = p.knees;
  for (std::size_t i = 0; i < 3; ++i) {
    // The nominal 5 s steps need 0.69-0.70 rad by the geometry of 4.8 (the straight-leg
    // controller bends the knee further): well above the bound.
    EXPECT_GT(knees[0][i], kBound + 0.25) << "touchdown " << i;
    // The adjusted timing keeps the trailing knee near the bound (the last touchdown's
    // optimization reached 0.425 rad only, and the whole-body controller tracks the CoM, not
    // the knee), and far below the nominal timing's.
    EXPECT_LT(knees[1][i], kBound + 0.12) << "touchdown " << i;
    EXPECT_LT(knees[1][i], knees[0][i] - 0.2) << "touchdown " << i;
  }
}

// The chapter 2 MPC driving the whole-body controller, on the nominal timing and on the timing
// optimized for its own reference CoM (fmpc timing --reference mpc: 0.400, 0.400, 0.615 rad on
// the reference, against 0.894, 0.894, 0.910 nominal).
TEST(RigidTiming, MpcNominalSlowWalkReachesTheEnd) {
  expect_walks("atlas_mpc_wbc_timing_0.4m_nominal.yaml");
}

TEST(RigidTiming, MpcAdjustedSlowWalkReachesTheEnd) {
  expect_walks("atlas_mpc_wbc_timing_0.4m_adjusted.yaml");
}

TEST(RigidTiming, MpcReferenceTimingStraightensTheMpcsTrailingKneeAtTouchdown) {
  const KneePair p = knee_pair("atlas_mpc_wbc_timing_0.4m_nominal.yaml",
                               "atlas_mpc_wbc_timing_0.4m_adjusted.yaml");
  ASSERT_EQ(p.knees[0].size(), 3u);
  ASSERT_EQ(p.knees[1].size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    // Nominal: above the 0.89-0.91 rad of the reference's geometry, far above the bound.
    EXPECT_GT(p.knees[0][i], 0.85) << "touchdown " << i;
    // Adjusted: smaller at every touchdown; the first two (0.40 rad on the reference) within
    // 0.25 rad of the bound, the last (0.615 on the reference) below 0.9.
    EXPECT_LT(p.knees[1][i], p.knees[0][i] - 0.1) << "touchdown " << i;
  }
  EXPECT_LT(p.knees[1][0], kBound + 0.25);
  EXPECT_LT(p.knees[1][1], kBound + 0.25);
  EXPECT_LT(p.knees[1][2], 0.9);
}

}  // namespace
