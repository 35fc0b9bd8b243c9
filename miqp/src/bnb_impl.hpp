#pragma once
/// @file bnb_impl.hpp
/// State of the branch-and-bound (internal; docs/miqp_bnb.md). One object, its member
/// functions defined by concern:
///
/// - branch_and_bound.cpp: the public API (setup: validation, reductions, presolve, the one
///   relaxation workspace; set_incumbent; solve);
/// - bnb_presolve.cpp: bound propagation, big-M tightening and SOS1 detection at setup;
/// - bnb_search.cpp: the node loop (best bound with dives, pruning, statuses) and the node
///   relaxations;
/// - bnb_branching.cpp: the branching rules (most fractional, reliability pseudocosts with
///   strong branching, SOS1 groups, groups against single variables) and the children;
/// - bnb_heuristics.cpp: incumbents (rounding with propagation, rounding of hulled
///   disjunctions, acceptance of a candidate with its continuous part re-optimized) and the
///   leaf whose integers are all fixed solved directly.

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "bnb_branching.hpp"
#include "bnb_disagg.hpp"
#include "bnb_node.hpp"
#include "bnb_propagate.hpp"
#include "bnb_reduce.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/fix_variables.hpp"

namespace fmpc::miqp {
namespace detail {

/// Integer variables without a finite bound get this one so the relaxation's row pattern is
/// fixed at setup (nodes only move bounds).
inline constexpr double kIntegerBoundCap = 1e7;
/// Scaled row violation up to which a candidate is accepted without re-optimizing it.
inline constexpr double kDirectAcceptViolation = 1e-7;
/// Tolerance of the second attempt at a directly solved leaf whose first solve failed.
inline constexpr double kLeafRetryTolerance = 1e-7;
/// Sweeps of bound propagation per node (and per SOS1 probe).
inline constexpr int kPropagationPasses = 4;

/// The stages of BranchAndBound::setup: `own` is setup's own bookkeeping between the others
/// (the reset, the copies of the problem, the integer list and groups, the relaxation copy).
enum class SetupStage {
  own,
  reduce,        ///< reduce_problem
  disaggregate,  ///< disaggregate_shared_epigraphs
  presolve,      ///< Impl::presolve
  detect_sos1,   ///< Impl::detect_sos1
  propagation,   ///< the root's Propagator::setup and propagation with SOS1 probing
  relaxation,    ///< Ipm::setup
  done,
};
/// Told when each stage of a setup begins (a test counts the allocations of each stage);
/// null, the default, costs one test per stage.
using SetupProbe = void (*)(SetupStage);
inline SetupProbe setup_probe = nullptr;
inline void enter_stage(SetupStage stage) {
  if (setup_probe != nullptr) setup_probe(stage);
}

}  // namespace detail

struct BranchAndBound::Impl {
  using Relaxation = detail::Relaxation;
  using Node = detail::Node;
  using GroupBranch = detail::GroupBranch;

  Problem prob;                   // reduced (bnb_reduce.hpp) and presolved copy
  detail::Reduction red;          // maps prob's solutions back to the caller's problem
  detail::Disaggregation disagg;  // copies of shared epigraph variables appended to red's
  double r_original = 0.0;        // the caller's objective constant (gaps exclude it)
  BnbSettings set;
  Ipm ipm;
  bool ready = false;
  int n = 0;
  std::vector<int> ints;                    // integer variable indices
  std::vector<int> int_pos;                 // variable -> position in ints, -1 if continuous
  Eigen::VectorXd lb, ub;                   // full bounds of the relaxation at the root
  std::vector<std::vector<int>> sos1;       // groups as positions in ints
  std::vector<std::vector<int>> sos1_vars;  // the same groups as variable indices
  std::vector<char> sos1_bisect;            // group is a hulled disjunction: bisect it
  std::vector<char> in_group;               // per position in ints: member of a hulled group
  bool any_outside_groups = false;          // some integer is not in a hulled group
  detail::Propagator prop;                  // node bound propagation and SOS1 probing
  std::vector<double> node_l, node_u;       // scratch bounds of the node being solved
  Eigen::VectorXd ipm_l, ipm_u;             // bounds handed to the relaxation

  detail::PseudocostTable pc;   // per position in ints
  detail::PseudocostTable gpc;  // per SOS1 group: left child down, right child up

  Eigen::VectorXd inc_x;
  Eigen::VectorXd inc_spare;  // the storage of the last setup's incumbent (inc_x is empty)
  double inc_obj = detail::kInf;
  Eigen::VectorXd candidate;   // add_candidate(), in the caller's variables
  bool has_candidate = false;  // evaluated at the root when the gap is still open
  BnbResult res;
  detail::Clock::time_point t0;
  bool time_up = false;

  // Setup scratch (branch_and_bound.cpp), kept with its capacity across setups.
  detail::ReduceWorkspace reduce_ws;     // reduce_problem's temporaries
  detail::DisaggWorkspace disagg_ws;     // disaggregate_shared_epigraphs' temporaries
  std::vector<char> is_int;              // per variable of prob: integer
  std::vector<double> root_l, root_u;    // root propagation bounds
  std::vector<int> sort_key, sort_vars;  // sorted members of a hull and of a group
  Problem relax;                         // the relaxation handed to ipm

  // ------------------------------------------------ setup (branch_and_bound.cpp)
  /// The state of a fresh Impl for a setup with `settings` (buffers keep their capacity).
  void reset(const BnbSettings& settings);
  /// BranchAndBound::setup after the validation: reductions, presolve, SOS1 groups, root
  /// propagation, the relaxation workspace.
  void setup(const Problem& problem, const BnbSettings& settings);

  // ------------------------------------------------ presolve (bnb_presolve.cpp)
  void presolve();
  void detect_sos1();
  /// Writes `grp` as group number sos1_count (reusing that slot of sos1 and its storage when
  /// the last setup had one, so the groups of a setup like the last allocate nothing).
  void push_sos1(const std::vector<int>& grp);
  std::size_t sos1_count = 0;  // groups written by detect_sos1 so far
  /// Row-wise index of prob.A into ps_row_ptr / ps_row_col / ps_row_pos (each row's columns
  /// in increasing order, with the positions of their values in prob.A).
  void index_rows();
  // Presolve scratch, kept so that a setup on a problem of the same pattern reuses it.
  std::vector<int> ps_row_ptr, ps_row_col, ps_row_pos, ps_fill, ps_kind, ps_group;
  Eigen::VectorXd ps_lb0, ps_ub0;

  // ------------------------------------------------ search (bnb_search.cpp)
  /// The search from the root; fills and returns res.
  const BnbResult& search();
  /// Sets res from the incumbent (mapped back to the caller's variables) and `lower`.
  const BnbResult& finish(MipStatus status, double lower, detail::Clock::time_point t_start);
  /// Propagates the node's bounds (fixings found are written back to nlb/nub so children
  /// inherit them), then solves its relaxation.
  /// `cutoff`: objective at which the node would be pruned (the IPM may stop once a dual
  /// bound exceeds it); +inf for solves whose solution is needed (strong branching).
  Relaxation solve_node(std::vector<double>& nlb, std::vector<double>& nub,
                        double cutoff = detail::kInf);
  /// The same into `out` (its x keeps its storage; x is meaningful only when solved).
  void solve_node(std::vector<double>& nlb, std::vector<double>& nub, double cutoff,
                  Relaxation& out);
  /// A node with a fresh node's fields, from the pool of spare nodes when it has one (their
  /// bound vectors keep their storage).
  Node take_node();
  /// Returns a node to the pool (and its kept relaxation, if any, to theirs); `nd` is left as
  /// a default node.
  void recycle_node(Node&& nd);
  /// Every node of the last search (open, being processed, diving) back to the pool.
  void recycle_search_nodes();
  /// A free slot of pre_pool (a new one when none is free).
  int take_pre();
  /// Frees slot `i` of pre_pool (nothing when i is -1) and sets i to -1.
  void release_pre(int& i) {
    if (i < 0) return;
    pre_free.push_back(i);
    i = -1;
  }
  // Search storage kept across solves (a B&B set up again every MPC tick reuses it).
  std::vector<Node> open_nodes;         // the open nodes, a heap in NodeOrder
  std::vector<Node> spare_nodes;        // the pool
  std::vector<Relaxation> pre_pool;     // relaxations kept for nodes (Node::pre)
  std::vector<int> pre_free;            // the free slots of pre_pool
  Node current_node;                    // the node being processed
  std::optional<Node> dive;             // the child processed next, without the queue
  Relaxation node_rel;                  // its relaxation
  Eigen::VectorXd node_x;               // its point (the relaxation's, or a split point)
  Eigen::VectorXd cand_r, cand_x;       // the caller's candidate restricted and extended
  Eigen::VectorXd out_restored, out_w;  // finish: the incumbent restored, epigraph scratch
  Eigen::VectorXd res_x_spare;          // the storage of the last result's x (res.x empty)
  Ipm leaf_ipm;  // evaluate_assignment's solves of a continuous part (integers fixed)
  /// The relaxation value from which a node is pruned by the current incumbent (gap_closed).
  double cutoff_value() const {
    if (!std::isfinite(inc_obj)) return detail::kInf;
    return inc_obj - std::max(set.abs_gap, set.rel_gap * gap_scale());
  }
  /// The relative gap's denominator: max(gap_floor, |upper − r|), or |upper| when the gap
  /// includes the constant.
  double gap_scale() const {
    return std::max(set.gap_floor,
                    std::abs(inc_obj - (set.gap_includes_constant ? 0.0 : r_original)));
  }
  /// Propagation and SOS1 probing on full bounds; false when infeasible.
  bool propagate_bounds(std::vector<double>& l, std::vector<double>& u) const {
    if (!set.presolve) return true;
    if (!prop.propagate(l, u, detail::kPropagationPasses)) return false;
    if (!sos1_vars.empty() && !prop.probe_sos1(l, u, sos1_vars, detail::kPropagationPasses))
      return false;
    return prop.propagate(l, u, detail::kPropagationPasses);
  }
  bool out_of_time() {
    if (set.time_limit_s > 0.0 && detail::seconds_since(t0) >= set.time_limit_s) time_up = true;
    return time_up;
  }
  double gap_of(double lower) const {
    if (!std::isfinite(inc_obj)) return detail::kInf;
    const double scale = gap_scale();
    if (!(scale > 0.0)) return inc_obj > lower ? detail::kInf : 0.0;
    return (inc_obj - lower) / scale;
  }
  /// The gap is closed once the lower bound reaches cutoff_value(): upper - lower <= abs_gap
  /// or (upper - lower) / gap_scale() <= rel_gap.
  bool gap_closed(double lower) const { return std::isfinite(inc_obj) && lower >= cutoff_value(); }
  /// A node whose bound cannot beat the incumbent by more than the gap tolerances is pruned.
  bool prunable(double bound) const { return gap_closed(bound); }
  double fractionality(double v) const { return std::abs(v - std::round(v)); }

  // ------------------------------------------------ branching (bnb_branching.cpp)
  // choose_variable's scratch, kept across nodes and solves: the candidates, a strong
  // branching child's bounds and its relaxation.
  std::vector<std::pair<double, int>> var_cand;
  std::vector<double> sb_l, sb_u;
  Relaxation sb_rel;
  // choose_sos1's scratch: one branching per candidate group (its members, strong-branching
  // children and their bounds) and the candidates' order.
  std::vector<GroupBranch> group_cand;
  std::vector<std::pair<double, int>> group_order;  // (spread, index in group_cand)
  /// Fills the two children of a node whose relaxation (x, node_obj) is not integral: a split
  /// of an SOS1 group or a variable's floor / ceiling, the child to visit first in
  /// `prefer_up`. False when no integer can be branched on (numerical trouble).
  bool make_children(const Eigen::VectorXd& x, const Node& node, double node_obj, Node& down,
                     Node& up, bool& prefer_up);
  /// The SOS1 group to branch on (null for none; an entry of group_cand, valid until the next
  /// call). With BnbSettings::sos1_pseudocost the group whose two children are predicted to
  /// raise the bound most (product of group pseudocosts times the mass each child removes;
  /// strong branching until reliable), else the one with the most relaxation mass outside its
  /// largest member. `score` (optional) receives the chosen group's pseudocost score.
  GroupBranch* choose_sos1(const Eigen::VectorXd& x, const Node& node, double node_obj,
                           double* score = nullptr);
  /// Group g as a branching at the node (grp, split, masses); false when it is not a candidate
  /// (fewer than two free or nonzero members).
  bool sos1_split(int g, const Eigen::VectorXd& x, const Node& node, GroupBranch& out) const;
  /// The integer (position in ints) to branch on, -1 when none is fractional and free: the
  /// most fractional one, or by reliability pseudocosts. `outside_groups`: only integers
  /// outside the hulled SOS1 groups are candidates. `score` receives the pseudocost score.
  int choose_variable(const Eigen::VectorXd& x, const Node& node, double node_obj,
                      double* score = nullptr, bool outside_groups = false);
  /// Records the bound gain of `child` (created by a variable or group branching) over its
  /// parent's objective in the matching pseudocost table.
  void record_pseudocost(const Node& child, double parent_obj, double child_obj);

  // ------------------------------------------------ heuristics (bnb_heuristics.cpp)
  /// The rounding heuristics on a solved relaxation x of `node` (`root`: the first node): at
  /// the root each hulled disjunction rounded to the member whose interval holds its variable,
  /// then rounding with propagation at the root and every 16 nodes without an incumbent.
  /// `node_obj` is the node's bound: once an incumbent closes the gap against it the
  /// remaining heuristics are skipped.
  void node_heuristics(const Eigen::VectorXd& x, const Node& node, double node_obj, bool root);
  /// Rounding heuristic: SOS1 groups (largest relaxation value first) set to their largest
  /// member that propagation accepts, then the other integers to their nearest value, each
  /// choice propagated. False when propagation rejects every choice of some group.
  bool round_with_propagation(const Eigen::VectorXd& x, const Node& node, Eigen::VectorXd& out);
  /// A candidate's integers rounded and fixed, its continuous part accepted as it is or
  /// re-optimized with the integers substituted out (fix_variables.hpp): true when feasible,
  /// with its objective in `objective` and its point in eval_x. `status` (optional) receives
  /// the outcome of the continuous solve (solved when the candidate was accepted without one,
  /// primal_infeasible when the assignment has none) and `bound` the smaller of its primal
  /// and dual objectives (+inf when infeasible).
  bool evaluate_assignment(const Eigen::VectorXd& x_int_full, double& objective,
                           Status* status = nullptr, double* bound = nullptr);
  // Heuristics storage kept across solves: the evaluated point and its scratch, the rounded
  // points, the rounding's bounds and orders.
  Eigen::VectorXd eval_x, eval_int, eval_rows, eval_cols, heur_x;
  Eigen::VectorXd eval_values;     // the integers' values handed to fix_variables
  FixedVariablesWorkspace fix_ws;  // the substituted problem of the last re-optimization
  std::vector<double> round_l, round_u, round_l2, round_u2;
  std::vector<std::pair<double, int>> round_order, round_members;
  /// Builds evaluate_assignment's substituted problem and sets up its interior point when the
  /// last ones are of another pattern (add_candidate: a re-optimization in solve() then
  /// allocates nothing). The results do not depend on it.
  void prepare_assignment_solve();
  void try_incumbent(const Eigen::VectorXd& x);
  /// Takes an evaluated feasible point as the incumbent when it improves on it.
  void accept_incumbent(double objective, const Eigen::VectorXd& x);
  /// A node with every integer fixed whose relaxation failed, solved directly with the
  /// integers substituted out: accepted as an incumbent, proven infeasible, or pruned by its
  /// bound (lowering `pruned_min` to it); `unresolved` is set when none of these holds.
  void solve_leaf(const Node& node, double& pruned_min, bool& unresolved);
};

}  // namespace fmpc::miqp
