#pragma once
/// @file qp.hpp
/// The QP entry points of the Python module in plain C++ (no Python types), so that a C++
/// program can make exactly the call footstep_mpc.solve_qp makes and the two can be timed side
/// by side. Only the optimization core (fmpc_miqp) is used.

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <string_view>

#include "fmpc/miqp/problem.hpp"

namespace fmpc::python {

/// The convex solvers behind solve_qp.
enum class QpSolver { ipm, active_set, ipopt };

/// Parses "ipm", "active_set" (or "active-set") or "ipopt"; throws std::invalid_argument.
QpSolver parse_qp_solver(std::string_view name);

/// The problem of the qpsolvers convention
///   minimize ½xᵀPx + qᵀx  subject to  Gx ≤ h,  Ax = b,  lb ≤ x ≤ ub
/// in the core's conic form: the rows of A (zero cone) first, then those of G (nonnegative),
/// the bounds as variable bounds. Empty G / A / lb / ub mean "absent". Sizes are checked here
/// ("FIELD: expected ..., got ..."), the data by Problem::validate in the solver.
miqp::Problem qp_problem(const miqp::SparseMatrix& P, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const miqp::SparseMatrix& G, const Eigen::Ref<const Eigen::VectorXd>& h,
                         const miqp::SparseMatrix& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                         const Eigen::Ref<const Eigen::VectorXd>& lb,
                         const Eigen::Ref<const Eigen::VectorXd>& ub);

/// A solve in the qpsolvers vocabulary: y multiplies Ax = b, z multiplies Gx ≤ h (≥ 0), z_box
/// the bounds, with Px + q + Gᵀz + Aᵀy + z_box = 0 at an optimum. For a mixed-integer file the
/// branch-and-bound fields are set and the duals are empty.
struct QpSolution {
  std::string status;  ///< the core's status vocabulary (status.hpp)
  Eigen::VectorXd x, y, z, z_box;
  double objective = 0.0;  ///< ½xᵀPx + qᵀx + r at x; +inf primal infeasible, -inf unbounded
  int iterations = 0;
  double setup_time_s = 0.0;  ///< as the solver reports it
  double solve_time_s = 0.0;  ///< as the solver reports it
  double wall_time_s = 0.0;   ///< setup + solve measured around the call
  double primal_residual = 0.0, dual_residual = 0.0, duality_gap = 0.0;
  // Mixed-integer solves only.
  bool mixed_integer = false;
  double gap = 0.0;
  double best_bound = 0.0;
  long nodes = 0;
  long relaxations = 0;
  std::string solver;
};

/// Solves a convex problem with m_eq leading zero-cone rows (qp_problem's layout; for another
/// layout pass m_eq = -1: z then holds the duals of every row in row order and y is empty).
/// Throws std::invalid_argument when the solver refuses the data.
QpSolution solve_convex_problem(const miqp::Problem& problem, int m_eq, QpSolver solver,
                                double time_limit_s = 0.0);

/// qp_problem + solve_convex_problem: the whole of footstep_mpc.solve_qp below the conversion
/// of the Python arguments.
QpSolution solve_qp(const miqp::SparseMatrix& P, const Eigen::Ref<const Eigen::VectorXd>& q,
                    const miqp::SparseMatrix& G, const Eigen::Ref<const Eigen::VectorXd>& h,
                    const miqp::SparseMatrix& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                    const Eigen::Ref<const Eigen::VectorXd>& lb,
                    const Eigen::Ref<const Eigen::VectorXd>& ub, QpSolver solver);

/// Reads a QPS/MPS or CBF file (.gz too) and solves it: with integer variables by the
/// branch-and-bound (solver "bnb" or empty), else by the convex solver named (default ipm).
/// Throws std::invalid_argument for unreadable or invalid files ("FILE:LINE: ...").
QpSolution solve_file(const std::string& path, const std::string& solver,
                      std::optional<double> time_limit_s);

}  // namespace fmpc::python
