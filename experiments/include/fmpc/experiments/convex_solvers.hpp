#pragma once
/// @file convex_solvers.hpp
/// One entry point over the convex solvers (our interior point, our active set, Ipopt), so the
/// commands and benchmarks run every solver through the same code.

#include <optional>
#include <string>
#include <string_view>

#include "fmpc/miqp/problem.hpp"
#include "fmpc/miqp/result.hpp"

namespace fmpc::experiments {

enum class ConvexSolver { ipm, active_set, ipopt };

constexpr std::string_view to_string(ConvexSolver s) {
  switch (s) {
    case ConvexSolver::ipm:
      return "ipm";
    case ConvexSolver::active_set:
      return "active-set";
    case ConvexSolver::ipopt:
      return "ipopt";
  }
  return "unknown";
}

/// Parses "ipm", "active-set" or "ipopt"; nullopt otherwise.
std::optional<ConvexSolver> parse_convex_solver(std::string_view name);

struct ConvexSolveOptions {
  double tol = 1e-8;          ///< relative (and absolute) tolerance
  double time_limit_s = 0.0;  ///< 0: none
  bool verbose = false;
};

/// A solver's result and the wall time of its setup + solve, measured here the same way for
/// every solver.
struct ConvexRun {
  miqp::Result result;
  double wall_time_s = 0.0;
};

/// Solves with the chosen solver. Throws std::invalid_argument when the solver refuses the
/// data (e.g. the active set on an SOCP or a singular P).
ConvexRun solve_convex(const miqp::Problem& problem, ConvexSolver solver,
                       const ConvexSolveOptions& options);

}  // namespace fmpc::experiments
