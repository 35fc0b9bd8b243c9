// Tests of the MPC as a WalkingController (mpc/src/walking_controller.cpp): the command of a
// tick against the plan's timeline and the solve period.
#include "fmpc/mpc/walking_controller.hpp"

#include <gtest/gtest.h>

namespace fmpc::mpc {
namespace {

TEST(MpcWalkingController, TickCommandsTheStepInProgressAndAFiniteVrp) {
  MpcControllerOptions options;
  options.cmp_margin = 0.0;  // the CMP on the CoP (loop_test.cpp checks the margin)
  MpcWalkingController c(options);
  dynamics::ControllerContext ctx;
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
}  // namespace fmpc::mpc
