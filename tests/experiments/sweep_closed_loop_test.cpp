// The closed_loop sweep case kind: the engine's generic bisection on push.magnitude brackets the
// same threshold as the runner's own max_recoverable_push, summary fields are the run's, and a
// bad scenario key is reported at its line in the spec.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/sweep.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "support/files.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

const std::string kSpecDir = std::string(FMPC_SOURCE_DIR) + "/data/sweeps";

// Fast steps in place, feedback + angular momentum, a lateral push in the middle of step 2's swing.
std::string spec_text(const std::string& extra_base) {
  return "kind: closed_loop\n"
         "base:\n"
         "  robot: ../robots/atlas.yaml\n"
         "  plan: {generator: stepping_in_place, steps: 4, step_width: 0.25, swing_time: 0.7,\n"
         "         transfer_time: 0.25, final_transfer_time: 1.0}\n"
         "  controller: {type: icp, angular_momentum: true}\n"
         "  simulator: {control_dt: 0.004}\n" +
         extra_base +
         "  push: {magnitude: 0.0, direction_deg: 90.0, step: 2, at: mid_swing, duration: 0.1}\n"
         "bisection:\n"
         "  name: max_push_n\n"
         "  parameter: push.magnitude\n"
         "  low: 0.0\n"
         "  high: 3000.0\n"
         "  tolerance: 2.0\n"
         "  success: {field: fell, equals: false}\n"
         "  fraction_of: capture_bound_push_n\n";
}

using fmpc_test::TempDir;

// Writes the spec `text` to DIR/sweeps/`name` with the robot at DIR/robots/atlas.yaml, as in
// data/, so that the spec's relative robot path resolves as in the shipped specs.
std::string write_spec(const TempDir& dir, const std::string& name, const std::string& text) {
  fs::create_directories(dir.path() / "sweeps");
  fs::create_directories(dir.path() / "robots");
  fs::copy_file(std::string(FMPC_SOURCE_DIR) + "/data/robots/atlas.yaml",
                dir.path() / "robots/atlas.yaml", fs::copy_options::overwrite_existing);
  return dir.file("sweeps/" + name, text);
}

TEST(SweepClosedLoop, BisectionBracketsTheRunnersMaximumRecoverablePush) {
  const TempDir dir;
  const SweepSpec spec = load_sweep_spec(write_spec(dir, "push.yaml", spec_text("")));
  const SweepCaseKind& kind = *SweepCaseRegistry::builtin().find("closed_loop");
  const SweepRow row = run_sweep_case(spec, kind, 0);
  ASSERT_EQ(find_field(row.fields, "error"), nullptr)
      << std::get<std::string>(*find_field(row.fields, "error"));
  ASSERT_EQ(std::get<std::string>(*find_field(row.fields, "max_push_n_status")), "bracketed");
  const double lo = std::get<double>(*find_field(row.fields, "max_push_n"));
  const double hi = std::get<double>(*find_field(row.fields, "max_push_n_fail"));
  EXPECT_LE(hi - lo, 2.0);
  // The kept summary is the recovered run at the found force.
  EXPECT_EQ(std::get<bool>(*find_field(row.fields, "fell")), false);

  // The runner's own bisection on the same scenario (an independent implementation).
  YAML::Node base = YAML::Clone(spec.base);
  base.remove("push");  // max_recoverable_push adds its own
  const fs::path ref_file = fs::path(spec.file).parent_path() / "ref.yaml";
  std::ofstream(ref_file) << YAML::Dump(base);
  const ClosedLoopConfig config = load_closed_loop_config(ref_file.string());
  PushSearch search;
  search.direction = std::numbers::pi / 2.0;
  search.step_index = 2;
  search.duration = 0.1;
  search.max_force = 3000.0;
  search.tolerance = 2.0;
  const PushSearchResult ref = max_recoverable_push(config, search);
  ASSERT_FALSE(ref.fell_unpushed);
  // Two valid brackets of one monotone threshold overlap.
  EXPECT_LE(lo, ref.min_failing_force_n);
  EXPECT_LE(ref.max_force_n, hi);
  EXPECT_GT(lo, 0.0);
}

// The capturability bound of each row is an upper bound of what the run recovers (the
// simulator is the LIPM the bound models, with the same CoP/CMP, reach and timing limits), and
// the fraction column is the maximum push over it.
TEST(SweepClosedLoop, RecoveredPushesStayWithinTheCaptureBound) {
  const TempDir dir;
  const std::vector<std::pair<std::string, double>> cases{
      {"  controller: {type: icp, angular_momentum: true}\n", 90.0},
      {"  controller: {type: icp, angular_momentum: true, speed_up: dynamics,\n"
       "               step_adjustment: plan_inversion}\n",
       0.0},
      {"  controller: {type: icp, step_adjustment: plan_inversion}\n", 90.0}};
  for (const auto& [controller, deg] : cases) {
    std::string text = spec_text("");
    const std::string old_controller = "  controller: {type: icp, angular_momentum: true}\n";
    text.replace(text.find(old_controller), old_controller.size(), controller);
    const std::string old_dir = "direction_deg: 90.0";
    text.replace(text.find(old_dir), old_dir.size(), "direction_deg: " + std::to_string(deg));
    const SweepSpec spec = load_sweep_spec(write_spec(dir, "bound.yaml", text));
    const SweepCaseKind& kind = *SweepCaseRegistry::builtin().find("closed_loop");
    const SweepRow row = run_sweep_case(spec, kind, 0);
    ASSERT_EQ(find_field(row.fields, "error"), nullptr)
        << std::get<std::string>(*find_field(row.fields, "error"));
    ASSERT_EQ(std::get<std::string>(*find_field(row.fields, "max_push_n_status")), "bracketed");
    const double push = std::get<double>(*find_field(row.fields, "max_push_n"));
    const double bound = std::get<double>(*find_field(row.fields, "capture_bound_push_n"));
    const double one = std::get<double>(*find_field(row.fields, "capture_bound_push_1_n"));
    EXPECT_EQ(std::get<std::int64_t>(*find_field(row.fields, "capture_bound_steps")), 2);
    EXPECT_GT(push, 0.0) << controller;
    EXPECT_LE(push, bound) << controller << " at " << deg << " deg";
    EXPECT_GT(one, 0.0);
    EXPECT_NEAR(std::get<double>(*find_field(row.fields, "max_push_n_fraction")), push / bound,
                1e-12);
  }
}

TEST(SweepClosedLoop, ABadScenarioKeyIsReportedAtItsLine) {
  const TempDir dir;
  const std::string p = write_spec(dir, "bad.yaml", spec_text("  simulatr: {dt: 0.001}\n"));
  try {
    validate_sweep(load_sweep_spec(p), SweepCaseRegistry::builtin());
    ADD_FAILURE() << "accepted an unknown key";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), p);
    EXPECT_EQ(e.line(), 8) << e.what();  // the simulatr line
    EXPECT_EQ(e.key(), "base.simulatr") << e.what();
  }
}

// The MPC's options are read with the rest of the case before any case runs: a misspelled MPC
// key stops `fmpc sweep` with exit code 2 at the key's line in the spec, and no row is written.
TEST(SweepClosedLoop, AMisspelledMpcKeyStopsTheSweepBeforeAnyCase) {
  const TempDir dir;
  std::string text = spec_text("");
  const std::string old_controller = "  controller: {type: icp, angular_momentum: true}\n";
  text.replace(text.find(old_controller), old_controller.size(),
               "  controller: {type: mpc, weights: table_2_2, r_ff: 3.0}\n");
  const std::string p = write_spec(dir, "bad_mpc.yaml", text);
  const fs::path out = fs::path(p).parent_path() / "bad_mpc_out";
  fs::remove_all(out);
  std::ostringstream o, e;
  const int rc = run_cli({"sweep", p, "--out", out.string()}, o, e);
  EXPECT_EQ(rc, 2) << e.str();
  EXPECT_NE(e.str().find(p + ":6:"), std::string::npos) << e.str();  // the controller line
  EXPECT_NE(e.str().find("r_ff"), std::string::npos) << e.str();
  EXPECT_FALSE(fs::exists(out / "results.csv"));
  EXPECT_EQ(o.str().find("case"), std::string::npos) << o.str();
}

TEST(SweepClosedLoop, ShippedSpecsAreValid) {
  for (const char* name :
       {"fig3_8_push_variants.yaml", "fig3_9_angular_momentum.yaml", "fig3_10_speed_up.yaml",
        "fig3_11_step_adjustment.yaml", "capturability_atlas.yaml"}) {
    const std::string path = kSpecDir + "/" + name;
    EXPECT_NO_THROW(validate_sweep(load_sweep_spec(path), SweepCaseRegistry::builtin())) << path;
  }
}

}  // namespace
}  // namespace fmpc::experiments
