/// @file bnb_search.cpp
/// The branch-and-bound's node loop and node relaxations (docs/miqp_bnb.md, "Search",
/// "Pruning", "Failed relaxations", "Early termination of node solves"): best-bound selection
/// with depth-first dives, one interior-point workspace whose bounds each node changes.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <vector>

#include "bnb_impl.hpp"

namespace fmpc::miqp {

using detail::Clock;
using detail::kInf;
using detail::NodeOrder;
using detail::Relaxation;
using detail::seconds_since;

const BnbResult& BranchAndBound::Impl::search() {
  const auto t_start = Clock::now();
  t0 = t_start;
  time_up = false;
  res.nodes = 0;
  if (res.presolve.infeasible) return finish(MipStatus::infeasible, kInf, t_start);

  const std::size_t ni = ints.size();
  // The open nodes as a binary heap in NodeOrder (what std::priority_queue keeps), in kept
  // storage; nodes come from and return to a pool, so a search repeated on a kept workspace
  // reuses their bound vectors. Every kept relaxation is free again.
  recycle_search_nodes();
  pre_free.clear();
  for (int i = 0; i < static_cast<int>(pre_pool.size()); ++i) pre_free.push_back(i);
  std::vector<Node>& open = open_nodes;
  const NodeOrder order;
  auto push_open = [&](Node&& nd) {
    open.push_back(std::move(nd));
    std::push_heap(open.begin(), open.end(), order);
  };
  long next_id = 0;
  Node root = take_node();
  root.id = next_id++;
  root.lb.resize(ni);
  root.ub.resize(ni);
  for (std::size_t k = 0; k < ni; ++k) {
    root.lb[k] = lb[ints[k]];
    root.ub[k] = ub[ints[k]];
  }
  double pruned_min = kInf;  // smallest bound among nodes pruned by the gap (not infeasible)
  bool unresolved = false;   // a node whose relaxation failed and could not be branched
  bool first = true;
  int dive_left = 0;
  push_open(std::move(root));
  Node& node = current_node;
  Relaxation& rel = node_rel;
  Eigen::VectorXd& x = node_x;

  while (!open.empty() || dive) {
    if (out_of_time()) break;
    if (res.nodes >= set.node_limit) break;
    recycle_node(std::move(node));
    if (dive) {
      node = std::move(*dive);
      dive.reset();
    } else {
      std::pop_heap(open.begin(), open.end(), order);
      node = std::move(open.back());
      open.pop_back();
      dive_left = set.dive_depth;
    }
    if (prunable(node.bound)) {
      pruned_min = std::min(pruned_min, node.bound);
      continue;
    }
    ++res.nodes;
    if (node.pre >= 0) {
      // Solved by strong branching already (only a solved relaxation's point is read).
      const Relaxation& kept = pre_pool[static_cast<std::size_t>(node.pre)];
      rel.kind = kept.kind;
      rel.objective = kept.objective;
      if (kept.kind == Relaxation::Kind::solved) rel.x = kept.x;
      release_pre(node.pre);
    } else {
      solve_node(node.lb, node.ub, cutoff_value(), rel);
    }
    if (rel.kind == Relaxation::Kind::cutoff) {
      pruned_min = std::min(pruned_min, std::max(rel.objective, node.bound));
      continue;
    }
    if (rel.kind == Relaxation::Kind::unbounded) {
      // Integer bounds are finite: an unbounded relaxation means an unbounded continuous ray.
      return finish(MipStatus::unbounded, -kInf, t_start);
    }
    if (rel.kind == Relaxation::Kind::infeasible) {
      if (first) return finish(MipStatus::infeasible, kInf, t_start);
      continue;
    }
    double node_obj = rel.objective;
    if (rel.kind == Relaxation::Kind::failed) {
      // No bound from this node: split the first unfixed integer at its midpoint.
      node_obj = node.bound;
      int k = -1;
      for (std::size_t i = 0; i < ni; ++i)
        if (node.lb[i] < node.ub[i]) {
          k = static_cast<int>(i);
          break;
        }
      if (k < 0) {
        // Every integer is fixed: the node is the convex problem of its continuous part.
        solve_leaf(node, pruned_min, unresolved);
        continue;
      }
      x.setZero(n);
      x[ints[k]] = 0.5 * (node.lb[k] + node.ub[k]) + 0.25;
      if (std::floor(x[ints[k]]) == x[ints[k]]) x[ints[k]] += 0.5;
    } else {
      x = rel.x;
      record_pseudocost(node, node.bound, node_obj);
      node_obj = std::max(node_obj, node.bound);
      if (prunable(node_obj)) {
        pruned_min = std::min(pruned_min, node_obj);
        continue;
      }
    }
    if (set.verbose) {
      int fixed = 0;
      for (std::size_t k = 0; k < ni; ++k) fixed += node.lb[k] == node.ub[k] ? 1 : 0;
      std::cerr << "node " << res.nodes << " depth " << node.depth << " bound " << node.bound
                << " obj " << node_obj << " inc " << inc_obj << " fixed " << fixed << "/" << ni
                << " iters " << ipm.result().info.iterations << "\n";
    }
    if (rel.kind == Relaxation::Kind::solved) node_heuristics(x, node, node_obj, first);
    if (first && has_candidate && !gap_closed(node_obj)) {
      // The caller's candidate (add_candidate), needed only when the root left the gap open.
      has_candidate = false;
      if (!res.presolve.infeasible) {
        red.restrict(candidate, cand_r);
        disagg.extend(cand_r, cand_x);
        try_incumbent(cand_x);
      }
    }
    first = false;
    if (prunable(node_obj)) {
      // An incumbent found at this node closed the gap against its bound.
      pruned_min = std::min(pruned_min, node_obj);
      continue;
    }

    // Integral? Then it is a candidate incumbent.
    bool integral = rel.kind == Relaxation::Kind::solved;
    if (integral)
      for (std::size_t k = 0; k < ni; ++k)
        if (fractionality(x[ints[k]]) > set.integrality_tol) {
          integral = false;
          break;
        }
    if (integral) {
      try_incumbent(x);
      continue;
    }

    Node down = take_node(), up = take_node();
    bool prefer_up = false;
    if (!make_children(x, node, node_obj, down, up, prefer_up)) {
      unresolved = true;  // every fractional variable is fixed: numerical trouble
      recycle_node(std::move(down));
      recycle_node(std::move(up));
      continue;
    }
    down.id = next_id++;
    up.id = next_id++;
    Node& first_child = prefer_up ? up : down;
    Node& second_child = prefer_up ? down : up;
    // (A child that strong branching found infeasible has bound +inf: it is dropped.)
    if (second_child.bound < kInf)
      push_open(std::move(second_child));
    else
      recycle_node(std::move(second_child));
    if (first_child.bound == kInf) {
      recycle_node(std::move(first_child));
      continue;
    }
    // Without an incumbent the dive goes on to a leaf (depth first until the first solution).
    if (dive_left > 0 || !std::isfinite(inc_obj)) {
      --dive_left;
      dive = std::move(first_child);
    } else {
      push_open(std::move(first_child));
    }
  }

  double lower = open.empty() ? kInf : open.front().bound;
  if (dive) lower = std::min(lower, dive->bound);
  const bool exhausted = open.empty() && !dive;
  lower = std::min(lower, pruned_min);
  if (exhausted || gap_closed(lower)) {
    if (unresolved) return finish(MipStatus::numerical_error, std::min(lower, inc_obj), t_start);
    if (!std::isfinite(inc_obj)) return finish(MipStatus::infeasible, kInf, t_start);
    return finish(MipStatus::optimal, lower, t_start);
  }
  if (time_up)
    return finish(std::isfinite(inc_obj) ? MipStatus::time_limit_with_solution
                                         : MipStatus::time_limit_no_solution,
                  lower, t_start);
  return finish(MipStatus::node_limit, lower, t_start);
}

const BnbResult& BranchAndBound::Impl::finish(MipStatus status, double lower,
                                              Clock::time_point t_start) {
  // The nodes back to the pool once their bounds are read, so that it holds every node between
  // searches (a search of the same size then takes all of them from it).
  recycle_search_nodes();
  has_candidate = false;  // a candidate belongs to one solve
  res.status = status;
  // The point is written into the storage of the last setup's result (res_x_spare).
  if (inc_x.size() > 0) {
    if (res.x.size() == 0 && res_x_spare.size() == red.n_original) res.x.swap(res_x_spare);
    disagg.restore(inc_x, out_restored);
    red.postsolve(out_restored, res.x, out_w);
  } else {
    if (res.x.size() > 0) res.x.swap(res_x_spare);
    res.x.resize(0);
  }
  res.objective = inc_obj;
  res.best_bound = std::isfinite(inc_obj) ? std::min(lower, inc_obj) : lower;
  res.gap = std::isfinite(inc_obj) ? std::max(0.0, gap_of(res.best_bound)) : kInf;
  res.solve_time_s = seconds_since(t_start);
  return res;
}

detail::Node BranchAndBound::Impl::take_node() {
  if (spare_nodes.empty()) return Node{};
  Node nd = std::move(spare_nodes.back());
  spare_nodes.pop_back();
  // A fresh node's fields, its bound vectors' storage kept.
  nd.id = 0;
  nd.depth = 0;
  nd.bound = -kInf;
  nd.lb.clear();
  nd.ub.clear();
  nd.branch_int = -1;
  nd.branch_group = -1;
  nd.direction = 0;
  nd.fraction = 0.0;
  nd.pre = -1;
  return nd;
}

void BranchAndBound::Impl::recycle_node(Node&& nd) {
  release_pre(nd.pre);
  if (nd.lb.capacity() == 0 && nd.ub.capacity() == 0) return;  // nothing worth keeping
  spare_nodes.push_back(std::move(nd));
  nd = Node{};
}

void BranchAndBound::Impl::recycle_search_nodes() {
  for (Node& nd : open_nodes) recycle_node(std::move(nd));
  open_nodes.clear();
  recycle_node(std::move(current_node));
  if (dive) {
    recycle_node(std::move(*dive));
    dive.reset();
  }
}

int BranchAndBound::Impl::take_pre() {
  if (!pre_free.empty()) {
    const int i = pre_free.back();
    pre_free.pop_back();
    return i;
  }
  pre_pool.emplace_back();
  pre_free.reserve(pre_pool.size());  // release_pre never grows it
  return static_cast<int>(pre_pool.size()) - 1;
}

Relaxation BranchAndBound::Impl::solve_node(std::vector<double>& nlb, std::vector<double>& nub,
                                            double cutoff) {
  Relaxation out;
  solve_node(nlb, nub, cutoff, out);
  return out;
}

void BranchAndBound::Impl::solve_node(std::vector<double>& nlb, std::vector<double>& nub,
                                      double cutoff, Relaxation& out) {
  out.kind = Relaxation::Kind::failed;
  out.objective = kInf;
  std::vector<double>& pl = node_l;
  std::vector<double>& pu = node_u;
  pl.assign(lb.data(), lb.data() + n);
  pu.assign(ub.data(), ub.data() + n);
  for (std::size_t k = 0; k < ints.size(); ++k) {
    pl[ints[k]] = nlb[k];
    pu[ints[k]] = nub[k];
  }
  if (!propagate_bounds(pl, pu)) {
    ++res.propagation_prunes;
    out.kind = Relaxation::Kind::infeasible;
    return;
  }
  for (std::size_t k = 0; k < ints.size(); ++k) {
    nlb[k] = pl[ints[k]];
    nub[k] = pu[ints[k]];
  }
  // Bounds that are infinite at the root stay infinite (the relaxation's row pattern).
  Eigen::VectorXd& l = ipm_l;
  Eigen::VectorXd& u = ipm_u;
  for (int j = 0; j < n; ++j) {
    l[j] = std::isfinite(lb[j]) ? pl[j] : lb[j];
    u[j] = std::isfinite(ub[j]) ? pu[j] : ub[j];
  }
  ipm.update_bounds(l, u);
  // Early termination: a margin keeps the cutoff strictly inside the prune region.
  ipm.set_dual_cutoff(std::isfinite(cutoff) && set.early_termination
                          ? cutoff + 1e-9 * std::max(1.0, std::abs(cutoff))
                          : kInf);
  const Result& r = ipm.solve();
  ++res.relaxations;
  switch (r.status) {
    case Status::cutoff:
      ++res.early_terminations;
      out.kind = Relaxation::Kind::cutoff;
      out.objective = r.info.dual_objective;
      break;
    case Status::solved:
    case Status::almost_solved:
      out.kind = Relaxation::Kind::solved;
      // The smaller of the primal and dual objectives: a bound that does not depend on which
      // side of the (small) duality gap the iterate stopped.
      out.objective = std::min(r.info.objective, r.info.dual_objective);
      out.x = r.x;
      break;
    case Status::primal_infeasible:
      out.kind = Relaxation::Kind::infeasible;
      break;
    case Status::dual_infeasible:
      out.kind = Relaxation::Kind::unbounded;
      break;
    default: {
      // Second chance without equilibration and with more iterations: a fresh workspace.
      IpmSettings s = set.ipm;
      s.equilibrate = !s.equilibrate;
      s.max_iterations = std::max(2 * s.max_iterations, 400);
      Problem p = prob;
      p.lb = l;
      p.ub = u;
      p.integer_vars.clear();
      const Result r2 = solve_ipm(p, s);
      ++res.relaxations;
      if (has_solution(r2.status)) {
        out.kind = Relaxation::Kind::solved;
        out.objective = r2.info.objective;
        out.x = r2.x;
      } else if (r2.status == Status::primal_infeasible) {
        out.kind = Relaxation::Kind::infeasible;
      } else if (r2.status == Status::dual_infeasible) {
        out.kind = Relaxation::Kind::unbounded;
      }
      break;
    }
  }
}

}  // namespace fmpc::miqp
