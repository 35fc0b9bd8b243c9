/// @file bnb_heuristics.cpp
/// Incumbents of the branch-and-bound (docs/miqp_bnb.md, "Incumbents" and "Failed
/// relaxations"): rounding with propagation, rounding of hulled disjunctions, evaluation of a
/// candidate with its integers fixed (accepted as it is, or its continuous part re-optimized
/// with the integers substituted out by fix_variables), and the leaf whose relaxation failed
/// solved directly.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "bnb_impl.hpp"
#include "fmpc/miqp/fix_variables.hpp"

namespace fmpc::miqp {

using detail::kDirectAcceptViolation;
using detail::kInf;
using detail::kLeafRetryTolerance;

void BranchAndBound::Impl::node_heuristics(const Eigen::VectorXd& x, const Node& node,
                                           double node_obj, bool root) {
  if (!set.rounding_heuristic) return;
  if (root && !red.hulls.empty()) {
    // Rounding guided by the yaw: each hulled disjunction to the member whose interval holds
    // θ, its pieced variables onto that member's piece (20 five-step footstep instances of
    // seed 1: 1083 -> 891 nodes in total). Tried first: when the other rows hold at the
    // rounded point it is accepted without a solve, and when the relaxation's optimum does not
    // depend on the pieced variables (a footstep whose reach is slack) its objective is the
    // node's bound, which closes the gap at the root.
    Eigen::VectorXd& xr = heur_x;
    xr = x;
    if (red.round_disjunctions(xr)) try_incumbent(xr);
    if (gap_closed(node_obj)) return;
  }
  if (root || (!std::isfinite(inc_obj) && res.nodes % 16 == 0)) {
    // Rounding with propagation: at the root, and every 16 nodes while there is no incumbent.
    if (round_with_propagation(x, node, heur_x)) try_incumbent(heur_x);
  }
}

bool BranchAndBound::Impl::round_with_propagation(const Eigen::VectorXd& x, const Node& node,
                                                  Eigen::VectorXd& out) {
  std::vector<double>& l = round_l;
  std::vector<double>& u = round_u;
  l.assign(lb.data(), lb.data() + n);
  u.assign(ub.data(), ub.data() + n);
  for (std::size_t k = 0; k < ints.size(); ++k) {
    l[ints[k]] = node.lb[k];
    u[ints[k]] = node.ub[k];
  }
  if (!propagate_bounds(l, u)) {
    if (set.verbose) std::cerr << "bnb: rounding: node bounds do not propagate\n";
    return false;
  }
  auto value = [&](int var) { return std::clamp(x[var], l[var], u[var]); };
  std::vector<std::pair<double, int>>& order = round_order;  // (largest member value, group)
  order.clear();
  for (std::size_t g = 0; g < sos1_vars.size(); ++g) {
    double mx = -kInf;
    for (int v : sos1_vars[g]) mx = std::max(mx, value(v));
    order.emplace_back(-mx, static_cast<int>(g));
  }
  // The pairs are distinct (their second members are), so a plain sort gives the order a
  // stable one would, without its temporary buffer.
  std::sort(order.begin(), order.end());
  std::vector<double>& l2 = round_l2;
  std::vector<double>& u2 = round_u2;
  for (const auto& [neg, g] : order) {
    std::vector<std::pair<double, int>>& members = round_members;
    members.clear();
    for (int v : sos1_vars[g])
      if (u[v] > 0.5) members.emplace_back(-value(v), v);
    std::sort(members.begin(), members.end());  // distinct pairs, as above
    bool ok = false;
    for (const auto& [negv, v] : members) {
      l2 = l;
      u2 = u;
      l2[v] = 1.0;
      for (int o : sos1_vars[g])
        if (o != v) u2[o] = 0.0;
      if (propagate_bounds(l2, u2)) {
        l.swap(l2);
        u.swap(u2);
        ok = true;
        break;
      }
    }
    if (!ok) {
      if (set.verbose) std::cerr << "bnb: rounding: no member of group " << g << " propagates\n";
      return false;
    }
  }
  for (int j : ints) {
    if (l[j] == u[j]) continue;
    const double v = std::clamp(std::round(x[j]), l[j], u[j]);
    l[j] = u[j] = v;
    if (!propagate_bounds(l, u)) return false;
  }
  out = x;
  for (int j : ints) out[j] = l[j];
  return true;
}

bool BranchAndBound::Impl::evaluate_assignment(const Eigen::VectorXd& x_in, double& objective,
                                               Status* status, double* bound) {
  if (status) *status = Status::numerical_error;
  if (bound) *bound = -kInf;
  Eigen::VectorXd& xi = eval_int;
  xi.setZero(n);
  for (int j : ints) {
    const double v = std::round(x_in[j]);
    if (!std::isfinite(v) || v < lb[j] - 1e-9 || v > ub[j] + 1e-9) return false;
    xi[j] = v;
  }
  Eigen::VectorXd& x = eval_x;
  {
    // A relaxation solution that is integral already is optimal for its integers: accept it
    // as it is (integers rounded) when it satisfies the rows, without another solve.
    x = x_in;
    for (int j : ints) x[j] = xi[j];
    if (prob.constraint_violation(x, eval_rows).scaled <= kDirectAcceptViolation) {
      if (status) *status = Status::solved;
      objective = prob.objective(x, eval_cols);
      return true;
    }
  }
  // Otherwise the continuous part is optimized with the integers substituted out (an exact,
  // interior-rich problem instead of lb = ub rows), on the search's root bounds.
  // The substituted problem is written into kept storage: the candidates of an MPC's ticks
  // fix the same integers of a problem of the same pattern, so only its values change.
  Eigen::VectorXd& values = eval_values;
  values.resize(static_cast<Eigen::Index>(ints.size()));
  for (std::size_t k = 0; k < ints.size(); ++k) values[static_cast<Eigen::Index>(k)] = xi[ints[k]];
  FixedVariables& fixed = fix_variables(prob, ints, values, fix_ws);
  x = fixed.fixed_x;
  if (!fixed.free_vars.empty()) {
    Problem& p = fixed.problem;
    fixed.free_part(lb, p.lb);
    fixed.free_part(ub, p.ub);
    IpmSettings s = set.ipm;
    s.time_limit_s = 0.0;
    // A kept interior point (set up again on every such solve: the candidates of an MPC's
    // ticks fix the same integers, so its KKT analysis and buffers are reused), which gives
    // what a fresh one (solve_ipm) gives.
    leaf_ipm.setup(p, s);
    const Result* rp = &leaf_ipm.solve();
    ++res.relaxations;
    if (!has_solution(rp->status) && rp->status != Status::primal_infeasible &&
        rp->status != Status::dual_infeasible) {
      // A nearly degenerate continuous part (clay0204h: a rectangle that just fits its
      // circle) can defeat the search's settings (1e-8, no refinement): one retry at 1e-7 with
      // iterative refinement (that leaf then solves, to Ipopt's objective 9460).
      s.eps_abs = s.eps_rel = kLeafRetryTolerance;
      s.max_refinement_steps = IpmSettings{}.max_refinement_steps;
      leaf_ipm.setup(p, s);
      rp = &leaf_ipm.solve();
      ++res.relaxations;
    }
    const Result& r = *rp;
    if (status) *status = r.status;
    if (bound)
      *bound = r.status == Status::primal_infeasible
                   ? kInf
                   : std::min(r.info.objective, r.info.dual_objective);
    if (!has_solution(r.status)) return false;
    fixed.full_x(r.x, x);
  }
  const Problem::Violation v = prob.constraint_violation(x, eval_rows);
  if (v.scaled > 1e-6) return false;
  objective = prob.objective(x, eval_cols);
  return true;
}

void BranchAndBound::Impl::prepare_assignment_solve() {
  if (!ready || res.presolve.infeasible || fix_ws.reusable(prob, ints)) return;
  // The substituted problem of evaluate_assignment (integers at their root lower bounds: the
  // values do not matter, the pattern does) and its interior point set up once, so that the
  // candidate's re-optimization in solve() only rewrites values.
  Eigen::VectorXd& values = eval_values;
  values.resize(static_cast<Eigen::Index>(ints.size()));
  for (std::size_t k = 0; k < ints.size(); ++k) values[static_cast<Eigen::Index>(k)] = lb[ints[k]];
  FixedVariables& fixed = fix_variables(prob, ints, values, fix_ws);
  if (fixed.free_vars.empty()) return;
  Problem& p = fixed.problem;
  fixed.free_part(lb, p.lb);
  fixed.free_part(ub, p.ub);
  IpmSettings s = set.ipm;
  s.time_limit_s = 0.0;
  // Only the workspace matters here (evaluate_assignment sets it up again with the real values,
  // which gives a fresh setup's results): the equilibration's sweeps are skipped, its scalings
  // still sized.
  s.equilibrate_iterations = 0;
  try {
    leaf_ipm.setup(p, s);
  } catch (const std::invalid_argument&) {
    // Nothing prepared: evaluate_assignment sets it up itself (and reports what it finds).
  }
}

void BranchAndBound::Impl::try_incumbent(const Eigen::VectorXd& x) {
  double objective = kInf;
  if (evaluate_assignment(x, objective)) accept_incumbent(objective, eval_x);
}

void BranchAndBound::Impl::accept_incumbent(double objective, const Eigen::VectorXd& x) {
  if (objective >= inc_obj) return;
  inc_obj = objective;
  if (inc_x.size() == 0 && inc_spare.size() == x.size()) inc_x.swap(inc_spare);
  inc_x = x;
  ++res.incumbent_updates;
  if (set.verbose)
    std::cerr << "bnb: incumbent " << inc_obj << " after " << res.nodes << " nodes\n";
}

void BranchAndBound::Impl::solve_leaf(const Node& node, double& pruned_min, bool& unresolved) {
  // Solved directly (integers substituted out, a fresh workspace) before giving up on the
  // node: its optimum is then known exactly, or it is proven infeasible.
  Eigen::VectorXd xl = Eigen::VectorXd::Zero(n);
  for (std::size_t i = 0; i < ints.size(); ++i) xl[ints[i]] = node.lb[i];
  Status leaf = Status::numerical_error;
  double leaf_bound = -kInf;
  double objective = kInf;
  if (evaluate_assignment(xl, objective, &leaf, &leaf_bound)) {
    ++res.leaves_solved_directly;
    accept_incumbent(objective, eval_x);
    return;
  }
  if (leaf == Status::primal_infeasible) {
    ++res.leaves_solved_directly;
    return;
  }
  // Solved only to the reduced tolerances (its point violates the rows by more than 1e-6):
  // still prunable when its bound clears the incumbent by far more than the reduced
  // tolerances (IpmSettings::reduced_eps_rel) could move it.
  const double slack = 10.0 * (set.ipm.reduced_eps_abs +
                               set.ipm.reduced_eps_rel * std::max(1.0, std::abs(leaf_bound)));
  if (has_solution(leaf) && std::isfinite(leaf_bound) && leaf_bound - slack > cutoff_value()) {
    ++res.leaves_solved_directly;
    pruned_min = std::min(pruned_min, leaf_bound - slack);
    return;
  }
  if (set.verbose)
    std::cerr << "bnb: leaf unresolved (direct solve: " << to_string(leaf) << ", bound "
              << leaf_bound << ", incumbent " << inc_obj << ")\n";
  unresolved = true;
}

}  // namespace fmpc::miqp
