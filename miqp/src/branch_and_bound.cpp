/// @file branch_and_bound.cpp
/// Branch-and-bound over one interior-point workspace whose nodes differ only in variable
/// bounds (the ECOS_BB design). See docs/miqp_bnb.md for the search, the presolve and the
/// pseudocost rules.

#include "fmpc/miqp/branch_and_bound.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <queue>
#include <sstream>
#include <stdexcept>

#include "bnb_disagg.hpp"
#include "bnb_propagate.hpp"
#include "bnb_reduce.hpp"

namespace fmpc::miqp {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Integer variables without a finite bound get this one so the relaxation's row pattern is
/// fixed at setup (nodes only move bounds). Reported by presolve when used.
constexpr double kIntegerBoundCap = 1e7;
/// Scaled row violation up to which a candidate is accepted without re-optimizing it.
constexpr double kDirectAcceptViolation = 1e-7;
/// Tolerance of the second attempt at a directly solved leaf whose first solve failed.
constexpr double kLeafRetryTolerance = 1e-7;
/// Sweeps of bound propagation per node (and per SOS1 probe).
constexpr int kPropagationPasses = 4;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

[[noreturn]] void refuse(const std::string& field, const std::string& expected, double got) {
  std::ostringstream os;
  os << field << ": expected " << expected << ", got " << got;
  throw std::invalid_argument(os.str());
}

struct Relaxation {
  /// cutoff: stopped early with a dual bound (objective) at which the node is pruned.
  enum class Kind { solved, infeasible, unbounded, failed, cutoff } kind = Kind::failed;
  double objective = kInf;
  Eigen::VectorXd x;
};

/// One open node: bounds of the integer variables (in the order of Impl::ints) and the lower
/// bound inherited from its parent's relaxation.
struct Node {
  long id = 0;
  int depth = 0;
  double bound = -kInf;
  std::vector<double> lb, ub;
  // Pseudocost bookkeeping: the branching that created this node.
  int branch_int = -1;    // index into ints, -1 for SOS1 / root
  int branch_group = -1;  // SOS1 group of the branching, -1 for a variable / root
  int direction = 0;      // -1 down (left part of a group), +1 up (right part)
  double fraction = 0.0;  // distance the branching moved the variable (group: mass removed)
  /// The node's relaxation when strong branching solved it already (bounds propagated).
  std::shared_ptr<const Relaxation> pre;
};

/// Pseudocost of entry k of a table: its mean gain; uninitialized, the average over the
/// initialized entries, or 1.
double average_gain(const std::vector<double>& sum, const std::vector<int>& count, int k) {
  if (count[k] > 0) return sum[k] / count[k];
  double s = 0.0;
  int c = 0;
  for (std::size_t i = 0; i < sum.size(); ++i)
    if (count[i] > 0) {
      s += sum[i] / count[i];
      ++c;
    }
  return c > 0 ? s / c : 1.0;
}

/// Product rule of reliability branching (Achterberg, Koch & Martin 2005): predicted gains of
/// the two children, each floored so that one zero side does not hide the other.
double product_score(double down, double up) { return std::max(down, 1e-6) * std::max(up, 1e-6); }

struct NodeOrder {
  bool operator()(const Node& a, const Node& b) const {
    if (a.bound != b.bound) return a.bound > b.bound;  // smallest bound first
    return a.id > b.id;                                // then oldest: deterministic
  }
};

}  // namespace

struct BranchAndBound::Impl {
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

  std::vector<double> pc_sum[2];
  std::vector<int> pc_count[2];
  std::vector<double> gpc_sum[2];  // SOS1 group pseudocosts: [0] left child, [1] right child
  std::vector<int> gpc_count[2];

  Eigen::VectorXd inc_x;
  double inc_obj = kInf;
  BnbResult res;
  Clock::time_point t0;
  bool time_up = false;

  // ------------------------------------------------------------------ presolve
  void presolve();
  void detect_sos1();

  // ------------------------------------------------------------------ relaxations
  /// Propagates the node's bounds (fixings found are written back to nlb/nub so children
  /// inherit them), then solves its relaxation.
  /// `cutoff`: objective at which the node would be pruned (the IPM may stop once a dual
  /// bound exceeds it); +inf for solves whose solution is needed (strong branching).
  Relaxation solve_node(std::vector<double>& nlb, std::vector<double>& nub, double cutoff = kInf);
  /// The relaxation value from which a node is pruned by the current incumbent (gap_closed).
  double cutoff_value() const {
    if (!std::isfinite(inc_obj)) return kInf;
    return inc_obj -
           std::max(set.abs_gap, set.rel_gap * std::max(1.0, std::abs(inc_obj - r_original)));
  }
  /// Propagation and SOS1 probing on full bounds; false when infeasible.
  bool propagate_bounds(std::vector<double>& l, std::vector<double>& u) const {
    if (!set.presolve) return true;
    if (!prop.propagate(l, u, kPropagationPasses)) return false;
    if (!sos1_vars.empty() && !prop.probe_sos1(l, u, sos1_vars, kPropagationPasses)) return false;
    return prop.propagate(l, u, kPropagationPasses);
  }
  /// `status` (optional) receives the outcome of the continuous solve (solved when the
  /// candidate was accepted without one, primal_infeasible when the assignment has none) and
  /// `bound` the smaller of its primal and dual objectives (+inf when infeasible).
  std::optional<std::pair<double, Eigen::VectorXd>> evaluate_assignment(
      const Eigen::VectorXd& x_int_full, Status* status = nullptr, double* bound = nullptr);
  void try_incumbent(const Eigen::VectorXd& x);
  /// Takes an evaluated feasible point as the incumbent when it improves on it.
  void accept_incumbent(double objective, const Eigen::VectorXd& x);
  bool out_of_time() {
    if (set.time_limit_s > 0.0 && seconds_since(t0) >= set.time_limit_s) time_up = true;
    return time_up;
  }
  double gap_of(double lower) const {
    if (!std::isfinite(inc_obj)) return kInf;
    return (inc_obj - lower) / std::max(1.0, std::abs(inc_obj - r_original));
  }
  /// The gap is closed once the lower bound reaches cutoff_value(): upper - lower <= abs_gap
  /// or (upper - lower) / max(1, |upper - r|) <= rel_gap.
  bool gap_closed(double lower) const { return std::isfinite(inc_obj) && lower >= cutoff_value(); }
  /// A node whose bound cannot beat the incumbent by more than the gap tolerances is pruned.
  bool prunable(double bound) const { return gap_closed(bound); }
  double fractionality(double v) const { return std::abs(v - std::round(v)); }
  /// A branching on an SOS1 group: its free members `grp` at the node, split into a left part
  /// [0, split] and the rest, the relaxation's mass on each part, and what strong branching
  /// solved of the two children (index 0 left, 1 right): the relaxation (null when not solved)
  /// and the bounds it was solved on.
  struct GroupBranch {
    int g = -1;
    std::vector<int> grp;
    std::size_t split = 0;
    double left = 0.0, right = 0.0;
    struct Solved {
      std::shared_ptr<const Relaxation> rel;
      std::vector<double> lb, ub;
    } child[2];
    /// Fixes to zero, in `ub`, the members outside child `side`'s part.
    void close_other_part(int side, std::vector<double>& ub) const {
      for (std::size_t i = 0; i < grp.size(); ++i)
        if ((side == 0) == (i > split)) ub[grp[i]] = 0.0;
    }
  };
  /// The SOS1 group to branch on (false for none), written to `out`. With
  /// BnbSettings::sos1_pseudocost the group whose two children are predicted to raise the bound
  /// most (product of group pseudocosts times the mass each child removes; strong branching
  /// until reliable), else the one with the most relaxation mass outside its largest member.
  /// `score` (optional) receives the chosen group's pseudocost score.
  bool choose_sos1(const Eigen::VectorXd& x, const Node& node, double node_obj, GroupBranch& out,
                   double* score = nullptr);
  /// Group g as a branching at the node (grp, split, masses); false when it is not a candidate
  /// (fewer than two free or nonzero members).
  bool sos1_split(int g, const Eigen::VectorXd& x, const Node& node, GroupBranch& out) const;
  double group_pseudocost(int g, int dir) const;
  /// Rounding heuristic: SOS1 groups (largest relaxation value first) set to their largest
  /// member that propagation accepts, then the other integers to their nearest value, each
  /// choice propagated. False when propagation rejects every choice of some group.
  bool round_with_propagation(const Eigen::VectorXd& x, const Node& node, Eigen::VectorXd& out);
  /// `outside_groups`: only integers outside the hulled SOS1 groups are candidates.
  int choose_variable(const Eigen::VectorXd& x, Node& node, double node_obj,
                      double* score = nullptr, bool outside_groups = false);
  double pseudocost(int k, int dir) const;
  void record_pseudocost(const Node& child, double parent_obj, double child_obj);
};

// ==================================================================== presolve

void BranchAndBound::Impl::presolve() {
  PresolveReport& rep = res.presolve;
  const int m = prob.num_rows();
  // Row-wise copy of the linear rows (zero and nonnegative cones) for propagation.
  Eigen::SparseMatrix<double, Eigen::RowMajor, int> R = prob.A;
  std::vector<int> kind(m, -1);  // 0 zero, 1 nonnegative, -1 conic
  int row = 0;
  for (const Cone& c : prob.cones) {
    for (int i = 0; i < c.dim; ++i)
      kind[row + i] = c.type == ConeType::zero ? 0 : (c.type == ConeType::nonnegative ? 1 : -1);
    row += c.dim;
  }
  // Which bounds may be tightened: integer variables always, continuous ones only where the
  // original bound is finite (so the relaxation's row pattern stays what the user gave).
  const Eigen::VectorXd lb0 = lb, ub0 = ub;
  auto may_tighten = [&](int j, bool upper) {
    return int_pos[j] >= 0 || std::isfinite(upper ? ub0[j] : lb0[j]);
  };
  auto log = [&rep](const std::string& s) {
    if (rep.log.size() < 200) rep.log.push_back(s);
  };

  // Bound propagation: for a row aᵀx ≤ β, a_j x_j ≤ β - min activity of the other terms.
  auto propagate_row = [&](int i, double sign) -> bool {  // returns change
    const double beta = sign * prob.b[i];
    double minact = 0.0;
    int ninf = 0, inf_j = -1;
    for (decltype(R)::InnerIterator it(R, i); it; ++it) {
      const double a = sign * it.value();
      const double bnd = a > 0 ? lb[it.col()] : ub[it.col()];
      if (!std::isfinite(bnd)) {
        ++ninf;
        inf_j = static_cast<int>(it.col());
      } else {
        minact += a * bnd;
      }
    }
    if (ninf > 1) return false;
    bool changed = false;
    for (decltype(R)::InnerIterator it(R, i); it; ++it) {
      const int j = static_cast<int>(it.col());
      const double a = sign * it.value();
      if (std::abs(a) < 1e-12) continue;
      double rest;
      if (ninf == 1) {
        if (j != inf_j) continue;
        rest = minact;
      } else {
        const double bnd = a > 0 ? lb[j] : ub[j];
        rest = minact - a * bnd;
      }
      const double limit = (beta - rest) / a;
      if (!std::isfinite(limit)) continue;
      if (a > 0) {
        double nu = limit;
        if (int_pos[j] >= 0) nu = std::floor(nu + 1e-9);
        if (nu < ub[j] - 1e-7 * std::max(1.0, std::abs(ub[j])) && may_tighten(j, true)) {
          ub[j] = nu;
          changed = true;
          ++rep.bounds_tightened;
        }
      } else {
        double nl = limit;
        if (int_pos[j] >= 0) nl = std::ceil(nl - 1e-9);
        if (nl > lb[j] + 1e-7 * std::max(1.0, std::abs(lb[j])) && may_tighten(j, false)) {
          lb[j] = nl;
          changed = true;
          ++rep.bounds_tightened;
        }
      }
      if (lb[j] > ub[j] + 1e-9 * std::max(1.0, std::abs(ub[j]))) rep.infeasible = true;
    }
    return changed;
  };
  for (int pass = 0; pass < 20 && !rep.infeasible; ++pass) {
    bool changed = false;
    for (int i = 0; i < m && !rep.infeasible; ++i) {
      if (kind[i] < 0) continue;
      changed |= propagate_row(i, 1.0);
      if (kind[i] == 0) changed |= propagate_row(i, -1.0);
    }
    if (!changed) break;
  }
  if (rep.infeasible) {
    log("bound propagation: a variable's bounds crossed: infeasible");
    return;
  }
  for (int j = 0; j < n; ++j) {
    if (lb[j] > ub[j]) lb[j] = ub[j];  // within round-off
    if (lb[j] != lb0[j] || ub[j] != ub0[j]) {
      std::ostringstream os;
      os << "x" << j << " bounds [" << lb0[j] << ", " << ub0[j] << "] -> [" << lb[j] << ", "
         << ub[j] << "]";
      log(os.str());
    }
  }

  // Big-M (coefficient) tightening on inequality rows aᵀx + a_k y ≤ β with y binary and U the
  // largest activity of the other terms: if a_k < 0 and U > β, a_k may rise to β - U (at y = 1
  // the row then reads aᵀx ≤ U, still redundant); if a_k > 0 and U < β, a_k and β both drop by
  // β - U (same row at y = 1, still redundant at y = 0).
  bool modified = false;
  for (int i = 0; i < m; ++i) {
    if (kind[i] != 1) continue;
    for (decltype(R)::InnerIterator it(R, i); it; ++it) {
      const int k = static_cast<int>(it.col());
      if (int_pos[k] < 0 || lb[k] != 0.0 || ub[k] != 1.0) continue;
      const double ak = it.value();
      double U = 0.0;
      bool finite = true;
      for (decltype(R)::InnerIterator jt(R, i); jt; ++jt) {
        if (jt.col() == k) continue;
        const double a = jt.value();
        const double bnd = a > 0 ? ub[jt.col()] : lb[jt.col()];
        if (!std::isfinite(bnd)) {
          finite = false;
          break;
        }
        U += a * bnd;
      }
      if (!finite) continue;
      const double beta = prob.b[i];
      const double slack = 1e-9 * std::max(1.0, std::abs(beta));
      if (ak < 0 && U > beta + slack && ak < beta - U - slack) {
        std::ostringstream os;
        os << "row " << i << ": coefficient of x" << k << " " << ak << " -> " << beta - U;
        log(os.str());
        it.valueRef() = beta - U;
        modified = true;
        ++rep.coefficients_tightened;
      } else if (ak > 0 && U < beta - slack && ak > beta - U + slack) {
        std::ostringstream os;
        os << "row " << i << ": coefficient of x" << k << " " << ak << " -> " << ak - (beta - U)
           << ", rhs " << beta << " -> " << U;
        log(os.str());
        it.valueRef() = ak - (beta - U);
        prob.b[i] = U;
        modified = true;
        ++rep.coefficients_tightened;
      }
    }
  }
  if (modified) {
    prob.A = R;  // back to CSC
    prob.A.makeCompressed();
  }
}

void BranchAndBound::Impl::detect_sos1() {
  for (const auto& g : prob.sos1_groups) {
    std::vector<int> grp;
    for (int v : g)
      if (int_pos[v] >= 0) grp.push_back(int_pos[v]);
    if (grp.size() >= 2) sos1.push_back(grp);
  }
  if (!set.detect_sos1) return;
  // Rows Σ c·y_i = c over binaries (zero cone, one coefficient value) are SOS1 groups.
  Eigen::SparseMatrix<double, Eigen::RowMajor, int> R = prob.A;
  int row = 0;
  for (const Cone& c : prob.cones) {
    if (c.type == ConeType::zero) {
      for (int i = row; i < row + c.dim; ++i) {
        std::vector<int> grp;
        double coef = 0.0;
        bool ok = true;
        for (decltype(R)::InnerIterator it(R, i); it; ++it) {
          const int j = static_cast<int>(it.col());
          if (int_pos[j] < 0 || lb[j] < 0.0 || ub[j] > 1.0) ok = false;
          if (coef == 0.0) coef = it.value();
          if (it.value() != coef) ok = false;
          grp.push_back(int_pos[j]);
        }
        if (!ok || grp.size() < 2 || coef == 0.0 || prob.b[i] != coef) continue;
        std::sort(grp.begin(), grp.end());
        if (std::find(sos1.begin(), sos1.end(), grp) == sos1.end()) {
          sos1.push_back(grp);
          ++res.presolve.sos1_groups_detected;
        }
      }
    }
    row += c.dim;
  }
}

// ==================================================================== relaxations

Relaxation BranchAndBound::Impl::solve_node(std::vector<double>& nlb, std::vector<double>& nub,
                                            double cutoff) {
  Relaxation out;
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
    return out;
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
  // Early termination (issue 3): a margin keeps the cutoff strictly inside the prune region.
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
  return out;
}

std::optional<std::pair<double, Eigen::VectorXd>> BranchAndBound::Impl::evaluate_assignment(
    const Eigen::VectorXd& x_in, Status* status, double* bound) {
  if (status) *status = Status::numerical_error;
  if (bound) *bound = -kInf;
  // Fix the integers at their rounded values and optimize the continuous part of the problem
  // with them substituted out (an exact, interior-rich problem instead of lb = ub rows).
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(n);
  for (int j : ints) {
    const double v = std::round(x_in[j]);
    if (v < lb[j] - 1e-9 || v > ub[j] + 1e-9) return std::nullopt;
    xi[j] = v;
  }
  {
    // A relaxation solution that is integral already is optimal for its integers: accept it
    // as it is (integers rounded) when it satisfies the rows, without another solve.
    Eigen::VectorXd xr = x_in;
    for (int j : ints) xr[j] = xi[j];
    if (prob.constraint_violation(xr).scaled <= kDirectAcceptViolation) {
      if (status) *status = Status::solved;
      return std::make_pair(prob.objective(xr), xr);
    }
  }
  std::vector<int> cont;
  for (int j = 0; j < n; ++j)
    if (int_pos[j] < 0) cont.push_back(j);
  Eigen::VectorXd x = xi;
  if (!cont.empty()) {
    const int nc = static_cast<int>(cont.size());
    SparseMatrix S(n, nc);  // selection of the continuous columns
    std::vector<Triplet> t;
    for (int c = 0; c < nc; ++c) t.emplace_back(cont[c], c, 1.0);
    S.setFromTriplets(t.begin(), t.end());
    Problem p;
    p.P = S.transpose() * prob.P * S;
    const Eigen::VectorXd Pxi = prob.P * xi;
    p.q = S.transpose() * (prob.q + Pxi);
    p.r = prob.r + prob.q.dot(xi) + 0.5 * xi.dot(Pxi);
    p.A = prob.A * S;
    p.b = prob.b - prob.A * xi;
    p.cones = prob.cones;
    p.lb = S.transpose() * lb;
    p.ub = S.transpose() * ub;
    IpmSettings s = set.ipm;
    s.time_limit_s = 0.0;
    Result r = solve_ipm(p, s);
    ++res.relaxations;
    if (!has_solution(r.status) && r.status != Status::primal_infeasible &&
        r.status != Status::dual_infeasible) {
      // A nearly degenerate continuous part (clay0204h: a rectangle that just fits its
      // circle) can defeat the search's settings (1e-8, no refinement): one retry at 1e-7 with
      // iterative refinement (that leaf: numerical_error -> solved, objective 9460 as Ipopt).
      s.eps_abs = s.eps_rel = kLeafRetryTolerance;
      s.max_refinement_steps = IpmSettings{}.max_refinement_steps;
      r = solve_ipm(p, s);
      ++res.relaxations;
    }
    if (status) *status = r.status;
    if (bound)
      *bound = r.status == Status::primal_infeasible
                   ? kInf
                   : std::min(r.info.objective, r.info.dual_objective);
    if (!has_solution(r.status)) return std::nullopt;
    for (int c = 0; c < nc; ++c) x[cont[c]] = r.x[c];
  }
  const Problem::Violation v = prob.constraint_violation(x);
  if (v.scaled > 1e-6) return std::nullopt;
  return std::make_pair(prob.objective(x), x);
}

void BranchAndBound::Impl::try_incumbent(const Eigen::VectorXd& x) {
  if (const auto e = evaluate_assignment(x)) accept_incumbent(e->first, e->second);
}

void BranchAndBound::Impl::accept_incumbent(double objective, const Eigen::VectorXd& x) {
  if (objective >= inc_obj) return;
  inc_obj = objective;
  inc_x = x;
  ++res.incumbent_updates;
  if (set.verbose)
    std::cerr << "bnb: incumbent " << inc_obj << " after " << res.nodes << " nodes\n";
}

// ==================================================================== branching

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

double BranchAndBound::Impl::group_pseudocost(int g, int dir) const {
  const int d = dir > 0 ? 1 : 0;
  return average_gain(gpc_sum[d], gpc_count[d], g);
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
    if (gpc_count[0][g] >= set.sos1_reliability && gpc_count[1][g] >= set.sos1_reliability)
      continue;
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
    const double sc = product_score(group_pseudocost(c.b.g, -1) * c.b.right,
                                    group_pseudocost(c.b.g, 1) * c.b.left);
    if (sc > best_score * (1.0 + 1e-12)) {
      best_score = sc;
      best = &c;
    }
  }
  out = std::move(best->b);
  if (score) *score = best_score;
  return true;
}

bool BranchAndBound::Impl::round_with_propagation(const Eigen::VectorXd& x, const Node& node,
                                                  Eigen::VectorXd& out) {
  std::vector<double> l(lb.data(), lb.data() + n), u(ub.data(), ub.data() + n);
  for (std::size_t k = 0; k < ints.size(); ++k) {
    l[ints[k]] = node.lb[k];
    u[ints[k]] = node.ub[k];
  }
  if (!propagate_bounds(l, u)) {
    if (set.verbose) std::cerr << "bnb: rounding: node bounds do not propagate\n";
    return false;
  }
  auto value = [&](int var) { return std::clamp(x[var], l[var], u[var]); };
  std::vector<std::pair<double, int>> order;  // (largest member value, group)
  for (std::size_t g = 0; g < sos1_vars.size(); ++g) {
    double mx = -kInf;
    for (int v : sos1_vars[g]) mx = std::max(mx, value(v));
    order.emplace_back(-mx, static_cast<int>(g));
  }
  std::stable_sort(order.begin(), order.end());
  std::vector<double> l2, u2;
  for (const auto& [neg, g] : order) {
    std::vector<std::pair<double, int>> members;
    for (int v : sos1_vars[g])
      if (u[v] > 0.5) members.emplace_back(-value(v), v);
    std::stable_sort(members.begin(), members.end());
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

double BranchAndBound::Impl::pseudocost(int k, int dir) const {
  const int d = dir > 0 ? 1 : 0;
  return average_gain(pc_sum[d], pc_count[d], k);
}

void BranchAndBound::Impl::record_pseudocost(const Node& child, double parent_obj,
                                             double child_obj) {
  if (child.fraction <= 0.0 || !std::isfinite(child_obj)) return;
  const int d = child.direction > 0 ? 1 : 0;
  if (child.branch_group >= 0) {
    gpc_sum[d][child.branch_group] += std::max(0.0, child_obj - parent_obj) / child.fraction;
    ++gpc_count[d][child.branch_group];
    return;
  }
  if (child.branch_int < 0) return;
  pc_sum[d][child.branch_int] += std::max(0.0, child_obj - parent_obj) / child.fraction;
  ++pc_count[d][child.branch_int];
}

int BranchAndBound::Impl::choose_variable(const Eigen::VectorXd& x, Node& node, double node_obj,
                                          double* score_out, bool outside_groups) {
  std::vector<std::pair<double, int>> cand;  // (fractionality, k)
  for (std::size_t k = 0; k < ints.size(); ++k) {
    if (outside_groups && in_group[k]) continue;
    const double f = fractionality(x[ints[k]]);
    if (f > set.integrality_tol && node.lb[k] < node.ub[k])
      cand.emplace_back(f, static_cast<int>(k));
  }
  if (cand.empty()) return -1;
  std::stable_sort(cand.begin(), cand.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  if (set.branching == Branching::most_fractional) return cand.front().second;

  // Reliability branching: strong-branch the most fractional unreliable candidates.
  int strong = 0;
  for (const auto& [f, k] : cand) {
    if (strong >= set.strong_branching_candidates || out_of_time()) break;
    if (pc_count[0][k] >= set.reliability && pc_count[1][k] >= set.reliability) continue;
    ++strong;
    const double v = x[ints[k]];
    for (int dir : {-1, 1}) {
      std::vector<double> l = node.lb, u = node.ub;
      if (dir < 0)
        u[k] = std::floor(v);
      else
        l[k] = std::ceil(v);
      const Relaxation r = solve_node(l, u);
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
    const double score = product_score(pseudocost(k, -1) * (v - std::floor(v)),
                                       pseudocost(k, 1) * (std::ceil(v) - v));
    if (score > best_score * (1.0 + 1e-12)) {
      best_score = score;
      best = k;
    }
  }
  if (score_out) *score_out = best_score;
  return best;
}

// ==================================================================== public API

BranchAndBound::BranchAndBound() : impl_(std::make_unique<Impl>()) {}
BranchAndBound::~BranchAndBound() = default;
BranchAndBound::BranchAndBound(BranchAndBound&&) noexcept = default;
BranchAndBound& BranchAndBound::operator=(BranchAndBound&&) noexcept = default;

void BranchAndBound::setup(const Problem& problem, const BnbSettings& settings) {
  problem.validate();
  if (!(settings.rel_gap >= 0.0)) refuse("BnbSettings::rel_gap", "a value >= 0", settings.rel_gap);
  if (!(settings.abs_gap >= 0.0)) refuse("BnbSettings::abs_gap", "a value >= 0", settings.abs_gap);
  if (!(settings.integrality_tol > 0.0 && settings.integrality_tol < 0.5))
    refuse("BnbSettings::integrality_tol", "a value in (0, 0.5)", settings.integrality_tol);
  if (settings.node_limit < 1) refuse("BnbSettings::node_limit", "at least 1", settings.node_limit);
  if (std::isnan(settings.time_limit_s)) refuse("BnbSettings::time_limit_s", "a number", NAN);
  if (settings.dive_depth < 0)
    refuse("BnbSettings::dive_depth", "a value >= 0", settings.dive_depth);
  if (settings.reliability < 0)
    refuse("BnbSettings::reliability", "a value >= 0", settings.reliability);
  if (settings.sos1_reliability < 0)
    refuse("BnbSettings::sos1_reliability", "a value >= 0", settings.sos1_reliability);

  auto d = std::make_unique<Impl>();
  d->t0 = Clock::now();
  d->set = settings;
  // The sparse KKT path is several times faster than the dense one even on the smallest
  // relaxations measured (19 variables, 76 rows: 0.68 ms against 2.6 ms per solve), so
  // "automatic" means sparse for the node relaxations.
  if (d->set.ipm.kkt == KktBackend::automatic) d->set.ipm.kkt = KktBackend::sparse;
  d->r_original = problem.r;
  d->red = detail::reduce_problem(problem, d->set.hull_disjunctions);
  d->prob = d->red.reduced;
  d->res.presolve.epigraphs_removed = d->red.epigraphs_removed;
  d->res.presolve.singleton_rows_removed = d->red.singleton_rows_removed;
  d->res.presolve.families_merged = d->red.families_merged;
  d->res.presolve.disjunctions_hulled = d->red.disjunctions_hulled;
  d->res.presolve.log = d->red.log;
  if (d->red.infeasible) d->res.presolve.infeasible = true;
  {
    std::vector<char> is_int(d->prob.num_vars(), 0);
    for (int j : d->prob.integer_vars) is_int[j] = 1;
    if (settings.presolve && settings.disaggregate && !d->res.presolve.infeasible) {
      d->disagg = detail::disaggregate_shared_epigraphs(d->prob, is_int);
    } else {
      d->disagg.n_before = d->prob.num_vars();
    }
    d->res.presolve.epigraphs_disaggregated = d->disagg.shared;
    d->res.presolve.perspectives = d->disagg.perspectives;
    for (const std::string& s : d->disagg.log) d->res.presolve.log.push_back(s);
  }
  d->n = d->prob.num_vars();
  const int n = d->n;
  d->lb = d->prob.lb;
  d->ub = d->prob.ub;
  d->int_pos.assign(n, -1);
  std::vector<int> ints = d->prob.integer_vars;
  std::sort(ints.begin(), ints.end());
  ints.erase(std::unique(ints.begin(), ints.end()), ints.end());
  d->ints = ints;
  for (std::size_t k = 0; k < ints.size(); ++k) d->int_pos[ints[k]] = static_cast<int>(k);
  for (int j : ints) {  // integers live on integer bounds
    d->lb[j] = std::ceil(d->lb[j] - 1e-9);
    d->ub[j] = std::floor(d->ub[j] + 1e-9);
  }
  if (settings.presolve && !d->res.presolve.infeasible) d->presolve();
  for (int j : ints) {
    if (!std::isfinite(d->lb[j])) d->lb[j] = -kIntegerBoundCap;
    if (!std::isfinite(d->ub[j])) d->ub[j] = kIntegerBoundCap;
  }
  d->detect_sos1();
  for (const auto& g : d->sos1) {
    std::vector<int> vars;
    for (int k : g) vars.push_back(ints[k]);
    d->sos1_vars.push_back(vars);
  }
  // Groups that are hulled disjunctions take the order of their intervals and are bisected.
  d->sos1_bisect.assign(d->sos1.size(), 0);
  for (const detail::Reduction::Hull& h : d->red.hulls) {
    std::vector<int> key = h.z_r;
    std::sort(key.begin(), key.end());
    for (std::size_t g = 0; g < d->sos1.size(); ++g) {
      std::vector<int> vars = d->sos1_vars[g];
      std::sort(vars.begin(), vars.end());
      if (vars != key) continue;
      d->sos1_vars[g] = h.z_r;
      for (std::size_t i = 0; i < h.z_r.size(); ++i) d->sos1[g][i] = d->int_pos[h.z_r[i]];
      d->sos1_bisect[g] = 1;
    }
  }
  // Members of hulled groups are branched only through their group (bisection in interval
  // order); every other integer may compete with the groups (BnbSettings::sos1_compete).
  d->in_group.assign(ints.size(), 0);
  for (std::size_t g = 0; g < d->sos1.size(); ++g)
    if (d->sos1_bisect[g])
      for (int k : d->sos1[g]) d->in_group[k] = 1;
  d->any_outside_groups = std::find(d->in_group.begin(), d->in_group.end(), 0) != d->in_group.end();
  if (settings.presolve && !d->res.presolve.infeasible) {
    // Root propagation with SOS1 probing: may give continuous variables finite bounds (the
    // yaw of a piecewise sin/cos, say), which then become rows of the relaxation.
    std::vector<char> is_int(n, 0);
    for (int j : ints) is_int[j] = 1;
    d->prop.setup(d->prob, is_int);
    std::vector<double> l(d->lb.data(), d->lb.data() + n), u(d->ub.data(), d->ub.data() + n);
    if (!d->propagate_bounds(l, u)) {
      d->res.presolve.infeasible = true;
      d->res.presolve.log.push_back("root propagation with SOS1 probing: infeasible");
    } else {
      for (int j = 0; j < n; ++j) {
        // A continuous variable unbounded on a side stays so in the relaxation: the bound
        // propagation derives there serves the propagation (fixings) only. Measured: handing
        // such bounds to the relaxation turned robust_30_0 from 158 into 571 nodes.
        if (!is_int[j]) {
          if (!std::isfinite(d->lb[j])) l[j] = d->lb[j];
          if (!std::isfinite(d->ub[j])) u[j] = d->ub[j];
        }
        if (l[j] != d->lb[j] || u[j] != d->ub[j]) ++d->res.presolve.bounds_tightened;
        d->lb[j] = l[j];
        d->ub[j] = u[j];
      }
    }
  }
  d->ipm_l.resize(n);
  d->ipm_u.resize(n);
  for (int dir = 0; dir < 2; ++dir) {
    d->pc_sum[dir].assign(ints.size(), 0.0);
    d->pc_count[dir].assign(ints.size(), 0);
    d->gpc_sum[dir].assign(d->sos1.size(), 0.0);
    d->gpc_count[dir].assign(d->sos1.size(), 0);
  }
  if (!d->res.presolve.infeasible) {
    Problem relax = d->prob;
    relax.lb = d->lb;
    relax.ub = d->ub;
    relax.integer_vars.clear();
    relax.sos1_groups.clear();
    IpmSettings s = d->set.ipm;
    if (settings.time_limit_s > 0.0) s.time_limit_s = settings.time_limit_s;
    d->ipm.setup(relax, s);
  }
  d->ready = true;
  d->res.solve_time_s = seconds_since(d->t0);
  impl_ = std::move(d);
}

bool BranchAndBound::set_incumbent(const Eigen::Ref<const Eigen::VectorXd>& x) {
  Impl& d = *impl_;
  if (!d.ready)
    throw std::invalid_argument("BranchAndBound::set_incumbent: expected setup() first, got none");
  if (x.size() != d.red.n_original)
    refuse("x", "size " + std::to_string(d.red.n_original), static_cast<double>(x.size()));
  if (!x.allFinite()) refuse("x", "finite entries", NAN);
  if (d.res.presolve.infeasible) return false;
  const double before = d.inc_obj;
  d.try_incumbent(d.disagg.extend(d.red.restrict(x)));
  return d.inc_obj < before;
}

const BnbResult& BranchAndBound::result() const { return impl_->res; }

const BnbResult& BranchAndBound::solve() {
  Impl& d = *impl_;
  if (!d.ready)
    throw std::invalid_argument("BranchAndBound::solve: expected setup() first, got none");
  const auto t_start = Clock::now();
  d.t0 = t_start;
  d.time_up = false;
  BnbResult& res = d.res;
  res.nodes = 0;
  auto finish = [&](MipStatus st, double lower) -> const BnbResult& {
    res.status = st;
    res.x = d.inc_x.size() > 0 ? d.red.postsolve(d.disagg.restore(d.inc_x)) : Eigen::VectorXd();
    res.objective = d.inc_obj;
    res.best_bound = std::isfinite(d.inc_obj) ? std::min(lower, d.inc_obj) : lower;
    res.gap = std::isfinite(d.inc_obj) ? std::max(0.0, d.gap_of(res.best_bound)) : kInf;
    res.solve_time_s = seconds_since(t_start);
    return res;
  };
  if (res.presolve.infeasible) return finish(MipStatus::infeasible, kInf);

  const std::size_t ni = d.ints.size();
  std::priority_queue<Node, std::vector<Node>, NodeOrder> open;
  long next_id = 0;
  Node root;
  root.id = next_id++;
  root.lb.resize(ni);
  root.ub.resize(ni);
  for (std::size_t k = 0; k < ni; ++k) {
    root.lb[k] = d.lb[d.ints[k]];
    root.ub[k] = d.ub[d.ints[k]];
  }
  double pruned_min = kInf;  // smallest bound among nodes pruned by the gap (not infeasible)
  bool unresolved = false;   // a node whose relaxation failed and could not be branched
  bool first = true;
  std::optional<Node> dive;  // the child processed next without going back to the queue
  int dive_left = 0;
  open.push(root);

  while (!open.empty() || dive) {
    if (d.out_of_time()) break;
    if (res.nodes >= d.set.node_limit) break;
    Node node;
    if (dive) {
      node = std::move(*dive);
      dive.reset();
    } else {
      node = open.top();
      open.pop();
      dive_left = d.set.dive_depth;
    }
    if (d.prunable(node.bound)) {
      pruned_min = std::min(pruned_min, node.bound);
      continue;
    }
    ++res.nodes;
    const Relaxation rel = node.pre ? *node.pre : d.solve_node(node.lb, node.ub, d.cutoff_value());
    if (rel.kind == Relaxation::Kind::cutoff) {
      pruned_min = std::min(pruned_min, std::max(rel.objective, node.bound));
      continue;
    }
    if (rel.kind == Relaxation::Kind::unbounded) {
      // Integer bounds are finite: an unbounded relaxation means an unbounded continuous ray.
      return finish(MipStatus::unbounded, -kInf);
    }
    if (rel.kind == Relaxation::Kind::infeasible) {
      if (first) return finish(MipStatus::infeasible, kInf);
      continue;
    }
    double node_obj = rel.objective;
    Eigen::VectorXd x = rel.x;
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
        // Solve that directly (integers substituted out, a fresh workspace) before giving up:
        // its optimum is then known exactly, or it is proven infeasible.
        Eigen::VectorXd xl = Eigen::VectorXd::Zero(d.n);
        for (std::size_t i = 0; i < ni; ++i) xl[d.ints[i]] = node.lb[i];
        Status leaf = Status::numerical_error;
        double leaf_bound = -kInf;
        const auto e = d.evaluate_assignment(xl, &leaf, &leaf_bound);
        if (e) {
          ++res.leaves_solved_directly;
          d.accept_incumbent(e->first, e->second);
          continue;
        }
        if (leaf == Status::primal_infeasible) {
          ++res.leaves_solved_directly;
          continue;
        }
        // Solved only to the reduced tolerances (its point violates the rows by more than
        // 1e-6): still prunable when its bound clears the incumbent by far more than the
        // reduced tolerances (IpmSettings::reduced_eps_rel) could move it.
        const double slack =
            10.0 * (d.set.ipm.reduced_eps_abs +
                    d.set.ipm.reduced_eps_rel * std::max(1.0, std::abs(leaf_bound)));
        if (has_solution(leaf) && std::isfinite(leaf_bound) &&
            leaf_bound - slack > d.cutoff_value()) {
          ++res.leaves_solved_directly;
          pruned_min = std::min(pruned_min, leaf_bound - slack);
          continue;
        }
        if (d.set.verbose)
          std::cerr << "bnb: leaf unresolved (direct solve: " << to_string(leaf) << ", bound "
                    << leaf_bound << ", incumbent " << d.inc_obj << ")\n";
        unresolved = true;
        continue;
      }
      x = Eigen::VectorXd::Zero(d.n);
      x[d.ints[k]] = 0.5 * (node.lb[k] + node.ub[k]) + 0.25;
      if (std::floor(x[d.ints[k]]) == x[d.ints[k]]) x[d.ints[k]] += 0.5;
    } else {
      d.record_pseudocost(node, node.bound, node_obj);
      node_obj = std::max(node_obj, node.bound);
      if (d.prunable(node_obj)) {
        pruned_min = std::min(pruned_min, node_obj);
        continue;
      }
    }
    if (d.set.verbose) {
      int fixed = 0;
      for (std::size_t k = 0; k < ni; ++k) fixed += node.lb[k] == node.ub[k] ? 1 : 0;
      std::cerr << "node " << res.nodes << " depth " << node.depth << " bound " << node.bound
                << " obj " << node_obj << " inc " << d.inc_obj << " fixed " << fixed << "/" << ni
                << " iters " << d.ipm.result().info.iterations << "\n";
    }
    if (rel.kind == Relaxation::Kind::solved && d.set.rounding_heuristic &&
        (first || (!std::isfinite(d.inc_obj) && res.nodes % 16 == 0))) {
      // Rounding with propagation: at the root, and every 16 nodes while there is no incumbent.
      Eigen::VectorXd xr;
      if (d.round_with_propagation(x, node, xr)) d.try_incumbent(xr);
    }
    if (rel.kind == Relaxation::Kind::solved && d.set.rounding_heuristic && first &&
        !d.red.hulls.empty()) {
      // Rounding guided by the yaw: each hulled disjunction to the member whose interval holds
      // θ (20 five-step footstep instances of seed 1: 1083 -> 891 nodes in total).
      Eigen::VectorXd xr = x;
      if (d.red.round_disjunctions(xr)) d.try_incumbent(xr);
    }
    first = false;

    // Integral? Then it is a candidate incumbent.
    bool integral = rel.kind == Relaxation::Kind::solved;
    if (integral)
      for (std::size_t k = 0; k < ni; ++k)
        if (d.fractionality(x[d.ints[k]]) > d.set.integrality_tol) {
          integral = false;
          break;
        }
    if (integral) {
      d.try_incumbent(x);
      continue;
    }

    // Branch: SOS1 groups first, then single variables.
    Node down, up;
    down.depth = up.depth = node.depth + 1;
    down.bound = up.bound = node_obj;
    down.lb = up.lb = node.lb;
    down.ub = up.ub = node.ub;
    bool prefer_up = false;
    Impl::GroupBranch gb;
    double group_score = 0.0, var_score = 0.0;
    bool by_group = d.set.sos1_branching && d.choose_sos1(x, node, node_obj, gb, &group_score);
    int kvar = -2;  // not chosen yet
    if (by_group && d.set.sos1_compete && d.any_outside_groups && d.set.sos1_pseudocost &&
        d.set.branching == Branching::pseudocost) {
      // Integers outside the hulled groups compete with the chosen group by pseudocost score
      // (sssd and clay: single assignment binaries against their groups' splits).
      kvar = d.choose_variable(x, node, node_obj, &var_score, true);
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
      // (+inf when infeasible: dropped below), its relaxation is not solved again, and its
      // pseudocost is recorded already (fraction 0).
      for (int side = 0; side < 2; ++side) {
        Impl::GroupBranch::Solved& sc = gb.child[side];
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
      const int k = kvar >= -1 ? kvar : d.choose_variable(x, node, node_obj);
      if (k < 0) {  // every fractional variable is fixed: numerical trouble
        unresolved = true;
        continue;
      }
      const double v = x[d.ints[k]];
      down.ub[k] = std::floor(v);
      up.lb[k] = std::ceil(v);
      down.branch_int = up.branch_int = k;
      down.direction = -1;
      up.direction = 1;
      down.fraction = v - std::floor(v);
      up.fraction = std::ceil(v) - v;
      prefer_up = v - std::floor(v) >= 0.5;
    }
    down.id = next_id++;
    up.id = next_id++;
    Node& first_child = prefer_up ? up : down;
    Node& second_child = prefer_up ? down : up;
    // (A child that strong branching found infeasible has bound +inf: it is dropped.)
    if (second_child.bound < kInf) open.push(second_child);
    if (first_child.bound == kInf) continue;
    // Without an incumbent the dive goes on to a leaf (depth first until the first solution).
    if (dive_left > 0 || !std::isfinite(d.inc_obj)) {
      --dive_left;
      dive = std::move(first_child);
    } else {
      open.push(first_child);
    }
  }

  double lower = open.empty() ? kInf : open.top().bound;
  if (dive) lower = std::min(lower, dive->bound);
  const bool exhausted = open.empty() && !dive;
  lower = std::min(lower, pruned_min);
  if (exhausted || d.gap_closed(lower)) {
    if (unresolved) return finish(MipStatus::numerical_error, std::min(lower, d.inc_obj));
    if (!std::isfinite(d.inc_obj)) return finish(MipStatus::infeasible, kInf);
    return finish(MipStatus::optimal, lower);
  }
  if (d.time_up)
    return finish(std::isfinite(d.inc_obj) ? MipStatus::time_limit_with_solution
                                           : MipStatus::time_limit_no_solution,
                  lower);
  return finish(MipStatus::node_limit, lower);
}

BnbResult solve_bnb(const Problem& problem, const BnbSettings& settings,
                    const Eigen::VectorXd* incumbent) {
  BranchAndBound b;
  b.setup(problem, settings);
  if (incumbent != nullptr) b.set_incumbent(*incumbent);
  return b.solve();
}

}  // namespace fmpc::miqp
