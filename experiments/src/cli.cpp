#include "fmpc/experiments/cli.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/convex_solvers.hpp"
#include "fmpc/experiments/demo.hpp"
#include "fmpc/experiments/qp_bench.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace fmpc::experiments {
namespace {

using json = nlohmann::json;

/// A number for JSON: NaN and infinities become null (JSON has no such numbers).
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

struct Command {
  std::string name;
  std::string summary;
  std::function<int(const std::vector<std::string>&, std::ostream&, std::ostream&)> run;
};

bool wants_help(const std::vector<std::string>& args) {
  for (const auto& a : args)
    if (a == "--help" || a == "-h") return true;
  return false;
}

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
    for (Eigen::Index i = 0; i < r.x.size(); ++i) x.push_back(number(r.x[i]));
    sol << x.dump() << "\n";
  }

  if (args.has("json")) {
    json j;
    j["problem"] = problem.name.empty() ? problem_name(file) : problem.name;
    j["solver"] = std::string(to_string(*solver));
    j["status"] = std::string(miqp::to_string(r.status));
    j["objective"] = number(objective);
    j["iterations"] = r.info.iterations;
    j["solve_time_s"] = run.wall_time_s;
    j["primal_residual"] = number(r.info.primal_residual);
    j["dual_residual"] = number(r.info.dual_residual);
    j["duality_gap"] = number(r.info.duality_gap);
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

// ---------------------------------------------------------------------------------- bench
const char* kBenchQpUsage =
    "usage: fmpc bench qp --suite DIR [options]\n"
    "Solves every QPS/CBF problem in DIR with our interior point (and the peers asked for),\n"
    "checks each against DIR/reference.csv when present, and prints per-problem rows and a\n"
    "summary: solved when |obj - ref| <= 1e-6 max(1, |ref|) and x violates no constraint by more\n"
    "than 1e-6 (1 + |rhs|); shifted geometric mean of time with shift 10 s, failures charged at\n"
    "the time limit.\n";

Args bench_qp_args() {
  Args a;
  a.option("suite", true, "folder of problem files (required)")
      .option("time-limit", true, "seconds per problem and solver (default 60)")
      .option("peer", true, "peer solver run side by side: ipopt (repeatable as a comma list)")
      .option("solver", true, "our solvers, comma list: ipm (default), active-set")
      .option("tol", true, "solver tolerance (default 1e-8)")
      .option("filter", true, "only problems whose name contains this")
      .option("json", true, "write the report as JSON to this file")
      .option("help", false, "show this help");
  return a;
}

std::vector<ConvexSolver> parse_solver_list(const std::string& list, const std::string& option) {
  std::vector<ConvexSolver> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto s = parse_convex_solver(item);
    if (!s) throw UsageError("--" + option + ": unknown solver '" + item + "'");
    out.push_back(*s);
  }
  return out;
}

int cmd_bench_qp(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args = bench_qp_args();
  if (wants_help(argv)) {
    out << kBenchQpUsage << "options:\n" << args.describe();
    return 0;
  }
  args.parse(argv);
  if (!args.positional().empty())
    throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  if (!args.has("suite")) throw UsageError("--suite DIR is required");
  QpBenchOptions o;
  o.suite_dir = args.get("suite", "");
  o.time_limit_s = args.get_double("time-limit", 60.0);
  if (!(o.time_limit_s > 0.0)) throw UsageError("--time-limit: expected seconds > 0");
  o.tol = args.get_double("tol", 1e-8);
  o.filter = args.get("filter", "");
  o.solvers = parse_solver_list(args.get("solver", "ipm"), "solver");
  if (args.has("peer")) {
    for (ConvexSolver p : parse_solver_list(args.get("peer", ""), "peer")) o.solvers.push_back(p);
  }
  QpBenchReport report;
  try {
    report = run_qp_bench(o, err);
  } catch (const std::exception& e) {
    err << "fmpc bench qp: " << e.what() << "\n";
    return 2;
  }

  out << std::left << std::setw(12) << "problem" << std::setw(12) << "solver" << std::setw(19)
      << "status" << std::right << std::setw(18) << "objective" << std::setw(18) << "reference"
      << std::setw(11) << "time_s" << std::setw(7) << "iters"
      << "  ok\n";
  for (const BenchRow& r : report.rows) {
    out << std::left << std::setw(12) << r.name << std::setw(12) << r.solver << std::setw(19)
        << r.status << std::right << std::setprecision(9) << std::setw(18) << r.objective
        << std::setw(18);
    if (r.has_reference)
      out << r.reference;
    else
      out << "-";
    out << std::setprecision(4) << std::setw(11) << r.time_s << std::setw(7) << r.iterations << "  "
        << (r.success ? "yes" : "no") << "\n";
  }
  out << "\nsummary (time limit " << o.time_limit_s << " s, shifted geometric mean shift 10 s)\n";
  for (const auto& [solver, s] : report.summary)
    out << "  " << std::left << std::setw(12) << solver << std::right << "solved " << s.solved
        << "/" << s.total << " (" << std::setprecision(4) << 100.0 * s.success_rate
        << "%), shifted geomean " << std::setprecision(5) << s.shifted_geomean_s << " s\n";

  if (args.has("json")) {
    json j;
    j["summary"] = json::object();
    for (const auto& [solver, s] : report.summary)
      j["summary"][solver] = {{"solved", s.solved},
                              {"total", s.total},
                              {"success_rate", s.success_rate},
                              {"shifted_geomean_s", s.shifted_geomean_s}};
    j["problems"] = json::array();
    for (const BenchRow& r : report.rows) {
      json row = {{"name", r.name},
                  {"solver", r.solver},
                  {"status", r.status},
                  {"objective", number(r.objective)},
                  {"reference", r.has_reference ? number(r.reference) : json(nullptr)},
                  {"time_s", r.time_s},
                  {"iterations", r.iterations},
                  {"violation", number(r.violation)},
                  {"success", r.success}};
      if (!r.error.empty()) row["error"] = r.error;
      j["problems"].push_back(row);
    }
    j["settings"] = {{"suite", o.suite_dir}, {"time_limit_s", o.time_limit_s}, {"tol", o.tol}};
    std::ofstream f(args.get("json", ""));
    if (!f) {
      err << "fmpc bench qp: cannot write " << args.get("json", "") << "\n";
      return 2;
    }
    f << j.dump(2) << "\n";
  }
  return 0;
}

const char* kBenchUsage =
    "usage: fmpc bench KIND [options]\n"
    "kinds:\n"
    "  qp      a folder of QP/SOCP files (Maros-Meszaros) against peers\n"
    "Each kind has --help. The real-time QP benchmark is the Google Benchmark program\n"
    "build/bin/bench_realtime_qp.\n";

int cmd_bench(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  if (argv.empty() || argv[0] == "--help" || argv[0] == "-h") {
    out << kBenchUsage;
    return argv.empty() ? 2 : 0;
  }
  const std::vector<std::string> rest(argv.begin() + 1, argv.end());
  if (argv[0] == "qp") return cmd_bench_qp(rest, out, err);
  throw UsageError("unknown benchmark '" + argv[0] + "'");
}

// ---------------------------------------------------------------------------------- demo
const char* kDemoUsage =
    "usage: fmpc demo [--help]\n"
    "Solves a few embedded problems (an ICP-feedback-sized QP, a footstep reachability SOCP,\n"
    "an infeasible QP) with the interior point, the active set and Ipopt, and prints a\n"
    "comparison table.\n";

int cmd_demo(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  if (wants_help(argv)) {
    out << kDemoUsage;
    return 0;
  }
  if (!argv.empty()) throw UsageError("unexpected argument '" + argv[0] + "'");
  (void)err;
  return run_solver_demo(out);
}

const std::vector<Command>& commands() {
  static const std::vector<Command> cmds = {
      {"demo", "solve embedded example problems with every solver", cmd_demo},
      {"solve", "solve a QPS/MPS or CBF file", cmd_solve},
      {"bench", "benchmarks (qp)", cmd_bench},
  };
  return cmds;
}

void print_usage(std::ostream& out) {
  out << "usage: fmpc COMMAND [options]   (fmpc COMMAND --help for each)\n\ncommands:\n";
  for (const Command& c : commands())
    out << "  " << std::left << std::setw(10) << c.name << c.summary << "\n";
}

}  // namespace

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty()) {
    print_usage(err);
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_usage(out);
    return 0;
  }
  for (const Command& c : commands()) {
    if (c.name != args[0]) continue;
    try {
      return c.run(std::vector<std::string>(args.begin() + 1, args.end()), out, err);
    } catch (const UsageError& e) {
      err << "fmpc " << c.name << ": " << e.what() << " (see fmpc " << c.name << " --help)\n";
      return 2;
    } catch (const std::exception& e) {
      err << "fmpc " << c.name << ": internal error: " << e.what() << "\n";
      return 1;
    }
  }
  err << "fmpc: unknown command '" << args[0] << "'\n";
  print_usage(err);
  return 2;
}

}  // namespace fmpc::experiments
