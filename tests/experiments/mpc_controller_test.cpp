// Tests of the MPC WalkingController adapter (experiments/src/mpc_controller.cpp): option
// parsing with file/line/key errors, and the command of a tick.
#include "fmpc/experiments/mpc_controller.hpp"

#include <gtest/gtest.h>

#include "fmpc/experiments/yaml_util.hpp"

namespace fmpc::experiments {
namespace {

TEST(MpcController, OptionsParseAndDefaultToTable22) {
  const MpcControllerOptions d = parse_mpc_controller_options(YAML::Node(), "x.yaml");
  EXPECT_EQ(d.settings.weights.r_f, mpc::table_2_2().r_f);
  EXPECT_TRUE(d.settings.dcm_prediction);
  const YAML::Node n = load_yaml_string(
      "controller:\n  type: mpc\n  weights: table_2_1:2\n  r_f: 100\n  dcm_prediction: false\n"
      "  solve_latency: 0.1\n  node_limit: 50\n  terrain_regions: true\n",
      "c.yaml");
  const MpcControllerOptions o = parse_mpc_controller_options(n["controller"], "c.yaml");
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

TEST(MpcController, TickCommandsTheStepInProgressAndAFiniteVrp) {
  MpcWalkingController c(MpcControllerOptions{});
  ControllerContext ctx;
  ctx.robot = dynamics::escher_like();
  ctx.plan = dynamics::straight_walking(4, 0.3, 0.25);
  ctx.initial.com = Eigen::Vector3d(0.0, 0.0, ctx.robot.com_height);
  c.reset(ctx);
  long solves = 0;
  const std::vector<dynamics::Phase> phases = dynamics::timeline(ctx.plan);
  for (int i = 0; i < 50; ++i) {
    dynamics::WalkingObservation obs;
    obs.time = i * 0.004;
    obs.com = ctx.initial.com;
    const dynamics::WalkingCommand cmd = c.tick(obs);
    solves += cmd.solved ? 1 : 0;
    EXPECT_FALSE(cmd.solve_failed);
    ASSERT_TRUE(cmd.cop.allFinite());
    EXPECT_EQ(cmd.cop, cmd.cmp);
    ASSERT_TRUE(cmd.step.active);
    EXPECT_EQ(cmd.step.index, 0u);
    EXPECT_EQ(cmd.step.side, dynamics::Side::left);
    EXPECT_DOUBLE_EQ(cmd.step.lift_off_time, phases[1].t_begin);
    EXPECT_DOUBLE_EQ(cmd.step.touchdown_time, phases[1].t_end);
    EXPECT_EQ(cmd.extras.size(), c.extra_columns().size());
  }
  // Start-up solve at t = 0, then one every 0.05 s up to t = 0.196.
  EXPECT_EQ(solves, 4);
  EXPECT_THROW(MpcWalkingController(MpcControllerOptions{}).tick(dynamics::WalkingObservation{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::experiments
