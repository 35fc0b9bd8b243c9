/// @file bnb_branching.cpp
/// The branching rules of the branch-and-bound (docs/miqp_bnb.md, "Search" and "SOS1 group
/// pseudocosts"): SOS1 groups split by relaxation mass (hulled disjunctions bisected in
/// interval order) and chosen by group pseudocosts, single integers by most fractional or by
/// reliability pseudocosts (strong branching until reliable), and the competition of single
/// integers against the chosen group.

#include <algorithm>
#include <cmath>
#include <memory>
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
  GroupBranch gb;
  double group_score = 0.0, var_score = 0.0;
  bool by_group = set.sos1_branching && choose_sos1(x, node, node_obj, gb, &group_score);
  int kvar = -2;  // not chosen yet
  if (by_group && set.sos1_compete && any_outside_groups && set.sos1_pseudocost &&
      set.branching == Branching::pseudocost) {
    // Integers outside the hulled groups compete with the chosen group by pseudocost score
    // (sssd and clay: single assignment binaries against their groups' splits).
    kvar = choose_variable(x, node, node_obj, &var_score, true);
    if (kvar >= 0 && var_score > group_score) by_group = false;
  }
  if (by_group) {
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
      GroupBranch::Solved& sc = gb.child[side];
      if (!sc.rel) continue;
      Node& ch = side == 0 ? down : up;
      ch.bound = sc.rel->kind == Relaxation::Kind::infeasible
                     ? kInf
                     : std::max(ch.bound, sc.rel->objective);
      ch.lb = std::move(sc.lb);
      ch.ub = std::move(sc.ub);
      ch.pre = std::move(sc.rel);
      ch.fraction = 0.0;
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

bool BranchAndBound::Impl::choose_sos1(const Eigen::VectorXd& x, const Node& node, double node_obj,
                                       GroupBranch& out, double* score) {
  struct Cand {
    double spread;  // mass outside the largest member
    GroupBranch b;
  };
  std::vector<Cand> cand;
  for (std::size_t g = 0; g < sos1.size(); ++g) {
    GroupBranch b;
    if (!sos1_split(static_cast<int>(g), x, node, b)) continue;
    double maxv = 0.0;
    for (int k : b.grp) maxv = std::max(maxv, x[ints[k]]);
    cand.push_back({b.left + b.right - maxv, std::move(b)});
  }
  if (cand.empty()) return false;
  std::stable_sort(cand.begin(), cand.end(),
                   [](const Cand& a, const Cand& b) { return a.spread > b.spread + 1e-12; });
  if (!set.sos1_pseudocost) {
    out = std::move(cand.front().b);
    return true;
  }

  // Reliability branching on groups: strong-branch the widest unreliable candidates.
  // (With one candidate there is nothing to choose: no strong branching.)
  int strong = cand.size() == 1 ? set.strong_branching_candidates : 0;
  for (Cand& c : cand) {
    if (strong >= set.strong_branching_candidates || out_of_time()) break;
    const int g = c.b.g;
    if (gpc.reliable(g, set.sos1_reliability)) continue;
    ++strong;
    for (int side = 0; side < 2; ++side) {
      std::vector<double> l = node.lb, u = node.ub;
      c.b.close_other_part(side, u);
      const Relaxation r = solve_node(l, u);
      if (r.kind == Relaxation::Kind::solved || r.kind == Relaxation::Kind::infeasible) {
        GroupBranch::Solved& sc = c.b.child[side];
        sc.rel = std::make_shared<const Relaxation>(r);
        sc.lb = std::move(l);
        sc.ub = std::move(u);
      }
      Node probe;
      probe.branch_group = g;
      probe.direction = side == 0 ? -1 : 1;
      probe.fraction = side == 0 ? c.b.right : c.b.left;
      // An infeasible side records nothing (there is no bound to measure its gain by).
      if (r.kind == Relaxation::Kind::solved) record_pseudocost(probe, node_obj, r.objective);
    }
  }
  Cand* best = &cand.front();
  double best_score = -1.0;
  for (Cand& c : cand) {
    const double sc = product_score(gpc.mean(c.b.g, -1) * c.b.right, gpc.mean(c.b.g, 1) * c.b.left);
    if (sc > best_score * (1.0 + 1e-12)) {
      best_score = sc;
      best = &c;
    }
  }
  out = std::move(best->b);
  if (score) *score = best_score;
  return true;
}

int BranchAndBound::Impl::choose_variable(const Eigen::VectorXd& x, const Node& node,
                                          double node_obj, double* score_out, bool outside_groups) {
  std::vector<std::pair<double, int>>& cand = var_cand;  // (fractionality, k)
  cand.clear();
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
