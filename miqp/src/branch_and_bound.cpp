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

  // One Impl lives as long as the object (a moved-from object gets a new one): every setup
  // resets it to the state a fresh one would have and keeps the capacity of its buffers, so
  // that an MPC controller setting up the same pattern every tick reuses them.
  if (!impl_) impl_ = std::make_unique<Impl>();
  impl_->setup(problem, settings);
}

void BranchAndBound::Impl::reset(const BnbSettings& settings) {
  ready = false;
  t0 = Clock::now();
  set = settings;
  // The search state a fresh Impl starts from (search() resets its own counters).
  // No incumbent (inc_x empty); its storage waits in inc_spare for the next one.
  if (inc_x.size() > 0) inc_x.swap(inc_spare);
  inc_x.resize(0);
  inc_obj = detail::kInf;
  has_candidate = false;
  time_up = false;
  std::vector<std::string> log = std::move(res.presolve.log);
  log.clear();
  // The result's point starts empty; its storage waits in res_x_spare for finish().
  if (res.x.size() > 0) res.x.swap(res_x_spare);
  res.x.resize(0);
  res = BnbResult{};
  res.presolve.log = std::move(log);
  // sos1 keeps the last setup's groups (nothing reads them before detect_sos1 rewrites them
  // in place and drops the slots it did not use).
}

void BranchAndBound::Impl::setup(const Problem& problem, const BnbSettings& settings) {
  using detail::enter_stage;
  using detail::SetupStage;
  enter_stage(SetupStage::own);
  reset(settings);
  // The sparse KKT path is several times faster than the dense one even on the smallest
  // relaxations measured (19 variables, 76 rows: 0.68 ms against 2.6 ms per solve), so
  // "automatic" means sparse for the node relaxations.
  if (set.ipm.kkt == KktBackend::automatic) set.ipm.kkt = KktBackend::sparse;
  r_original = problem.r;
  enter_stage(SetupStage::reduce);
  detail::reduce_problem(problem, set.hull_disjunctions, set.presolve_log, red, reduce_ws);
  enter_stage(SetupStage::own);
  prob = red.reduced;
  res.presolve.epigraphs_removed = red.epigraphs_removed;
  res.presolve.singleton_rows_removed = red.singleton_rows_removed;
  res.presolve.families_merged = red.families_merged;
  res.presolve.disjunctions_hulled = red.disjunctions_hulled;
  res.presolve.log = red.log;
  if (red.infeasible) res.presolve.infeasible = true;
  {
    is_int.assign(prob.num_vars(), 0);
    for (int j : prob.integer_vars) is_int[j] = 1;
    if (settings.presolve && settings.disaggregate && !res.presolve.infeasible) {
      enter_stage(SetupStage::disaggregate);
      detail::disaggregate_shared_epigraphs(prob, is_int, set.presolve_log, disagg, disagg_ws);
      enter_stage(SetupStage::own);
    } else {
      disagg.n_before = prob.num_vars();
      disagg.shared = 0;
      disagg.perspectives = 0;
      disagg.copies.clear();
      disagg.definitions.clear();
      disagg.log.clear();
    }
    res.presolve.epigraphs_disaggregated = disagg.shared;
    res.presolve.perspectives = disagg.perspectives;
    for (const std::string& s : disagg.log) res.presolve.log.push_back(s);
  }
  n = prob.num_vars();
  lb = prob.lb;
  ub = prob.ub;
  int_pos.assign(n, -1);
  ints = prob.integer_vars;
  std::sort(ints.begin(), ints.end());
  ints.erase(std::unique(ints.begin(), ints.end()), ints.end());
  for (std::size_t k = 0; k < ints.size(); ++k) int_pos[ints[k]] = static_cast<int>(k);
  for (int j : ints) {  // integers live on integer bounds
    lb[j] = std::ceil(lb[j] - 1e-9);
    ub[j] = std::floor(ub[j] + 1e-9);
  }
  if (settings.presolve && !res.presolve.infeasible) {
    enter_stage(SetupStage::presolve);
    presolve();
    enter_stage(SetupStage::own);
  }
  for (int j : ints) {
    if (!std::isfinite(lb[j])) lb[j] = -kIntegerBoundCap;
    if (!std::isfinite(ub[j])) ub[j] = kIntegerBoundCap;
  }
  enter_stage(SetupStage::detect_sos1);
  detect_sos1();
  enter_stage(SetupStage::own);
  // The groups as variable indices; the slots (and their capacity) are reused.
  sos1_vars.resize(sos1.size());
  for (std::size_t g = 0; g < sos1.size(); ++g) {
    sos1_vars[g].clear();
    for (int k : sos1[g]) sos1_vars[g].push_back(ints[k]);
  }
  // Groups that are hulled disjunctions take the order of their intervals and are bisected.
  sos1_bisect.assign(sos1.size(), 0);
  for (const detail::Reduction::Hull& h : red.hulls) {
    sort_key.assign(h.z_r.begin(), h.z_r.end());
    std::sort(sort_key.begin(), sort_key.end());
    for (std::size_t g = 0; g < sos1.size(); ++g) {
      sort_vars.assign(sos1_vars[g].begin(), sos1_vars[g].end());
      std::sort(sort_vars.begin(), sort_vars.end());
      if (sort_vars != sort_key) continue;
      sos1_vars[g].assign(h.z_r.begin(), h.z_r.end());
      for (std::size_t i = 0; i < h.z_r.size(); ++i) sos1[g][i] = int_pos[h.z_r[i]];
      sos1_bisect[g] = 1;
    }
  }
  // Members of hulled groups are branched only through their group (bisection in interval
  // order); every other integer may compete with the groups (BnbSettings::sos1_compete).
  in_group.assign(ints.size(), 0);
  for (std::size_t g = 0; g < sos1.size(); ++g)
    if (sos1_bisect[g])
      for (int k : sos1[g]) in_group[k] = 1;
  any_outside_groups = std::find(in_group.begin(), in_group.end(), 0) != in_group.end();
  if (settings.presolve && !res.presolve.infeasible) {
    // Root propagation with SOS1 probing: may give continuous variables finite bounds (the
    // yaw of a piecewise sin/cos, say), which then become rows of the relaxation.
    is_int.assign(n, 0);
    for (int j : ints) is_int[j] = 1;
    std::vector<double>& l = root_l;
    std::vector<double>& u = root_u;
    l.assign(lb.data(), lb.data() + n);
    u.assign(ub.data(), ub.data() + n);
    enter_stage(SetupStage::propagation);
    prop.setup(prob, is_int);
    const bool feasible = propagate_bounds(l, u);
    enter_stage(SetupStage::own);
    if (!feasible) {
      res.presolve.infeasible = true;
      res.presolve.log.push_back("root propagation with SOS1 probing: infeasible");
    } else {
      for (int j = 0; j < n; ++j) {
        // A continuous variable unbounded on a side stays so in the relaxation: the bound
        // propagation derives there serves the propagation (fixings) only. Measured: handing
        // such bounds to the relaxation turned robust_30_0 from 158 into 571 nodes.
        if (!is_int[j]) {
          if (!std::isfinite(lb[j])) l[j] = lb[j];
          if (!std::isfinite(ub[j])) u[j] = ub[j];
        }
        if (l[j] != lb[j] || u[j] != ub[j]) ++res.presolve.bounds_tightened;
        lb[j] = l[j];
        ub[j] = u[j];
      }
    }
  }
  ipm_l.resize(n);
  ipm_u.resize(n);
  pc.reset(ints.size());
  gpc.reset(sos1.size());
  if (!res.presolve.infeasible) {
    // The relaxation: the reduced problem with the root bounds and no integers (names are
    // not needed by the interior point). Copied field by field into the kept problem, so
    // its storage is reused when the sizes fit.
    relax.P = prob.P;
    relax.q = prob.q;
    relax.r = prob.r;
    relax.A = prob.A;
    relax.b = prob.b;
    relax.cones = prob.cones;
    relax.lb = lb;
    relax.ub = ub;
    relax.integer_vars.clear();
    relax.sos1_groups.clear();
    relax.var_names.clear();
    relax.row_names.clear();
    IpmSettings s = set.ipm;
    if (settings.time_limit_s > 0.0) s.time_limit_s = settings.time_limit_s;
    // A B&B set up again (an MPC controller's, every tick) keeps its relaxation workspace:
    // the sparse KKT keeps its symbolic analysis for a KKT matrix of the same pattern.
    enter_stage(SetupStage::relaxation);
    ipm.setup(relax, s);
    enter_stage(SetupStage::own);
  }
  ready = true;
  res.solve_time_s = seconds_since(t0);
  enter_stage(SetupStage::done);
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
  d.red.restrict(x, d.cand_r);
  d.disagg.extend(d.cand_r, d.cand_x);
  d.try_incumbent(d.cand_x);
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
  // The storage solve() needs to evaluate the candidate, sized here: the candidate restricted
  // to the reduced variables and extended by the disaggregation's copies, and the substituted
  // problem with its interior point.
  d.cand_r.resize(d.red.reduced.num_vars());
  d.cand_x.resize(d.disagg.n_before + static_cast<int>(d.disagg.copies.size()));
  d.prepare_assignment_solve();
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
