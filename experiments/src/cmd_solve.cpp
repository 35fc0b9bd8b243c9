/// @file cmd_solve.cpp
/// `fmpc solve FILE`.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/convex_solvers.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/experiments/qp_bench.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace fmpc::experiments {
namespace {

using json = nlohmann::json;

// ---------------------------------------------------------------------------------- solve
Args solve_args() {
  Args a;
  a.option("solver", true, "ipm (default), active-set or ipopt")
      .option("tol", true, "relative and absolute tolerance (default 1e-8)")
      .option("time-limit", true, "wall-clock limit in seconds (default: none)")
      .option("json", false, "print one JSON object instead of text")
      .option("solution", true, "write the primal solution x as a JSON array to this file")
      .option("relax", false, "solve the continuous relaxation of a problem with integers")
      .option("verbose", false, "print the solver's iteration log")
      .option("help", false, "show this help");
  return a;
}

const char* kSolveUsage =
    "usage: fmpc solve FILE [options]\n"
    "Reads a QPS/MPS or CBF file (optionally .gz) and solves it.\n"
    "Exit code 0 when the solver ran (whatever its status), 2 for unreadable or invalid input.\n";

}  // namespace

int cmd_solve(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args = solve_args();
  if (wants_help(argv)) {
    out << kSolveUsage << "options:\n" << args.describe();
    return 0;
  }
  args.parse(argv);
  if (args.positional().size() != 1)
    throw UsageError("expected exactly one FILE, got " + std::to_string(args.positional().size()));
  const std::string file = args.positional()[0];
  const auto solver = parse_convex_solver(args.get("solver", "ipm"));
  if (!solver)
    throw UsageError("--solver: expected ipm, active-set or ipopt, got '" + args.get("solver", "") +
                     "'");
  ConvexSolveOptions opts;
  opts.tol = args.get_double("tol", 1e-8);
  if (!(opts.tol > 0.0))
    throw UsageError("--tol: expected a positive number, got " + args.get("tol", ""));
  opts.time_limit_s = args.get_double("time-limit", 0.0);
  if (opts.time_limit_s < 0.0) throw UsageError("--time-limit: expected seconds >= 0");
  opts.verbose = args.has("verbose");

  miqp::Problem problem;
  try {
    problem = miqp::read_problem(file);
    problem.validate();
  } catch (const std::exception& e) {
    err << "fmpc solve: " << e.what() << "\n";
    return 2;
  }
  if (!problem.integer_vars.empty() && !args.has("relax")) {
    err << "fmpc solve: " << file << " has " << problem.integer_vars.size()
        << " integer variables; the branch-and-bound solver is not available yet: pass --relax"
           " to solve the continuous relaxation\n";
    return 2;
  }

  ConvexRun run;
  try {
    run = solve_convex(problem, *solver, opts);
  } catch (const std::invalid_argument& e) {
    err << "fmpc solve: " << to_string(*solver) << " refused the problem: " << e.what() << "\n";
    return 2;
  }
  const miqp::Result& r = run.result;
  const double objective = r.x.size() == problem.num_vars() ? problem.objective(r.x) : NAN;

  if (args.has("solution")) {
    std::ofstream sol(args.get("solution", ""));
    if (!sol) {
      err << "fmpc solve: cannot write " << args.get("solution", "") << "\n";
      return 2;
    }
    json x = json::array();
    for (Eigen::Index i = 0; i < r.x.size(); ++i) x.push_back(json_number(r.x[i]));
    sol << x.dump() << "\n";
  }

  if (args.has("json")) {
    json j;
    j["problem"] = problem.name.empty() ? problem_name(file) : problem.name;
    j["solver"] = std::string(to_string(*solver));
    j["status"] = std::string(miqp::to_string(r.status));
    j["objective"] = json_number(objective);
    j["iterations"] = r.info.iterations;
    j["solve_time_s"] = run.wall_time_s;
    j["primal_residual"] = json_number(r.info.primal_residual);
    j["dual_residual"] = json_number(r.info.dual_residual);
    j["duality_gap"] = json_number(r.info.duality_gap);
    j["num_vars"] = problem.num_vars();
    j["num_rows"] = problem.num_rows();
    out << j.dump() << "\n";
  } else {
    out << "problem     " << (problem.name.empty() ? problem_name(file) : problem.name) << " ("
        << problem.num_vars() << " variables, " << problem.num_rows() << " rows)\n"
        << "solver      " << to_string(*solver) << "\n"
        << "status      " << miqp::to_string(r.status) << "\n"
        << std::setprecision(12) << "objective   " << objective << "\n"
        << "iterations  " << r.info.iterations << "\n"
        << std::setprecision(4) << "residuals   primal " << r.info.primal_residual << ", dual "
        << r.info.dual_residual << ", gap " << r.info.duality_gap << "\n"
        << "time        " << run.wall_time_s << " s\n";
  }
  return 0;
}

}  // namespace fmpc::experiments
