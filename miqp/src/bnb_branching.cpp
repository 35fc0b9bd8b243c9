/// @file bnb_branching.cpp
/// The branching rules of the branch-and-bound (docs/miqp_bnb.md, "Search" and "SOS1 group
/// pseudocosts"): SOS1 groups split by relaxation mass (hulled disjunctions bisected in
/// interval order) and chosen by group pseudocosts, single integers by most fractional or by
/// reliability pseudocosts (strong branching until reliable), and the competition of single
/// integers against the chosen group.

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "bnb_impl.hpp"

namespace fmpc::miqp {

using detail::kInf;
using detail::product_score;

bool BranchAndBound::Impl::make_children(const Eigen::VectorXd& x, const Node& node,
                                         double node_obj, Node& down, Node& up, bool& prefer_up) {
  // SOS1 groups first, then single variables.
  down.depth = up.depth = node.depth + 1;
  down.bound = up.bound = node_obj;
  down.lb = up.lb = node.lb;
  down.ub = up.ub = node.ub;
  prefer_up = false;
  double group_score = 0.0, var_score = 0.0;
  GroupBranch* const chosen =
      set.sos1_branching ? choose_sos1(x, node, node_obj, &group_score) : nullptr;
  bool by_group = chosen != nullptr;
  int kvar = -2;  // not chosen yet
  if (by_group && set.sos1_compete && any_outside_groups && set.sos1_pseudocost &&
      set.branching == Branching::pseudocost) {
    // Integers outside the hulled groups compete with the chosen group by pseudocost score
    // (sssd and clay: single assignment binaries against their groups' splits).
    kvar = choose_variable(x, node, node_obj, &var_score, true);
    if (kvar >= 0 && var_score > group_score) by_group = false;
  }
  if (by_group) {
    GroupBranch& gb = *chosen;
    gb.close_other_part(0, down.ub);  // left child: only [0, split] may be nonzero
    gb.close_other_part(1, up.ub);    // right child: only (split, end) may be nonzero
    down.branch_group = up.branch_group = gb.g;
    down.direction = -1;
    up.direction = 1;
    down.fraction = gb.right;
    up.fraction = gb.left;
    prefer_up = gb.left < gb.right;
    // A child that strong branching solved keeps that solve: its objective is its bound
    // (+inf when infeasible: the search drops it), its relaxation is not solved again, and its
    // pseudocost is recorded already (fraction 0).
    for (int side = 0; side < 2; ++side) {
      const GroupBranch::Solved& sc = gb.child[side];
      if (!sc.kept) continue;
      Node& ch = side == 0 ? down : up;
      ch.lb = sc.lb;
      ch.ub = sc.ub;
      ch.fraction = 0.0;
      if (sc.rel.kind == Relaxation::Kind::infeasible) {
        ch.bound = kInf;  // dropped by the search without reading its relaxation
        continue;
      }
      ch.bound = std::max(ch.bound, sc.rel.objective);
      // Copied into a slot of the kept pool (the slot and the node keep their storage).
      ch.pre = take_pre();
      Relaxation& kept = pre_pool[static_cast<std::size_t>(ch.pre)];
      kept.kind = sc.rel.kind;
      kept.objective = sc.rel.objective;
      kept.x = sc.rel.x;
    }
  } else {
    const int k = kvar >= -1 ? kvar : choose_variable(x, node, node_obj);
    if (k < 0) return false;
    const double v = x[ints[k]];
    down.ub[k] = std::floor(v);
    up.lb[k] = std::ceil(v);
    down.branch_int = up.branch_int = k;
    down.direction = -1;
    up.direction = 1;
    down.fraction = v - std::floor(v);
    up.fraction = std::ceil(v) - v;
    prefer_up = v - std::floor(v) >= 0.5;
  }
  return true;
}

bool BranchAndBound::Impl::sos1_split(int g, const Eigen::VectorXd& x, const Node& node,
                                      GroupBranch& out) const {
  out.g = g;
  std::vector<int>& grp = out.grp;
  std::size_t& split = out.split;
  // Only the members not yet fixed to zero take part, so that both children have fewer
  // free members than the node (a split among fixed members would repeat the node).
  grp.clear();
  int nonzero = 0;
  double total = 0.0;
  for (int k : sos1[g]) {
    if (node.ub[k] <= 0.5) continue;  // fixed to zero: its (round-off) value does not count
    grp.push_back(k);
    const double v = std::max(0.0, x[ints[k]]);
    if (v > set.integrality_tol) ++nonzero;
    total += v;
  }
  if (grp.size() < 2 || nonzero < 2) return false;
  // Split the group's order where the cumulative value passes half of the total.
  double cum = 0.0;
  split = 0;  // members [0, split] on the "left"
  for (std::size_t i = 0; i + 1 < grp.size(); ++i) {
    cum += std::max(0.0, x[ints[grp[i]]]);
    split = i;
    if (cum >= 0.5 * total) break;
  }
  // A hulled piecewise-linear family is ordered by interval: bisect its free members
  // (the relaxation's mass is typically on the two ends of the range, where the half-mass
  // rule splits off one end member only; 20 five-step footstep instances: 891 -> 696
  // nodes, 20 two-step ones: 138 -> 102).
  if (sos1_bisect[g]) split = (grp.size() - 1) / 2;
  out.left = 0.0;
  for (std::size_t i = 0; i <= split; ++i) out.left += std::max(0.0, x[ints[grp[i]]]);
  out.right = total - out.left;
  return true;
}

detail::GroupBranch* BranchAndBound::Impl::choose_sos1(const Eigen::VectorXd& x, const Node& node,
                                                       double node_obj, double* score) {
  // The candidates are written into kept slots (group_cand): one per group, each with room
  // for the widest group, so that their storage does not grow within a pattern.
  std::size_t widest = 0;
  for (const std::vector<int>& g : sos1) widest = std::max(widest, g.size());
  if (group_cand.size() < sos1.size()) group_cand.resize(sos1.size());
  std::vector<std::pair<double, int>>& order = group_order;  // (spread, slot)
  order.clear();
  order.reserve(sos1.size());
  for (std::size_t g = 0; g < sos1.size(); ++g) {
    const std::size_t slot = order.size();
    GroupBranch& b = group_cand[slot];
    b.grp.reserve(widest);
    if (!sos1_split(static_cast<int>(g), x, node, b)) continue;
    b.child[0].kept = b.child[1].kept = false;
    double maxv = 0.0;
    for (int k : b.grp) maxv = std::max(maxv, x[ints[k]]);
    // spread: the mass outside the largest member
    order.emplace_back(b.left + b.right - maxv, static_cast<int>(slot));
  }
  if (order.empty()) return nullptr;
  // Largest spread first (differences up to 1e-12 count as ties), ties in group order: a
  // stable insertion sort, the order std::stable_sort gives for this comparison without its
  // temporary buffer.
  for (std::size_t i = 1; i < order.size(); ++i) {
    const std::pair<double, int> item = order[i];
    std::size_t j = i;
    for (; j > 0 && item.first > order[j - 1].first + 1e-12; --j) order[j] = order[j - 1];
    order[j] = item;
  }
  if (!set.sos1_pseudocost) return &group_cand[static_cast<std::size_t>(order.front().second)];

  // Reliability branching on groups: strong-branch the widest unreliable candidates.
  // (With one candidate there is nothing to choose: no strong branching.)
  int strong = order.size() == 1 ? set.strong_branching_candidates : 0;
  for (const auto& [spread, slot] : order) {
    if (strong >= set.strong_branching_candidates || out_of_time()) break;
    GroupBranch& c = group_cand[static_cast<std::size_t>(slot)];
    const int g = c.g;
    if (gpc.reliable(g, set.sos1_reliability)) continue;
    ++strong;
    for (int side = 0; side < 2; ++side) {
      // The child's bounds and relaxation in the slot's storage; kept (for the child node)
      // when solved or proven infeasible.
      GroupBranch::Solved& sc = c.child[side];
      sc.lb.assign(node.lb.begin(), node.lb.end());
      sc.ub.assign(node.ub.begin(), node.ub.end());
      c.close_other_part(side, sc.ub);
      solve_node(sc.lb, sc.ub, kInf, sc.rel);
      const Relaxation& r = sc.rel;
      sc.kept = r.kind == Relaxation::Kind::solved || r.kind == Relaxation::Kind::infeasible;
      Node probe;
      probe.branch_group = g;
      probe.direction = side == 0 ? -1 : 1;
      probe.fraction = side == 0 ? c.right : c.left;
      // An infeasible side records nothing (there is no bound to measure its gain by).
      if (r.kind == Relaxation::Kind::solved) record_pseudocost(probe, node_obj, r.objective);
    }
  }
  GroupBranch* best = &group_cand[static_cast<std::size_t>(order.front().second)];
  double best_score = -1.0;
  for (const auto& [spread, slot] : order) {
    GroupBranch& c = group_cand[static_cast<std::size_t>(slot)];
    const double sc = product_score(gpc.mean(c.g, -1) * c.right, gpc.mean(c.g, 1) * c.left);
    if (sc > best_score * (1.0 + 1e-12)) {
      best_score = sc;
      best = &c;
    }
  }
  if (score) *score = best_score;
  return best;
}

int BranchAndBound::Impl::choose_variable(const Eigen::VectorXd& x, const Node& node,
                                          double node_obj, double* score_out, bool outside_groups) {
  std::vector<std::pair<double, int>>& cand = var_cand;  // (fractionality, k)
  cand.clear();
  cand.reserve(ints.size());  // room for every integer: it never grows within a pattern
  for (std::size_t k = 0; k < ints.size(); ++k) {
    if (outside_groups && in_group[k]) continue;
    const double f = fractionality(x[ints[k]]);
    if (f > set.integrality_tol && node.lb[k] < node.ub[k])
      cand.emplace_back(f, static_cast<int>(k));
  }
  if (cand.empty()) return -1;
  // Most fractional first, ties in increasing k: the order a stable sort by fractionality
  // gives (k was appended in increasing order), without a stable sort's temporary buffer.
  std::sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  });
  if (set.branching == Branching::most_fractional) return cand.front().second;

  // Reliability branching: strong-branch the most fractional unreliable candidates.
  int strong = 0;
  for (const auto& [f, k] : cand) {
    if (strong >= set.strong_branching_candidates || out_of_time()) break;
    if (pc.reliable(k, set.reliability)) continue;
    ++strong;
    const double v = x[ints[k]];
    for (int dir : {-1, 1}) {
      // The child's bounds and relaxation in kept storage (only its kind and objective are
      // read here).
      std::vector<double>& l = sb_l;
      std::vector<double>& u = sb_u;
      l.assign(node.lb.begin(), node.lb.end());
      u.assign(node.ub.begin(), node.ub.end());
      if (dir < 0)
        u[k] = std::floor(v);
      else
        l[k] = std::ceil(v);
      Relaxation& r = sb_rel;
      solve_node(l, u, kInf, r);
      if (r.kind != Relaxation::Kind::solved) continue;
      Node probe;
      probe.branch_int = k;
      probe.direction = dir;
      probe.fraction = dir < 0 ? v - std::floor(v) : std::ceil(v) - v;
      record_pseudocost(probe, node_obj, r.objective);
    }
  }
  int best = cand.front().second;
  double best_score = -1.0;
  for (const auto& [f, k] : cand) {
    const double v = x[ints[k]];
    const double score =
        product_score(pc.mean(k, -1) * (v - std::floor(v)), pc.mean(k, 1) * (std::ceil(v) - v));
    if (score > best_score * (1.0 + 1e-12)) {
      best_score = score;
      best = k;
    }
  }
  if (score_out) *score_out = best_score;
  return best;
}

void BranchAndBound::Impl::record_pseudocost(const Node& child, double parent_obj,
                                             double child_obj) {
  if (child.fraction <= 0.0 || !std::isfinite(child_obj)) return;
  const double gain = std::max(0.0, child_obj - parent_obj) / child.fraction;
  if (child.branch_group >= 0) {
    gpc.record(child.branch_group, child.direction, gain);
    return;
  }
  if (child.branch_int < 0) return;
  pc.record(child.branch_int, child.direction, gain);
}

}  // namespace fmpc::miqp
