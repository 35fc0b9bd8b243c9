#pragma once
// Two solving ticks of one MPC window layout (docs/mpc.md), for the branch-and-bound reuse
// tests: the problem of the bench's walk (6 steps of 0.3 m, ESCHER-like robot, Table 2.2
// weights with m window steps) at time t with the DCM at the initial feet's midpoint plus
// `offset`, and 0.05 s later with the DCM moved on by `drift`.
#include <array>
#include <utility>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/mpc/mpc_problem.hpp"

namespace fmpc_test {

inline std::array<fmpc::mpc::MpcProblem, 2> two_mpc_ticks(int m, double t,
                                                          const Eigen::Vector2d& offset,
                                                          const Eigen::Vector2d& drift) {
  fmpc::dynamics::GaitTiming timing;
  timing.swing_time = 1.125;
  timing.transfer_time = 0.375;
  timing.final_transfer_time = 0.5;
  fmpc::mpc::MpcInput in;
  in.plan = fmpc::dynamics::straight_walking(6, 0.3, 0.25, timing);
  in.robot = fmpc::dynamics::escher_like();
  fmpc::mpc::MpcWeights weights = fmpc::mpc::table_2_2();
  weights.steps = m;
  in.time = t;
  in.dcm = 0.5 * (in.plan.initial_left.position + in.plan.initial_right.position).head<2>();
  in.dcm += offset;
  fmpc::mpc::MpcProblem first = fmpc::mpc::build_problem(in, weights);
  in.time = t + 0.05;
  in.dcm += drift;
  fmpc::mpc::MpcProblem second = fmpc::mpc::build_problem(in, weights);
  return {std::move(first), std::move(second)};
}

}  // namespace fmpc_test
