/// @file branch_and_bound.cpp
/// Branch-and-bound over one interior-point workspace whose nodes differ only in variable
/// bounds (the ECOS_BB design): the public API, and setup (validation, the reductions of
/// bnb_reduce.cpp and bnb_disagg.cpp, presolve, SOS1 groups, the relaxation workspace). The
/// search, the branching rules and the heuristics are in bnb_search.cpp, bnb_branching.cpp and
/// bnb_heuristics.cpp (bnb_impl.hpp); docs/miqp_bnb.md describes them.

#include "fmpc/miqp/branch_and_bound.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bnb_impl.hpp"
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::miqp {
using detail::Clock;
using detail::kIntegerBoundCap;
using detail::seconds_since;

BranchAndBound::BranchAndBound() : impl_(std::make_unique<Impl>()) {}
BranchAndBound::~BranchAndBound() = default;
BranchAndBound::BranchAndBound(BranchAndBound&&) noexcept = default;
BranchAndBound& BranchAndBound::operator=(BranchAndBound&&) noexcept = default;

void BranchAndBound::setup(const Problem& problem, const BnbSettings& settings) {
  problem.validate();
  if (!(settings.rel_gap >= 0.0)) refuse("BnbSettings::rel_gap", "a value >= 0", settings.rel_gap);
  if (!(settings.abs_gap >= 0.0)) refuse("BnbSettings::abs_gap", "a value >= 0", settings.abs_gap);
  if (!(settings.gap_floor >= 0.0) || !std::isfinite(settings.gap_floor))
    refuse("BnbSettings::gap_floor", "a finite value >= 0", settings.gap_floor);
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
  d->pc.reset(ints.size());
  d->gpc.reset(d->sos1.size());
  if (!d->res.presolve.infeasible) {
    Problem relax = d->prob;
    relax.lb = d->lb;
    relax.ub = d->ub;
    relax.integer_vars.clear();
    relax.sos1_groups.clear();
    IpmSettings s = d->set.ipm;
    if (settings.time_limit_s > 0.0) s.time_limit_s = settings.time_limit_s;
    // A B&B set up again (an MPC controller's, every tick): the previous relaxation workspace
    // keeps its sparse symbolic analysis for a KKT matrix of the same pattern.
    if (impl_) d->ipm = std::move(impl_->ipm);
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

void BranchAndBound::add_candidate(const Eigen::Ref<const Eigen::VectorXd>& x) {
  Impl& d = *impl_;
  if (!d.ready)
    throw std::invalid_argument("BranchAndBound::add_candidate: expected setup() first, got none");
  if (x.size() != d.red.n_original)
    refuse("x", "size " + std::to_string(d.red.n_original), static_cast<double>(x.size()));
  if (!x.allFinite()) refuse("x", "finite entries", NAN);
  d.candidate = x;
  d.has_candidate = true;
}

const BnbResult& BranchAndBound::result() const { return impl_->res; }

const BnbResult& BranchAndBound::solve() {
  if (!impl_->ready)
    throw std::invalid_argument("BranchAndBound::solve: expected setup() first, got none");
  return impl_->search();
}

BnbResult solve_bnb(const Problem& problem, const BnbSettings& settings,
                    const Eigen::VectorXd* incumbent) {
  BranchAndBound b;
  b.setup(problem, settings);
  if (incumbent != nullptr) b.set_incumbent(*incumbent);
  return b.solve();
}

}  // namespace fmpc::miqp
