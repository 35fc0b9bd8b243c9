#pragma once
/// @file qp_bench.hpp
/// `fmpc bench qp`: a suite of QP/SOCP files solved by our solvers and peers under one rule.

#include <algorithm>
#include <cmath>
#include <iosfwd>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fmpc/experiments/convex_solvers.hpp"

namespace fmpc::experiments {

/// Reads "problem,optimal_objective" rows (a header line first). Throws std::runtime_error
/// naming the file and line on a malformed row.
std::map<std::string, double> read_reference_csv(const std::string& path);

/// Problem files of a suite folder (.qps, .mps, .sif, .cbf, each optionally .gz), sorted.
std::vector<std::string> list_suite_files(const std::string& dir);

/// Name of a problem file: its file name without folders, ".gz" and the extension.
std::string problem_name(const std::string& path);

/// Reads the problem file `path` into `problem` and validates it; returns the reader's or the
/// validation's message, empty when the problem is usable (a suite row reports a message as
/// its `read_error`).
std::string read_suite_problem(const std::string& path, miqp::Problem& problem);

/// exp(mean(log(t_i + shift))) - shift.
double shifted_geomean(const std::vector<double>& times, double shift);

/// The bench's acceptance rule, the same for every solver: the objective evaluated here at the
/// returned x is within 1e-6·max(1, |reference|) of the reference (when there is one), and x
/// violates no constraint or bound by more than 1e-6·(1 + |right-hand side|).
struct Acceptance {
  double objective = 0.0;
  double violation = 0.0;  ///< scaled violation, see miqp::Problem::constraint_violation
  bool objective_ok = false;
  bool feasible = false;
  bool success = false;
};
Acceptance accept(const miqp::Problem& problem, const miqp::Result& result,
                  const double* reference);

struct BenchRow {
  std::string name;
  std::string solver;
  std::string status;
  double objective = 0.0;
  bool has_reference = false;
  double reference = 0.0;
  double time_s = 0.0;  ///< wall time of setup + solve; failures are charged at the limit
  int iterations = 0;
  double violation = 0.0;
  bool success = false;
  std::string error;  ///< the solver refused the problem (e.g. active set on a singular P)
};

struct BenchSummary {
  int solved = 0;
  int total = 0;
  double success_rate = 0.0;
  double shifted_geomean_s = 0.0;
  double median_time_s = 0.0;  ///< over all rows, failures charged at the limit
};

struct QpBenchOptions {
  std::string suite_dir;
  std::vector<ConvexSolver> solvers{ConvexSolver::ipm};
  double time_limit_s = 60.0;
  double tol = 1e-8;
  std::string filter;  ///< only problems whose name contains this (empty: all)
};

struct QpBenchReport {
  std::vector<BenchRow> rows;
  std::vector<std::pair<std::string, BenchSummary>> summary;  ///< in solver order
};

/// Runs the suite; progress lines go to `log`. Files that cannot be read give a row with the
/// error for every solver and count as failures.
QpBenchReport run_qp_bench(const QpBenchOptions& options, std::ostream& log);

/// Summary of the rows whose solver is `solver`: failures charged at the time limit, shifted
/// geometric mean with the given shift, median of the charged times. Shared by every bench.
template <class Row>
BenchSummary summarize_rows(const std::vector<Row>& rows, const std::string& solver,
                            double time_limit_s, double shift_s);

/// Summary per solver (shift 10 s, failures charged at the time limit).
BenchSummary summarize(const std::vector<BenchRow>& rows, const std::string& solver,
                       double time_limit_s);

/// JSON of a summary and of a row, the shapes `--json` writes for every bench.
nlohmann::json summary_json(const BenchSummary& s);
nlohmann::json row_json(const BenchRow& r);

/// The JSON of `fmpc bench qp --json`.
nlohmann::json qp_report_json(const QpBenchReport& report, const QpBenchOptions& options);

template <class Row>
BenchSummary summarize_rows(const std::vector<Row>& rows, const std::string& solver,
                            double time_limit_s, double shift_s) {
  BenchSummary s;
  std::vector<double> times;
  for (const BenchRow& r : rows) {
    if (r.solver != solver) continue;
    ++s.total;
    if (r.success) ++s.solved;
    times.push_back(r.success ? std::min(r.time_s, time_limit_s) : time_limit_s);
  }
  s.success_rate = s.total > 0 ? static_cast<double>(s.solved) / s.total : 0.0;
  s.shifted_geomean_s = shifted_geomean(times, shift_s);
  if (!times.empty()) {
    std::sort(times.begin(), times.end());
    const std::size_t k = times.size();
    s.median_time_s = k % 2 ? times[k / 2] : 0.5 * (times[k / 2 - 1] + times[k / 2]);
  }
  return s;
}

}  // namespace fmpc::experiments
