// Tests of reading the MPC controller's options from YAML (experiments/src/config/mpc_config.cpp):
// values, defaults and file/line/key errors.
#include "fmpc/experiments/mpc_config.hpp"

#include <gtest/gtest.h>

#include <string>

#include "fmpc/experiments/yaml_util.hpp"

namespace fmpc::experiments {
namespace {

TEST(MpcController, OptionsParseAndDefaultToTable22) {
  const mpc::MpcControllerOptions d = parse_mpc_controller_options(YAML::Node(), "x.yaml");
  EXPECT_EQ(d.settings.weights.r_f, mpc::table_2_2().r_f);
  EXPECT_TRUE(d.settings.dcm_prediction);
  const YAML::Node n = load_yaml_string(
      "controller:\n  type: mpc\n  weights: table_2_1:2\n  r_f: 100\n  dcm_prediction: false\n"
      "  solve_latency: 0.1\n  node_limit: 50\n  terrain_regions: true\n",
      "c.yaml");
  const mpc::MpcControllerOptions o = parse_mpc_controller_options(n["controller"], "c.yaml");
  EXPECT_EQ(o.settings.weights.steps, 4);  // Table 2.1 row 2
  EXPECT_EQ(o.settings.weights.r_f, 100.0);
  EXPECT_FALSE(o.settings.dcm_prediction);
  EXPECT_EQ(o.settings.solve_latency, 0.1);
  EXPECT_EQ(o.settings.bnb.node_limit, 50);
  EXPECT_TRUE(o.terrain_regions);
}

TEST(MpcController, BadOptionsNameFileLineAndKey) {
  const YAML::Node n = load_yaml_string("controller:\n  type: mpc\n  r_ff: 3\n", "c.yaml");
  try {
    parse_mpc_controller_options(n["controller"], "c.yaml");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "c.yaml");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.key(), "controller.r_ff");
  }
  const YAML::Node w = load_yaml_string("controller:\n  weights: table_9\n", "w.yaml");
  EXPECT_THROW(parse_mpc_controller_options(w["controller"], "w.yaml"), ConfigError);
  const YAML::Node b = load_yaml_string("controller:\n  solve_period: -1\n", "b.yaml");
  EXPECT_THROW(parse_mpc_controller_options(b["controller"], "b.yaml"), ConfigError);
}

TEST(MpcController, PreviewWindowKeysSelectTheSlidingWindowAndRefuseOtherValues) {
  EXPECT_EQ(parse_mpc_controller_options(YAML::Node(), "x.yaml").settings.options.preview_window,
            mpc::PreviewWindow::fixed_end);
  const YAML::Node n =
      load_yaml_string("controller:\n  preview_window: sliding\n  sliding_window: 2.5\n", "s.yaml");
  const mpc::MpcControllerOptions o = parse_mpc_controller_options(n["controller"], "s.yaml");
  EXPECT_EQ(o.settings.options.preview_window, mpc::PreviewWindow::sliding);
  EXPECT_EQ(o.settings.options.sliding_window_s, 2.5);
  const YAML::Node bad = load_yaml_string("controller:\n  preview_window: fixed\n", "p.yaml");
  try {
    parse_mpc_controller_options(bad["controller"], "p.yaml");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.key(), "controller.preview_window");
    EXPECT_NE(std::string(e.what()).find("fixed_end or sliding"), std::string::npos) << e.what();
  }
  const YAML::Node zero = load_yaml_string("controller:\n  sliding_window: 0\n", "z.yaml");
  EXPECT_THROW(parse_mpc_controller_options(zero["controller"], "z.yaml"), ConfigError);
}

}  // namespace
}  // namespace fmpc::experiments
