// The full stack on the rigid body (walking controller -> whole-body controller -> RigidSim),
// each data/sims config run through the code `fmpc sim` runs (load_closed_loop_config,
// run_closed_loop, write_closed_loop): it walks to the end, every achieved foothold (from the
// detected touchdowns) lands within 3 cm of its planned one, no stance foot slips 2 cm, and a
// rerun is bit-identical. Bad walking configs exit 2 with FILE:LINE: KEY before simulating.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "support/cli_run.hpp"
#include "support/closed_loop_runs.hpp"

namespace {

namespace fe = fmpc::experiments;
namespace fs = std::filesystem;

using fmpc_test::run_once;
using fmpc_test::sims;

// summary.json without its measured (wall-clock) fields.
nlohmann::json simulated_summary(const fe::ClosedLoopSummary& s) {
  nlohmann::json j = fe::summary_to_json(s);
  for (const std::string& f : fe::measured_summary_fields()) {
    const std::size_t dot = f.find('.');
    j[f.substr(0, dot)].erase(f.substr(dot + 1));
  }
  return j;
}

void expect_walks(const std::string& name) {
  const fe::ClosedLoopSummary& s = run_once(name).summary;
  fmpc_test::expect_rigid_walk(name, s);
  ASSERT_TRUE(s.wbc.has_value());
  EXPECT_FALSE(s.steps.empty());
  EXPECT_GT(s.wbc->min_base_height_m, 0.8 * s.wbc->standing_base_height_m);
  EXPECT_GT(s.solves, 0);
}

void expect_bit_identical_rerun(const std::string& name) {
  const fe::ClosedLoopResult& a = run_once(name);
  const fe::ClosedLoopResult b = fe::run_closed_loop(fe::load_closed_loop_config(sims(name)));
  EXPECT_EQ(simulated_summary(a.summary).dump(), simulated_summary(b.summary).dump());
  ASSERT_EQ(a.timeseries.columns, b.timeseries.columns);
  ASSERT_EQ(a.timeseries.values.size(), b.timeseries.values.size());
  EXPECT_EQ(std::memcmp(a.timeseries.values.data(), b.timeseries.values.data(),
                        a.timeseries.values.size() * sizeof(double)),
            0);
}

TEST(RigidWalk, IcpStraightLegWalkReachesTheEnd) { expect_walks("atlas_wbc_walk.yaml"); }
TEST(RigidWalk, IcpStraightLegWalkRerunsBitIdentically) {
  expect_bit_identical_rerun("atlas_wbc_walk.yaml");
}
TEST(RigidWalk, IcpBentLegWalkReachesTheEnd) { expect_walks("atlas_wbc_walk_bent.yaml"); }
TEST(RigidWalk, IcpBentLegWalkRerunsBitIdentically) {
  expect_bit_identical_rerun("atlas_wbc_walk_bent.yaml");
}
TEST(RigidWalk, MpcWalkReachesTheEnd) { expect_walks("atlas_mpc_wbc_walk.yaml"); }
// Undisturbed, the MPC should not need to move the steps: its reduced-order run of the same
// plan moves them by at most 1.3 cm. The full body gets within 3 cm (the foothold tolerance)
// once the whole-body QP realizes the MPC's CMP (the config's momentum weight,
// docs/closed_loop.md); at the default weight step 2 landed 19 cm ahead of nominal.
TEST(RigidWalk, MpcWalkKeepsTheStepsWithinThreeCentimetresOfNominal) {
  const fe::ClosedLoopSummary& s = run_once("atlas_mpc_wbc_walk.yaml").summary;
  std::cout << "atlas_mpc_wbc_walk: max step adjustment " << s.max_step_adjustment_m << " m\n";
  EXPECT_LE(s.max_step_adjustment_m, 0.03);
}
TEST(RigidWalk, MpcWalkRerunsBitIdentically) {
  expect_bit_identical_rerun("atlas_mpc_wbc_walk.yaml");
}

TEST(RigidWalk, TurnInPlaceReachesTheEnd) { expect_walks("atlas_wbc_turn.yaml"); }
TEST(RigidWalk, TurnInPlaceRerunsBitIdentically) {
  expect_bit_identical_rerun("atlas_wbc_turn.yaml");
}

// The turn lands every foot at its planned yaw, the last ones at 90 degrees.
TEST(RigidWalk, TurnInPlaceEndsNinetyDegreesAround) {
  const fe::ClosedLoopSummary& s = run_once("atlas_wbc_turn.yaml").summary;
  ASSERT_EQ(s.steps.size(), 6u);
  for (const fe::StepRecord& st : s.steps) {
    ASSERT_TRUE(st.landed) << st.index;
    EXPECT_NEAR(st.achieved.z(), st.planned.z(), 0.02) << "step " << st.index;
  }
  EXPECT_NEAR(s.steps.back().achieved.z(), std::numbers::pi / 2.0, 0.02);
}

// Pushes in the middle of step 4's swing, recovered by moving that step (plan inversion).
TEST(RigidWalk, LateralPushInSwingIsRecoveredByMovingTheStep) {
  expect_walks("atlas_wbc_push_lateral.yaml");
  const fe::ClosedLoopSummary& s = run_once("atlas_wbc_push_lateral.yaml").summary;
  ASSERT_GE(s.steps.size(), 5u);
  EXPECT_GT(s.steps[4].achieved.y() - s.steps[4].nominal.y(), 0.05);  // toward the push
}
TEST(RigidWalk, ForwardPushInSwingIsRecoveredByMovingTheStep) {
  expect_walks("atlas_wbc_push_forward.yaml");
  const fe::ClosedLoopSummary& s = run_once("atlas_wbc_push_forward.yaml").summary;
  ASSERT_GE(s.steps.size(), 5u);
  EXPECT_GT(s.steps[4].achieved.x() - s.steps[4].nominal.x(), 0.05);
}

// The same forward push with the swing speed-up (3.10-3.13): the whole-body controller re-times
// its swing, so the pushed step lands on the shortened touchdown rather than the one commanded
// at lift-off (before the swing was re-timed it landed 0.2 s after its shortened command). The
// detection lag (touchdown_s - commanded_touchdown_s) is the walk's own: the detector's 5 ms hold
// and the foot's tracking lag, 5-36 ms in the same walk without speed-up; the final step (which
// lands 0.1 s late in both walks, the final transfer's slower DCM) is left out.
TEST(RigidWalk, ForwardPushWithSpeedUpLandsOnTheShortenedTouchdown) {
  expect_walks("atlas_wbc_push_forward_speedup.yaml");
  const fe::ClosedLoopSummary& s = run_once("atlas_wbc_push_forward_speedup.yaml").summary;
  const fe::ClosedLoopSummary& plain = run_once("atlas_wbc_push_forward.yaml").summary;
  ASSERT_EQ(s.steps.size(), plain.steps.size());
  ASSERT_GE(s.steps.size(), 6u);
  for (std::size_t i = 0; i + 1 < s.steps.size(); ++i) {
    const fe::StepRecord& st = s.steps[i];
    ASSERT_TRUE(st.touchdown_s && st.commanded_touchdown_s && st.lift_off_touchdown_s) << i;
    const double lag = *st.touchdown_s - *st.commanded_touchdown_s;
    const double plain_lag = *plain.steps[i].touchdown_s - *plain.steps[i].commanded_touchdown_s;
    std::cout << "step " << i << ": commanded at lift-off " << *st.lift_off_touchdown_s
              << " s, at touchdown " << *st.commanded_touchdown_s << " s, detected "
              << *st.touchdown_s << " s (lag " << 1e3 * lag << " ms; without speed-up "
              << 1e3 * plain_lag << " ms)\n";
    EXPECT_GE(lag, 0.0) << i;
    EXPECT_LT(lag, 0.045) << i;
  }
  // The pushed step: shortened by tens of ms, and the foot lands before the touchdown commanded
  // at its lift-off, earlier than the same step without speed-up.
  const fe::StepRecord& pushed = s.steps[4];
  EXPECT_LT(*pushed.commanded_touchdown_s, *pushed.lift_off_touchdown_s - 0.04);
  EXPECT_LT(*pushed.touchdown_s, *pushed.lift_off_touchdown_s - 0.02);
  EXPECT_LT(*pushed.touchdown_s, *plain.steps[4].touchdown_s - 0.05);
  // The speed-up takes part of the recovery off the step adjustment.
  EXPECT_LT(s.max_step_adjustment_m, 0.5 * plain.max_step_adjustment_m);
}
TEST(RigidWalk, ForwardPushWithSpeedUpRerunsBitIdentically) {
  expect_bit_identical_rerun("atlas_wbc_push_forward_speedup.yaml");
}

// Straight legs (5.8 + the privileged configuration) against the same walk with bent legs
// (5.7 + a CoM height PD): the mean stance knee angle must be at most half the bent run's.
TEST(RigidWalk, StraightLegsHalveTheMeanStanceKneeOfBentLegs) {
  const fe::ClosedLoopSummary& straight = run_once("atlas_wbc_walk.yaml").summary;
  const fe::ClosedLoopSummary& bent = run_once("atlas_wbc_walk_bent.yaml").summary;
  ASSERT_TRUE(straight.wbc && bent.wbc);
  std::cout << "mean stance knee: straight " << straight.wbc->mean_stance_knee_angle_rad
            << " rad, bent " << bent.wbc->mean_stance_knee_angle_rad << " rad\n";
  EXPECT_LE(straight.wbc->mean_stance_knee_angle_rad, 0.5 * bent.wbc->mean_stance_knee_angle_rad);
}

// Toe-off (5.5) emerges in at least half of the straight walk's transfers.
TEST(RigidWalk, StraightLegsUseToeOffInHalfTheTransfers) {
  const fe::ClosedLoopSummary& straight = run_once("atlas_wbc_walk.yaml").summary;
  ASSERT_TRUE(straight.wbc);
  std::cout << "toe-off share of the transfers: " << straight.wbc->toe_off_fraction << "\n";
  EXPECT_GE(straight.wbc->toe_off_fraction, 0.5);
  EXPECT_LE(straight.wbc->toe_off_fraction, 1.0);
}

// The DCM tracking error of summary.json is the timeseries' ‖(dcm − dcm_ref)_xy‖ (RMS and
// max over its rows), recomputed here from the columns.
void expect_dcm_tracking_matches_the_columns(const fe::ClosedLoopResult& r) {
  ASSERT_TRUE(r.summary.wbc);
  const std::vector<std::string>& c = r.timeseries.columns;
  const auto col = [&](const std::string& name) {
    const auto it = std::find(c.begin(), c.end(), name);
    EXPECT_NE(it, c.end()) << name;
    return static_cast<std::size_t>(it - c.begin());
  };
  const std::size_t dx = col("dcm_x"), dy = col("dcm_y"), rx = col("dcm_ref_x"),
                    ry = col("dcm_ref_y");
  const std::size_t w = c.size();
  ASSERT_EQ(r.timeseries.values.size() % w, 0u);
  const std::size_t rows = r.timeseries.values.size() / w;
  ASSERT_GT(rows, 0u);
  double sq = 0.0, max = 0.0;
  for (std::size_t i = 0; i < rows; ++i) {
    const double* v = &r.timeseries.values[i * w];
    const double e = std::hypot(v[dx] - v[rx], v[dy] - v[ry]);
    sq += e * e;
    max = std::max(max, e);
  }
  EXPECT_NEAR(r.summary.wbc->dcm_tracking_rms_m, std::sqrt(sq / static_cast<double>(rows)), 1e-12);
  EXPECT_NEAR(r.summary.wbc->dcm_tracking_max_m, max, 1e-12);
}

TEST(RigidWalk, DcmTrackingErrorIsTheTimeseriesError) {
  expect_dcm_tracking_matches_the_columns(run_once("atlas_wbc_walk.yaml"));
  expect_dcm_tracking_matches_the_columns(run_once("atlas_wbc_walk_bent.yaml"));
}

// With straight legs the ICP is tracked no worse than with bent legs by more than 20%.
TEST(RigidWalk, StraightLegsTrackTheDcmWithinTwentyPercentOfBentLegs) {
  const fe::ClosedLoopSummary& straight = run_once("atlas_wbc_walk.yaml").summary;
  const fe::ClosedLoopSummary& bent = run_once("atlas_wbc_walk_bent.yaml").summary;
  ASSERT_TRUE(straight.wbc && bent.wbc);
  std::cout << "DCM tracking RMS / max: straight " << straight.wbc->dcm_tracking_rms_m << " / "
            << straight.wbc->dcm_tracking_max_m << " m, bent " << bent.wbc->dcm_tracking_rms_m
            << " / " << bent.wbc->dcm_tracking_max_m << " m\n";
  EXPECT_GT(bent.wbc->dcm_tracking_rms_m, 0.0);
  EXPECT_LE(straight.wbc->dcm_tracking_rms_m, 1.2 * bent.wbc->dcm_tracking_rms_m);
}

// The files fmpc sim writes: the wbc object and the whole-body columns.
TEST(RigidWalk, WritesTheWbcSummaryAndTheWholeBodyColumns) {
  const fe::ClosedLoopResult& r = run_once("atlas_wbc_walk.yaml");
  const fs::path dir = fs::temp_directory_path() / "fmpc_rigid_walk_test_files";
  fs::remove_all(dir);
  fe::write_closed_loop(r, dir.string());
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["simulator"], "rigid_body");
  for (const char* key : {"qp_median_s", "qp_p99_s", "qp_failed", "tick_median_s",
                          "torque_clamped_ticks", "real_time_factor", "mean_stance_knee_angle_rad",
                          "toe_off_fraction", "dcm_tracking_rms_m", "dcm_tracking_max_m"})
    EXPECT_TRUE(j["wbc"].contains(key)) << key;
  EXPECT_GT(j["wbc"]["qp_median_s"].get<double>(), 0.0);
  std::ifstream ts(dir / "timeseries.csv");
  std::string header;
  std::getline(ts, header);
  for (const char* col : {"t,com_x", "base_z", "left_knee", "right_knee", "left_fz", "right_tz",
                          "left_leg_state", "right_leg_state"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  fs::remove_all(dir);
}

// ------------------------------------------------------------------ bad input: exit 2, no run

using fmpc_test::CliRun;

CliRun sim(const std::string& config, const std::string& out) {
  return fmpc_test::run_fmpc({"sim", config, "--out", out, "--no-plot"});
}

// The walk config with `replace` substituted for `pattern`, in a temporary folder.
std::string variant(const std::string& name, const std::string& pattern,
                    const std::string& replace) {
  std::ifstream in(sims("atlas_wbc_walk.yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::size_t at = text.find(pattern);
  EXPECT_NE(at, std::string::npos) << pattern;
  if (at != std::string::npos) text.replace(at, pattern.size(), replace);
  // The copy lives in a temporary folder: the URDF by its absolute path.
  const std::string robot = "robot: data/robots/atlas.urdf";
  const std::size_t r = text.find(robot);
  if (r != std::string::npos)
    text.replace(r, robot.size(),
                 "robot: " + std::string(FMPC_SOURCE_DIR) + "/data/robots/atlas.urdf");
  const fs::path dir = fs::temp_directory_path() / "fmpc_rigid_walk_test_bad";
  fs::create_directories(dir);
  const fs::path file = dir / name;
  std::ofstream(file) << text;
  return file.string();
}

int line_of(const std::string& file, const std::string& needle) {
  std::ifstream in(file);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.find(needle) != std::string::npos) return n;
  }
  return -1;
}

void expect_refused(const std::string& file, const std::string& key, int line) {
  const fs::path out = fs::temp_directory_path() / "fmpc_rigid_walk_test_bad_out";
  fs::remove_all(out);
  const CliRun r = sim(file, out.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(file + ":" + std::to_string(line) + ": " + key + ":"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out / "summary.json")) << "a run was written";
}

TEST(RigidWalkConfig, AStepOutOfReachIsRefusedBeforeAnySimulation) {
  const std::string f = variant("reach.yaml", "step_length: 0.4", "step_length: 0.9");
  expect_refused(f, "plan.steps[0]", line_of(f, "generator:"));
}

TEST(RigidWalkConfig, AStepWithoutTerrainUnderItIsRefused) {
  // Stairs after a 0.2 m approach under a flat plan: the first step (x = 0.4 m) finds a tread
  // about 0.39 m up where the plan puts its foot at 0.
  const std::string f = variant("no_surface.yaml", "torque_limits: urdf",
                                "terrain:\n  type: stairs\n  x_start: 0.0\n  approach: 0.2\n"
                                "torque_limits: urdf");
  expect_refused(f, "plan.steps[0]", line_of(f, "generator:"));
}

TEST(RigidWalkConfig, ARobotWithoutTheNamedFramesIsRefused) {
  // The URDF with its left toe frame renamed.
  std::ifstream in(std::string(FMPC_SOURCE_DIR) + "/data/robots/atlas.urdf");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string urdf = ss.str();
  for (std::size_t at = urdf.find("\"l_toe\""); at != std::string::npos;
       at = urdf.find("\"l_toe\"", at))
    urdf.replace(at, 7, "\"l_toe_tip\"");
  const fs::path dir = fs::temp_directory_path() / "fmpc_rigid_walk_test_bad";
  fs::create_directories(dir);
  std::ofstream(dir / "no_toe.urdf") << urdf;
  const std::string f = variant("no_toe.yaml", "robot: data/robots/atlas.urdf",
                                "robot: " + (dir / "no_toe.urdf").string());
  expect_refused(f, "robot", line_of(f, "robot:"));
}

TEST(RigidWalkConfig, AMisspelledWbcKeyNamesItsLine) {
  const std::string f = variant("typo.yaml", "straight_legs: true", "straigth_legs: true");
  expect_refused(f, "wbc.straigth_legs", line_of(f, "straigth_legs"));
}

}  // namespace
