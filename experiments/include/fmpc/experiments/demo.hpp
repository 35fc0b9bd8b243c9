#pragma once
/// @file demo.hpp
/// The built-in solver demo (`fmpc demo`): embedded problems solved by every convex solver.

#include <iosfwd>

#include "fmpc/miqp/problem.hpp"

namespace fmpc::experiments {

/// An ICP-feedback-sized QP: 6 variables (CoP feedback δ, CMP offset κ, step adjustment Δf in
/// x and y), 12 inequalities (CoP box, CMP box, step box), strictly convex.
miqp::Problem demo_feedback_qp();

/// Projection of a desired footstep onto the two-circle reachable lens (two second-order
/// cones); its optimum has a closed form, printed next to the solvers' answers.
miqp::Problem demo_reachability_socp();

/// x1 + x2 >= 2 and x1 + x2 <= 1: primal infeasible.
miqp::Problem demo_infeasible_qp();

/// Runs the demo, printing a table; returns 0 when every solver's status was the expected one
/// and the answers agree, 1 otherwise.
int run_solver_demo(std::ostream& out);

}  // namespace fmpc::experiments
