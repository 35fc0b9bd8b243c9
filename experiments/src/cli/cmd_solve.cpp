/// @file cmd_solve.cpp
/// `fmpc solve FILE`.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <ostream>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/convex_solvers.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/experiments/mip_bench.hpp"
#include "fmpc/experiments/qp_bench.hpp"
#include "fmpc/miqp/bonmin_adapter.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace fmpc::experiments {
namespace {

using json = nlohmann::json;

// While alive, the process's standard output goes to its standard error: Bonmin's libraries
// (Cbc, Clp, the Osi interface) print messages such as "Very small infeasibility" with printf
// whatever their log levels, which would otherwise land in front of `--json`'s object. When a
// descriptor cannot be duplicated nothing is redirected.
class StdoutToStderr {
 public:
  StdoutToStderr() {
    std::cout.flush();
    std::fflush(stdout);
    saved_ = ::dup(STDOUT_FILENO);
    if (saved_ >= 0 && ::dup2(STDERR_FILENO, STDOUT_FILENO) < 0) {
      ::close(saved_);
      saved_ = -1;
    }
  }
  ~StdoutToStderr() {
    if (saved_ < 0) return;
    std::cout.flush();
    std::fflush(stdout);
    ::dup2(saved_, STDOUT_FILENO);
    ::close(saved_);
  }
  StdoutToStderr(const StdoutToStderr&) = delete;
  StdoutToStderr& operator=(const StdoutToStderr&) = delete;

 private:
  int saved_ = -1;
};

// ---------------------------------------------------------------------------------- solve
Args solve_args() {
  Args a;
  a.option("solver", true,
           "ipm (default), active-set or ipopt; bnb (default with integers) or bonmin")
      .option("tol", true, "relative and absolute tolerance (default 1e-8)")
      .option("time-limit", true, "wall-clock limit in seconds (default: none)")
      .option("json", false, "print one JSON object instead of text")
      .option("solution", true,
              "write the primal solution x (the incumbent with integers) as a JSON array")
      .option("relax", false, "solve the continuous relaxation of a problem with integers")
      .option("verbose", false, "print the solver's iteration log")
      .option("no-hull", false,
              "bnb: keep big-M piecewise-linear disjunctions as they are (no hull reformulation)")
      .option("help", false, "show this help");
  return a;
}

const char* kSolveUsage =
    "usage: fmpc solve FILE [options]\n"
    "Reads a QPS/MPS or CBF file (optionally .gz) and solves it. A problem with integer\n"
    "variables is solved by our branch-and-bound (--solver bnb, the default) or Bonmin (--solver\n"
    "bonmin); --json then adds nodes, gap and best_bound. --relax solves the continuous\n"
    "relaxation with a convex solver instead.\n"
    "Exit code 0 when the solver ran (whatever its status), 2 for unreadable or invalid input.\n";

/// Writes x as a JSON array; false when the file cannot be written.
bool write_solution(const std::string& path, const Eigen::VectorXd& x) {
  std::ofstream sol(path);
  if (!sol) return false;
  json arr = json::array();
  for (Eigen::Index i = 0; i < x.size(); ++i) arr.push_back(json_number(x[i]));
  sol << arr.dump() << "\n";
  return static_cast<bool>(sol);
}

int solve_mip(const miqp::Problem& problem, const std::string& file, MipSolver solver,
              const ConvexSolveOptions& opts, const Args& args, std::ostream& out,
              std::ostream& err) {
  miqp::BnbResult r;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    if (solver == MipSolver::bnb) {
      miqp::BnbSettings s;
      s.time_limit_s = opts.time_limit_s;
      s.verbose = opts.verbose;
      s.hull_disjunctions = !args.has("no-hull");
      r = miqp::solve_bnb(problem, s);
    } else {
      miqp::BonminSettings s;
      s.time_limit_s = opts.time_limit_s;
      s.verbose = opts.verbose;
      const StdoutToStderr quiet;
      r = miqp::solve_bonmin(problem, s);
    }
  } catch (const std::invalid_argument& e) {
    err << "fmpc solve: " << to_string(solver) << " refused the problem: " << e.what() << "\n";
    return 2;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool have_x = r.x.size() == problem.num_vars();
  const double objective = have_x ? problem.objective(r.x) : NAN;
  if (args.has("solution") && !write_solution(args.get("solution", ""), r.x)) {
    err << "fmpc solve: cannot write " << args.get("solution", "") << "\n";
    return 2;
  }
  const std::string name = problem.name.empty() ? problem_name(file) : problem.name;
  if (args.has("json")) {
    json j;
    j["problem"] = name;
    j["solver"] = std::string(to_string(solver));
    j["status"] = std::string(miqp::to_string(r.status));
    j["objective"] = json_number(objective);
    j["best_bound"] = json_number(r.best_bound);
    j["gap"] = json_number(r.gap);
    j["nodes"] = r.nodes;
    j["relaxations"] = r.relaxations;
    j["solve_time_s"] = wall;
    j["violation"] = have_x ? json_number(problem.constraint_violation(r.x).scaled) : json(nullptr);
    j["num_vars"] = problem.num_vars();
    j["num_rows"] = problem.num_rows();
    j["num_integers"] = static_cast<int>(problem.integer_vars.size());
    if (solver == MipSolver::bnb) {
      const miqp::PresolveReport& pr = r.presolve;
      j["presolve"] = {{"bounds_tightened", pr.bounds_tightened},
                       {"coefficients_tightened", pr.coefficients_tightened},
                       {"sos1_groups_detected", pr.sos1_groups_detected},
                       {"epigraphs_removed", pr.epigraphs_removed},
                       {"singleton_rows_removed", pr.singleton_rows_removed},
                       {"families_merged", pr.families_merged},
                       {"disjunctions_hulled", pr.disjunctions_hulled}};
    }
    out << j.dump() << "\n";
  } else {
    out << "problem     " << name << " (" << problem.num_vars() << " variables, "
        << problem.integer_vars.size() << " integer, " << problem.num_rows() << " rows)\n"
        << "solver      " << to_string(solver) << "\n"
        << "status      " << miqp::to_string(r.status) << "\n"
        << std::setprecision(12) << "objective   " << objective << "\n"
        << "best bound  " << r.best_bound << "\n"
        << std::setprecision(4) << "gap         " << r.gap << "\n"
        << "nodes       " << r.nodes << "\n"
        << "time        " << wall << " s\n";
  }
  return 0;
}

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
  const std::string solver_name = args.get("solver", "");
  const auto mip_solver = parse_mip_solver(solver_name);
  const auto solver = parse_convex_solver(solver_name.empty() ? "ipm" : solver_name);
  if (!solver && !mip_solver)
    throw UsageError("--solver: expected ipm, active-set, ipopt, bnb or bonmin, got '" +
                     solver_name + "'");
  if (mip_solver && args.has("relax"))
    throw UsageError("--relax: expected a convex solver (ipm, active-set, ipopt), got --solver " +
                     solver_name);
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
  const bool has_integers = !problem.integer_vars.empty();
  if (mip_solver || (has_integers && !args.has("relax") && solver_name.empty()))
    return solve_mip(problem, file, mip_solver.value_or(MipSolver::bnb), opts, args, out, err);
  if (has_integers && !args.has("relax")) {
    err << "fmpc solve: " << file << " has " << problem.integer_vars.size()
        << " integer variables: use --solver bnb or bonmin, or pass --relax to solve the"
           " continuous relaxation with "
        << solver_name << "\n";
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
  // An infeasibility certificate is a direction, not a point: report the objective as +inf
  // (primal infeasible) or -inf (unbounded), printed as null in JSON.
  double objective = r.x.size() == problem.num_vars() ? problem.objective(r.x) : NAN;
  if (r.status == miqp::Status::primal_infeasible) objective = INFINITY;
  if (r.status == miqp::Status::dual_infeasible) objective = -INFINITY;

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
