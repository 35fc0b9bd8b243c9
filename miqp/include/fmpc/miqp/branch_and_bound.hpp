#pragma once
/// @file branch_and_bound.hpp
/// Branch-and-bound for mixed-integer QPs / SOCPs over the interior point (docs/miqp_bnb.md).
///
/// The problem is the convex core's Problem (problem.hpp) with integer_vars (and optional SOS1
/// groups). One Ipm workspace is set up once; every node only changes variable bounds. The
/// search is best-bound with depth-first dives, branching on the most fractional variable, on
/// pseudocosts (initialized by strong branching until reliable) or on SOS1 groups.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/problem.hpp"
#include "fmpc/miqp/status.hpp"

namespace fmpc::miqp {

enum class Branching {
  most_fractional,  ///< the integer variable farthest from an integer
  pseudocost,       ///< product score of up/down pseudocosts, strong branching until reliable
};
constexpr std::string_view to_string(Branching b) {
  switch (b) {
    case Branching::most_fractional:
      return "most_fractional";
    case Branching::pseudocost:
      return "pseudocost";
  }
  return "unknown";
}

struct BnbSettings {
  /// (upper - lower) / max(gap_floor, |upper - r|) at which to stop (r dropped from the
  /// denominator unless gap_includes_constant).
  double rel_gap = 1e-6;
  double abs_gap = 1e-9;  ///< upper - lower at which to stop
  /// Floor of the relative gap's denominator. 1 (the toolkit's convention, ARCHITECTURE.md)
  /// makes rel_gap absolute for objectives below 1; 0 makes it purely relative (abs_gap is
  /// then the only absolute floor), for problems whose objective is accurate relative to
  /// itself however small (the MPC's residual form, docs/mpc.md).
  double gap_floor = 1.0;
  /// Measure the relative gap against |upper| instead of |upper - r|: for an objective whose
  /// constant r is a genuine part of the cost (the MPC's residual form: r = ½ρ², the part no
  /// step can remove, often most of the optimum) rather than a large term that cancels.
  bool gap_includes_constant = false;
  double integrality_tol = 1e-6;
  long node_limit = 1000000;
  double time_limit_s = 0.0;  ///< 0: none
  Branching branching = Branching::pseudocost;
  bool sos1_branching = true;  ///< branch on SOS1 groups (given or detected) first
  bool detect_sos1 = true;     ///< rows Σ y_i = 1 over binaries become SOS1 groups
  /// Choose among SOS1 groups by pseudocosts of their two children (reliability branching as
  /// for variables, the strong-branching solves kept for the chosen group's children) instead
  /// of by the relaxation mass outside the largest member (docs/miqp_bnb.md, "SOS1 group
  /// pseudocosts").
  bool sos1_pseudocost = true;
  int sos1_reliability = 1;  ///< strong-branching samples before a group pseudocost is trusted
  /// With group pseudocosts: an integer (other than a member of a hulled disjunction's group)
  /// is branched on instead of the chosen group when its pseudocost score is larger (else
  /// groups always come first).
  bool sos1_compete = true;
  int reliability = 4;  ///< strong-branching samples before a pseudocost is trusted
  int strong_branching_candidates = 8;
  int dive_depth = 8;    ///< depth-first steps after each best-bound pick
  bool presolve = true;  ///< bound propagation and big-M tightening
  /// A continuous epigraph variable shared by switched cones (at most one on at a time) is
  /// split into one copy per cone (docs/miqp_bnb.md, "Reductions"); needs presolve.
  bool disaggregate = true;
  /// Big-M piecewise-linear disjunctions (recognized SOS1 families selecting pieces of one
  /// variable) replaced by their convex-hull formulation (docs/miqp_bnb.md, "Reductions").
  bool hull_disjunctions = true;
  bool rounding_heuristic = true;
  /// A node's interior-point solve stops once a dual-feasible iterate's objective proves the
  /// node prunable by the incumbent (IpmSettings::dual_cutoff).
  bool early_termination = true;
  /// Fill PresolveReport::log with one line per change. false: the counts only, no strings
  /// built (a setup repeated every control tick then allocates nothing for its report).
  bool presolve_log = true;
  bool verbose = false;
  /// Relaxation settings. Defaults for the search: tolerances 1e-8 (node bounds are the
  /// smaller of the primal and dual objectives, accurate far below the 1e-6 gap) and no
  /// iterative refinement (measured: 26% fewer instructions on footstep relaxations, same nodes).
  IpmSettings ipm;
  BnbSettings() {
    ipm.eps_abs = 1e-8;
    ipm.eps_rel = 1e-8;
    ipm.max_refinement_steps = 0;
  }
};

/// What presolve changed, for the report.
struct PresolveReport {
  int bounds_tightened = 0;        ///< variable bounds changed by propagation
  int coefficients_tightened = 0;  ///< big-M coefficients of binaries reduced
  int sos1_groups_detected = 0;
  int epigraphs_removed = 0;        ///< epigraph cones turned back into a quadratic objective
  int singleton_rows_removed = 0;   ///< one-variable (or empty) rows turned into bounds
  int families_merged = 0;          ///< linked SOS1 families (S and C of one yaw) merged
  int disjunctions_hulled = 0;      ///< big-M piecewise-linear disjunctions given their hull
  int epigraphs_disaggregated = 0;  ///< shared epigraph variables split over switched cones
  int perspectives = 0;             ///< switched cones given their perspective (constants times y)
  bool infeasible = false;          ///< propagation proved the problem infeasible
  std::vector<std::string> log;     ///< one line per change (capped)
};

struct BnbResult {
  MipStatus status = MipStatus::numerical_error;
  Eigen::VectorXd x;        ///< incumbent (empty when none)
  double objective = 0.0;   ///< incumbent objective (incl. r), +inf when none
  double best_bound = 0.0;  ///< proven lower bound
  double gap = 0.0;         ///< relative gap as in rel_gap
  long nodes = 0;           ///< nodes processed
  long relaxations = 0;     ///< interior-point solves (incl. strong branching, heuristics)
  double solve_time_s = 0.0;
  int incumbent_updates = 0;
  long propagation_prunes = 0;  ///< nodes found infeasible by bound propagation (no solve)
  long early_terminations = 0;  ///< node solves stopped early by their dual bound (cutoff)
  /// Leaves (every integer fixed) whose relaxation failed and that were solved directly with
  /// the integers substituted out (optimum or infeasibility), instead of ending unresolved.
  long leaves_solved_directly = 0;
  PresolveReport presolve;
};

/// Branch-and-bound solver. setup() validates and presolves; solve() searches.
class BranchAndBound {
 public:
  BranchAndBound();
  ~BranchAndBound();
  BranchAndBound(BranchAndBound&&) noexcept;
  BranchAndBound& operator=(BranchAndBound&&) noexcept;

  /// Throws std::invalid_argument on invalid data (Problem::validate) or settings.
  void setup(const Problem& problem, const BnbSettings& settings = {});
  /// Tries x (e.g. the previous MPC solution) as the first incumbent: its integer entries are
  /// rounded and fixed, the continuous part re-optimized. Returns whether it was feasible.
  bool set_incumbent(const Eigen::Ref<const Eigen::VectorXd>& x);
  /// Keeps x (e.g. the previous MPC solution) as a candidate incumbent that solve() evaluates
  /// as set_incumbent() would, but only when the root node's own bound and heuristics leave
  /// the gap open: a candidate the root closes without costs no solve. One candidate is kept
  /// (a second call replaces it); solve() consumes it.
  void add_candidate(const Eigen::Ref<const Eigen::VectorXd>& x);
  const BnbResult& solve();
  const BnbResult& result() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: setup + (optional incumbent) + solve.
BnbResult solve_bnb(const Problem& problem, const BnbSettings& settings = {},
                    const Eigen::VectorXd* incumbent = nullptr);

}  // namespace fmpc::miqp
