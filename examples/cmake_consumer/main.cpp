// A program outside the FootstepMPC tree: one QP with a closed-form answer through the
// interior point, and one footstep MPC solve (Table 2.1, plan 1 of the dissertation).
// Exit code 0 when both solves are right.
#include <cmath>
#include <filesystem>
#include <iostream>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/problem.hpp"
#include "fmpc/mpc/mpc_problem.hpp"

int main() {
  namespace miqp = fmpc::miqp;
  // minimize ½‖x - (1, 2)‖² subject to x1 + x2 <= 1: the projection onto the half plane,
  // x* = (0, 1), objective 1.
  miqp::DenseProblem d;
  d.P = Eigen::Matrix2d::Identity();
  d.q = Eigen::Vector2d(-1.0, -2.0);
  d.r = 2.5;
  d.A = Eigen::RowVector2d(1.0, 1.0);
  d.b = Eigen::VectorXd::Constant(1, 1.0);
  d.cones = {{miqp::ConeType::nonnegative, 1}};
  const miqp::Result qp = miqp::solve_ipm(d.to_sparse());
  const double qp_error = (qp.x - Eigen::Vector2d(0.0, 1.0)).norm();
  std::cout << "qp: " << miqp::to_string(qp.status) << ", x = (" << qp.x[0] << ", " << qp.x[1]
            << "), objective " << qp.info.objective << "\n";

  // The chapter 2 MPC on 4 steps of 0.2 m, starting at rest between the feet.
  fmpc::dynamics::GaitTiming timing;
  timing.swing_time = 1.125;
  timing.transfer_time = 0.375;
  timing.final_transfer_time = 0.375;
  fmpc::mpc::MpcInput in;
  in.plan = fmpc::dynamics::straight_walking(4, 0.2, 0.25, timing);
  in.robot = fmpc::dynamics::escher_like();
  in.dcm = 0.5 * (in.plan.initial_left.position + in.plan.initial_right.position).head<2>();
  const fmpc::mpc::MpcProblem mp = fmpc::mpc::build_problem(in, fmpc::mpc::table_2_1(1));
  const fmpc::mpc::MpcSolution sol = fmpc::mpc::solve(mp);
  std::cout << "mpc: " << miqp::to_string(sol.status) << ", " << sol.steps.size()
            << " window steps, " << sol.nodes << " nodes\n";
  for (std::size_t i = 0; i < sol.steps.size(); ++i)
    std::cout << "  step " << mp.steps[i].plan_index << ": (" << sol.steps[i].x() << ", "
              << sol.steps[i].y() << "), yaw " << sol.yaws[i] << "\n";

  const bool data =
      std::filesystem::exists(std::filesystem::path(FMPC_DATA_DIR) / "mpc" / "plan_1.yaml");
  std::cout << "data: " << FMPC_DATA_DIR << (data ? "" : " (plan_1.yaml missing)") << "\n";
  const bool ok = qp.status == miqp::Status::solved && qp_error < 1e-6 &&
                  std::abs(qp.info.objective - 1.0) < 1e-6 &&
                  sol.status == miqp::MipStatus::optimal && sol.steps.size() == 2 && data;
  std::cout << (ok ? "consumer: ok\n" : "consumer: FAILED\n");
  return ok ? 0 : 1;
}
