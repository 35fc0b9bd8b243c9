#pragma once
/// @file ipopt_adapter.hpp
/// The convex problem of problem.hpp solved by Ipopt (3.11, C++ TNLP interface, MUMPS). Used as
/// the reference in tests and as the peer in benchmarks; see docs/miqp_peers.md for the
/// formulation (the second-order cones become ‖u‖² - t² ≤ 0 with t ≥ 0) and the dual mapping.

#include <string>

#include "fmpc/miqp/problem.hpp"
#include "fmpc/miqp/result.hpp"

namespace fmpc::miqp {

/// Options passed to Ipopt. Every call creates its own IpoptApplication: no global state.
struct IpoptSettings {
  double tol = 1e-8;             ///< Ipopt tol, constr_viol_tol, dual_inf_tol and compl_inf_tol
  double acceptable_tol = 1e-6;  ///< Ipopt acceptable_tol (status almost_solved)
  int max_iterations = 3000;     ///< Ipopt max_iter
  double time_limit_s = 0.0;     ///< Ipopt max_cpu_time (CPU seconds); 0 or negative: none
  int print_level = 0;           ///< Ipopt print_level (0 silent ... 12)
  bool mehrotra_for_qp = false;  ///< mehrotra_algorithm yes on QPs / LPs (ignored with cones)
  std::string linear_solver = "mumps";  ///< Debian's Ipopt has MUMPS only (no ma27)
};

/// Solves the problem with Ipopt. Throws std::invalid_argument (from Problem::validate) on
/// invalid data and on invalid settings; every failure inside Ipopt is a status (an exception
/// thrown by Ipopt becomes numerical_error). Residuals in info are measured on the original
/// problem. Ipopt gives no infeasibility certificates: for primal_infeasible / dual_infeasible
/// x, z, y hold Ipopt's last iterate.
Result solve_ipopt(const Problem& problem, const IpoptSettings& settings = {});

}  // namespace fmpc::miqp
