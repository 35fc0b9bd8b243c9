// The full stack on uneven terrain (data/sims/atlas_wbc_stairs.yaml, Figure 5.12, and
// atlas_wbc_cinder_blocks.yaml, Figures 2.15-2.16), through the code `fmpc sim` runs: no fall,
// every achieved foothold within 3 cm of its planned one, no stance foot slipping 2 cm, and
// each foot landing at its tread's or tier's height. One run per test (ctest runs each test
// in its own process), so that the suite stays inside its budget.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "support/closed_loop_runs.hpp"

namespace {

namespace fe = fmpc::experiments;
namespace fs = std::filesystem;

using fmpc_test::sims;

// Column `name` of a run's time series, row by row.
std::vector<double> column(const fe::ClosedLoopResult& r, const std::string& name) {
  const auto& cols = r.timeseries.columns;
  const auto it = std::find(cols.begin(), cols.end(), name);
  EXPECT_NE(it, cols.end()) << name;
  std::vector<double> out;
  if (it == cols.end()) return out;
  const std::size_t c = static_cast<std::size_t>(it - cols.begin());
  for (std::size_t i = c; i < r.timeseries.values.size(); i += cols.size())
    out.push_back(r.timeseries.values[i]);
  return out;
}

// Runs `name` and checks the walk; returns the run for the terrain checks.
fe::ClosedLoopResult expect_walks(const std::string& name) {
  const fe::ClosedLoopConfig config = fe::load_closed_loop_config(sims(name));
  fe::ClosedLoopResult r = fe::run_closed_loop(config);
  const fe::ClosedLoopSummary& s = r.summary;
  fmpc_test::expect_rigid_walk(name, s);
  EXPECT_EQ(s.steps.size(), config.plan.steps.size());
  return r;
}

// Each foot ends standing on the surface its last step was planned on: the sole's height in
// the final row against the plan's height (a foot that missed a tread would be 0.2 m off).
void expect_feet_on_last_steps(const std::string& name, const fe::ClosedLoopResult& r) {
  const fe::ClosedLoopConfig config = fe::load_closed_loop_config(sims(name));
  const auto& steps = config.plan.steps;
  ASSERT_GE(steps.size(), 2u);
  const std::vector<double> lz = column(r, "left_z");
  const std::vector<double> rz = column(r, "right_z");
  ASSERT_FALSE(lz.empty());
  for (const auto& st : {steps[steps.size() - 2], steps.back()}) {
    const double z = st.side == fmpc::dynamics::Side::left ? lz.back() : rz.back();
    EXPECT_NEAR(z, st.position.z(), 0.01) << fmpc::dynamics::to_string(st.side);
  }
}

TEST(RigidTerrainWalk, ClimbsFiveStairs) {
  const fe::ClosedLoopResult r = expect_walks("atlas_wbc_stairs.yaml");
  expect_feet_on_last_steps("atlas_wbc_stairs.yaml", r);
  // The CoM ends five rises up (0.98 m), within 3 cm.
  const std::vector<double> com_z = column(r, "com_z");
  ASSERT_FALSE(com_z.empty());
  std::cout << "stairs: CoM rise " << com_z.back() - com_z.front() << " m\n";
  EXPECT_NEAR(com_z.back() - com_z.front(), 5 * 0.19685, 0.03);
}

TEST(RigidTerrainWalk, WalksOverTheCinderBlocks) {
  const fe::ClosedLoopResult r = expect_walks("atlas_wbc_cinder_blocks.yaml");
  expect_feet_on_last_steps("atlas_wbc_cinder_blocks.yaml", r);
  // Up 0.3 m and back down: the CoM ends at its starting height, within 3 cm, having been at
  // least 0.25 m higher on the top tier.
  const std::vector<double> com_z = column(r, "com_z");
  ASSERT_FALSE(com_z.empty());
  const double top = *std::max_element(com_z.begin(), com_z.end());
  std::cout << "cinder blocks: CoM highest " << top - com_z.front() << " m, end "
            << com_z.back() - com_z.front() << " m\n";
  EXPECT_NEAR(com_z.back(), com_z.front(), 0.03);
  EXPECT_GT(top - com_z.front(), 0.25);
}

// The stairs config with `pattern` replaced, in a temporary folder (robot and plan by their
// absolute paths); returns the file and the 1-based line where `line_of` is.
std::pair<std::string, int> stairs_variant(const std::string& pattern, const std::string& replace,
                                           const std::string& line_of) {
  std::ifstream in(sims("atlas_wbc_stairs.yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto sub = [&](const std::string& a, const std::string& b) {
    const std::size_t at = text.find(a);
    EXPECT_NE(at, std::string::npos) << a;
    if (at != std::string::npos) text.replace(at, a.size(), b);
  };
  const std::string src = FMPC_SOURCE_DIR;
  sub("robot: data/robots/atlas.urdf", "robot: " + src + "/data/robots/atlas.urdf");
  sub("plan: ../plans/", "plan: " + src + "/data/plans/");
  sub(pattern, replace);
  const std::size_t at = text.find(line_of);
  EXPECT_NE(at, std::string::npos) << line_of;
  const int line =
      1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  const fs::path file = fs::temp_directory_path() / "fmpc_rigid_terrain_bad.yaml";
  std::ofstream(file) << text;
  return {file.string(), line};
}

void expect_config_error(const std::pair<std::string, int>& f, const std::string& key) {
  try {
    (void)fe::load_closed_loop_config(f.first);
    ADD_FAILURE() << "no error for " << key;
  } catch (const fe::ConfigError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_EQ(e.line(), f.second) << e.what();
  }
  fs::remove(f.first);
}

TEST(RigidTerrainWalkConfig, AMisspelledToeOffThresholdNamesItsLine) {
  expect_config_error(
      stairs_variant("toe_off: {enabled: true, cop_toe_distance: 1.0}",
                     "toe_off: {enabled: true, cop_toe_distanse: 1.0}", "cop_toe_distanse"),
      "wbc.toe_off.cop_toe_distanse");
}

TEST(RigidTerrainWalkConfig, AStepUpLiftFractionOutsideTheSwingIsRefused) {
  expect_config_error(stairs_variant("  straight_legs: true\n",
                                     "  straight_legs: true\n  step_up_lift_fraction: 1.5\n",
                                     "step_up_lift_fraction"),
                      "wbc.step_up_lift_fraction");
}

}  // namespace
