#pragma once
/// @file mip_bench.hpp
/// `fmpc bench miqp`: a folder of mixed-integer CBF files (CBLIB, or `fmpc gen footstep-miqcp`)
/// solved by our branch-and-bound and by Bonmin, each checked against DIR/reference.csv.

#include <iosfwd>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fmpc/experiments/qp_bench.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"

namespace fmpc::experiments {

enum class MipSolver { bnb, bonmin };

constexpr std::string_view to_string(MipSolver s) {
  switch (s) {
    case MipSolver::bnb:
      return "bnb";
    case MipSolver::bonmin:
      return "bonmin";
  }
  return "unknown";
}

/// Parses "bnb" or "bonmin"; nullopt otherwise.
std::optional<MipSolver> parse_mip_solver(std::string_view name);

/// One row of a CBLIB-style reference.csv (columns found by header name; the first column is the
/// instance name). Missing cells leave the defaults.
struct MipReference {
  std::string name;
  int variables = -1;
  int integers = -1;
  int constraints = -1;
  std::optional<double> reference_objective;
  std::optional<double> certified_objective;  ///< cblib_certified_objective
  bool trusted = false;
  double match_tolerance = 1e-5;  ///< relative: |obj − ref| ≤ tol · max(1, |ref|)
  /// The certified objective where present, else the reference one.
  std::optional<double> objective() const {
    return certified_objective ? certified_objective : reference_objective;
  }
};

/// Reads a CBLIB-style reference.csv. Throws std::runtime_error naming file and line when the
/// header has no instance column or a number cell is malformed.
std::map<std::string, MipReference> read_mip_reference_csv(const std::string& path);

/// One solve of one instance (BenchRow plus the mixed-integer fields).
struct MipBenchRow : BenchRow {
  long nodes = 0;
  double gap = 0.0;
  double best_bound = 0.0;
  double match_tolerance = 1e-5;
};

using MipBenchSummary = BenchSummary;

struct MipBenchOptions {
  std::string suite_dir;
  int max_vars = -1;  ///< only instances with at most this many variables (−1: all)
  bool trusted_only = false;
  double time_limit_s = 60.0;
  std::vector<MipSolver> solvers{MipSolver::bnb};
  std::string filter;    ///< only instances whose name contains this
  bool bnb_hull = true;  ///< BnbSettings::hull_disjunctions for our solver
};

struct MipBenchReport {
  std::vector<MipBenchRow> rows;
  std::vector<std::pair<std::string, MipBenchSummary>> summary;  ///< in solver order
};

/// Solves one problem with one solver (time limit, gaps 1e-6 relative) and applies the bench's
/// rule: success when the status is optimal, x is integral (1e-5) and violates no constraint by
/// more than 1e-6 (scaled), and its objective (evaluated here) is within match_tolerance ·
/// max(1, |reference|) of the reference (without a reference, proven optimality suffices).
/// `bnb_hull` is BnbSettings::hull_disjunctions (ignored for Bonmin).
MipBenchRow run_mip_solver(const miqp::Problem& problem, MipSolver solver, double time_limit_s,
                           const std::optional<double>& reference, double match_tolerance,
                           bool bnb_hull = true);

/// Summary per solver: shifted geometric mean with shift 1 s, failures charged at the limit.
MipBenchSummary summarize_mip(const std::vector<MipBenchRow>& rows, const std::string& solver,
                              double time_limit_s);

/// Runs the suite; progress lines go to `log`.
MipBenchReport run_mip_bench(const MipBenchOptions& options, std::ostream& log);

/// The JSON of `fmpc bench miqp --json` (the shape of `fmpc bench qp`: summary per solver,
/// problems rows, plus nodes, gap and best_bound in each row).
nlohmann::json mip_report_json(const MipBenchReport& report, const MipBenchOptions& options);

}  // namespace fmpc::experiments
