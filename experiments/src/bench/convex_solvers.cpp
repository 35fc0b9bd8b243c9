#include "fmpc/experiments/convex_solvers.hpp"

#include <chrono>
#include <utility>

#include "fmpc/miqp/active_set.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"

namespace fmpc::experiments {

std::optional<ConvexSolver> parse_convex_solver(std::string_view name) {
  for (ConvexSolver s : {ConvexSolver::ipm, ConvexSolver::active_set, ConvexSolver::ipopt})
    if (name == to_string(s)) return s;
  return std::nullopt;
}

ConvexRun solve_convex(const miqp::Problem& problem, ConvexSolver solver,
                       const ConvexSolveOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  miqp::Result result;
  switch (solver) {
    case ConvexSolver::ipm: {
      miqp::IpmSettings s;
      s.eps_abs = options.tol;
      s.eps_rel = options.tol;
      s.time_limit_s = options.time_limit_s;
      s.verbose = options.verbose;
      result = miqp::solve_ipm(problem, s);
      break;
    }
    case ConvexSolver::active_set:
      result = miqp::solve_active_set(problem);
      break;
    case ConvexSolver::ipopt: {
      miqp::IpoptSettings s;
      s.tol = options.tol;
      s.time_limit_s = options.time_limit_s;
      if (options.verbose) s.print_level = 5;
      result = miqp::solve_ipopt(problem, s);
      break;
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {std::move(result), wall};
}

}  // namespace fmpc::experiments
