/// @file cmd_bench.cpp
/// `fmpc bench KIND`.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "bench/bench_util.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/convex_solvers.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/experiments/mip_bench.hpp"
#include "fmpc/experiments/qp_bench.hpp"

namespace fmpc::experiments {
namespace {

using json = nlohmann::json;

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

/// Shared front of the suite benchmarks: prints the usage for --help (returns false), else
/// parses and requires --suite with no positional arguments.
bool parse_suite_args(Args& args, const std::vector<std::string>& argv, const char* usage,
                      std::ostream& out) {
  if (!bench::parse_bench_options(args, argv, usage, out)) return false;
  if (!args.has("suite")) throw UsageError("--suite DIR is required");
  return true;
}

// The table of a suite benchmark: problem, solver and status (left-aligned at these widths),
// objective, reference, time, the solver's own counts (`counts`: header and width each), ok.
struct SuiteTable {
  int problem_width = 12, solver_width = 12, status_width = 19;
  std::vector<std::pair<const char*, int>> counts;
};

// A row's count as the table prints it (precision 4).
template <class T>
std::string count_cell(T value) {
  std::ostringstream s;
  s << std::setprecision(4) << value;
  return s.str();
}

// Prints the header and a line per row; `counts_of(row)` gives the row's cells of t.counts.
template <class Row, class Counts>
void print_suite_table(std::ostream& out, const SuiteTable& t, const std::vector<Row>& rows,
                       Counts counts_of) {
  out << std::left << std::setw(t.problem_width) << "problem" << std::setw(t.solver_width)
      << "solver" << std::setw(t.status_width) << "status" << std::right << std::setw(18)
      << "objective" << std::setw(18) << "reference" << std::setw(11) << "time_s";
  for (const auto& [header, width] : t.counts) out << std::setw(width) << header;
  out << "  ok\n";
  for (const Row& r : rows) {
    out << std::left << std::setw(t.problem_width) << r.name << std::setw(t.solver_width)
        << r.solver << std::setw(t.status_width) << r.status << std::right << std::setprecision(9)
        << std::setw(18) << r.objective << std::setw(18);
    if (r.has_reference)
      out << r.reference;
    else
      out << "-";
    out << std::setprecision(4) << std::setw(11) << r.time_s;
    const std::vector<std::string> cells = counts_of(r);
    for (std::size_t c = 0; c < t.counts.size(); ++c)
      out << std::setw(t.counts[c].second) << cells[c];
    out << "  " << (r.success ? "yes" : "no") << "\n";
  }
}

// The summary lines, one per solver (its name left-aligned at `solver_width`).
void print_suite_summary(std::ostream& out,
                         const std::vector<std::pair<std::string, BenchSummary>>& summary,
                         int solver_width) {
  for (const auto& [solver, s] : summary)
    out << "  " << std::left << std::setw(solver_width) << solver << std::right << "solved "
        << s.solved << "/" << s.total << " (" << std::setprecision(4) << 100.0 * s.success_rate
        << "%), shifted geomean " << std::setprecision(5) << s.shifted_geomean_s << " s, median "
        << s.median_time_s << " s\n";
}

int cmd_bench_qp(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args = bench_qp_args();
  if (!parse_suite_args(args, argv, kBenchQpUsage, out)) return 0;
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

  SuiteTable table;
  table.counts = {{"iters", 7}};
  print_suite_table(out, table, report.rows, [](const BenchRow& r) {
    return std::vector<std::string>{count_cell(r.iterations)};
  });
  out << "\nsummary (time limit " << o.time_limit_s << " s, shifted geometric mean shift 10 s)\n";
  print_suite_summary(out, report.summary, table.solver_width);

  if (args.has("json") && !bench::write_json_file(args.get("json", ""), qp_report_json(report, o),
                                                  2, "fmpc bench qp", err))
    return 2;
  return 0;
}

// ---------------------------------------------------------------------------------- miqp
const char* kBenchMiqpUsage =
    "usage: fmpc bench miqp --suite DIR [options]\n"
    "Solves every mixed-integer CBF file in DIR with our branch-and-bound (and Bonmin with\n"
    "--peer bonmin), each checked against DIR/reference.csv (CBLIB columns; the certified\n"
    "objective where present, else the reference one): solved when proven optimal (1e-6\n"
    "relative gap), x integral and feasible (1e-6 scaled) and |obj - ref| <= match_tolerance\n"
    "max(1, |ref|). Shifted geometric mean of time with shift 1 s, failures charged at the\n"
    "time limit.\n";

int cmd_bench_miqp(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args;
  args.option("suite", true, "folder of CBF files with reference.csv (required)")
      .option("max-vars", true, "only instances with at most this many variables")
      .option("trusted", false, "only rows marked trusted in reference.csv")
      .option("time-limit", true, "seconds per instance and solver (default 60)")
      .option("peer", true, "peer solver run side by side: bonmin")
      .option("filter", true, "only instances whose name contains this")
      .option("no-hull", false,
              "bnb: keep big-M piecewise-linear disjunctions as they are (no hull reformulation)")
      .option("json", true, "write the report as JSON to this file")
      .option("help", false, "show this help");
  if (!parse_suite_args(args, argv, kBenchMiqpUsage, out)) return 0;
  MipBenchOptions o;
  o.suite_dir = args.get("suite", "");
  o.max_vars = args.get_int("max-vars", -1);
  if (args.has("max-vars") && o.max_vars < 1) throw UsageError("--max-vars: expected N >= 1");
  o.trusted_only = args.has("trusted");
  o.time_limit_s = args.get_double("time-limit", 60.0);
  if (!(o.time_limit_s > 0.0)) throw UsageError("--time-limit: expected seconds > 0");
  o.filter = args.get("filter", "");
  o.bnb_hull = !args.has("no-hull");
  if (args.has("peer")) {
    std::stringstream ss(args.get("peer", ""));
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto s = parse_mip_solver(item);
      if (!s || *s == MipSolver::bnb)
        throw UsageError("--peer: expected bonmin, got '" + item + "'");
      o.solvers.push_back(*s);
    }
  }
  MipBenchReport report;
  try {
    report = run_mip_bench(o, err);
  } catch (const std::exception& e) {
    err << "fmpc bench miqp: " << e.what() << "\n";
    return 2;
  }
  SuiteTable table;
  table.problem_width = 34;
  table.solver_width = 8;
  table.status_width = 26;
  table.counts = {{"nodes", 9}, {"gap", 10}};
  print_suite_table(out, table, report.rows, [](const MipBenchRow& r) {
    return std::vector<std::string>{count_cell(r.nodes), count_cell(r.gap)};
  });
  out << "\nsummary (time limit " << o.time_limit_s
      << " s, shifted geometric mean shift 1 s, failures at the limit)\n";
  print_suite_summary(out, report.summary, table.solver_width);
  if (args.has("json") && !bench::write_json_file(args.get("json", ""), mip_report_json(report, o),
                                                  2, "fmpc bench miqp", err))
    return 2;
  return 0;
}

const char* kBenchUsage =
    "usage: fmpc bench KIND [options]\n"
    "kinds:\n"
    "  qp      a folder of QP/SOCP files (Maros-Meszaros) against peers\n"
    "  miqp    a folder of mixed-integer CBF files (CBLIB, footstep-miqcp) against Bonmin\n"
    "  mpc     footstep MPC solve times over a closed-loop push-recovery walk\n"
    "  icp     ICP feedback QP and control-tick times per variant\n"
    "  dynamics  rigid-body algorithms against MuJoCo and DART\n"
    "  wbc     whole-body controller QP, control tick and real-time factor of a walk\n"
    "Each kind has --help. The real-time QP benchmark is the Google Benchmark program\n"
    "build/bin/bench_realtime_qp.\n";

}  // namespace

int cmd_bench(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  if (argv.empty() || argv[0] == "--help" || argv[0] == "-h") {
    out << kBenchUsage;
    return argv.empty() ? 2 : 0;
  }
  const std::vector<std::string> rest(argv.begin() + 1, argv.end());
  if (argv[0] == "qp") return cmd_bench_qp(rest, out, err);
  if (argv[0] == "miqp") return cmd_bench_miqp(rest, out, err);
  if (argv[0] == "mpc") return fmpc::experiments::cmd_bench_mpc(rest, out, err);
  if (argv[0] == "icp") return fmpc::experiments::cmd_bench_icp(rest, out, err);
  if (argv[0] == "dynamics") return fmpc::experiments::cmd_bench_dynamics(rest, out, err);
  if (argv[0] == "wbc") return fmpc::experiments::cmd_bench_wbc(rest, out, err);
  throw UsageError("unknown benchmark '" + argv[0] + "'");
}

}  // namespace fmpc::experiments
