// The nonlinear timing problem of one touchdown solved directly by NLopt (SLSQP), the comparison
// for the QP loop of step_timing.cpp.
#include <cmath>
#include <nlopt.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "fmpc/wbc/step_timing.hpp"
#include "fmpc/wbc/step_timing_problem.hpp"

namespace fmpc::wbc {

namespace fd = fmpc::dynamics;

namespace {

// f and its gradient cached at the last point asked for (objective and constraint share them).
struct NloptData {
  TimingProblem* problem = nullptr;
  double q_perp = 0.0;
  Eigen::VectorXd x;
  Eigen::Vector2d f = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 2, Eigen::Dynamic> G;
  bool has_gradient = false;
  int objective_calls = 0;

  void at(const std::vector<double>& v, bool need_gradient) {
    const Eigen::Map<const Eigen::VectorXd> p(v.data(), static_cast<Eigen::Index>(v.size()));
    if (x.size() != p.size() || x != p) {
      x = p;
      f = problem->com(x);
      has_gradient = false;
    }
    if (need_gradient && !has_gradient) {
      G = problem->gradient(x);
      has_gradient = true;
    }
  }
};

double objective(const std::vector<double>& v, std::vector<double>& grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  ++d->objective_calls;
  d->at(v, !grad.empty());
  const Eigen::MatrixXd& W = d->problem->regularization();
  const double perp = d->problem->region().normal.dot(d->f - d->problem->initial_com());
  if (!grad.empty()) {
    // ∇(ΔTᵀWΔT + Q⊥ perp²) = 2WΔT + 2 Q⊥ perp ∇perp.
    const Eigen::VectorXd g =
        2.0 * W * d->x +
        2.0 * d->q_perp * perp * (d->problem->region().normal.transpose() * d->G).transpose();
    for (Eigen::Index j = 0; j < g.size(); ++j) grad[static_cast<std::size_t>(j)] = g[j];
  }
  return d->x.dot(W * d->x) + d->q_perp * perp * perp;
}

double parallel_constraint(const std::vector<double>& v, std::vector<double>& grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  d->at(v, !grad.empty());
  if (!grad.empty()) {
    // The constraint is −remaining(f) = 0: the CoM on the targeted edge (on flat ground
    // ŝᵀ(f − f0) − Δx∥,r).
    const Eigen::Vector2d df = -d->problem->remaining_gradient(d->f);
    const Eigen::VectorXd g = (df.transpose() * d->G).transpose();
    for (Eigen::Index j = 0; j < g.size(); ++j) grad[static_cast<std::size_t>(j)] = g[j];
  }
  return -d->problem->remaining(d->f);
}

}  // namespace

TimingResult solve_step_timing_nlopt(fd::IcpPlanner& planner, const fd::FootstepPlan& plan,
                                     const LegGeometry& leg, std::size_t step,
                                     const TimingSettings& settings) {
  IcpPlannerReference reference(planner);
  return solve_step_timing_nlopt(reference, plan, leg, step, settings);
}

TimingResult solve_step_timing_nlopt(TouchdownReference& reference, const fd::FootstepPlan& plan,
                                     const LegGeometry& leg, std::size_t step,
                                     const TimingSettings& settings) {
  TimingProblem p(reference, plan, leg, step, settings);
  TimingResult out = start_timing_result(p, leg);
  const int m = p.size();
  Eigen::VectorXd dT = Eigen::VectorXd::Zero(m);
  if (p.required() == 0.0) {
    out.status = TimingStatus::unchanged;
    finish_timing_result(p, leg, settings, dT, out);
    return out;
  }
  NloptData data;
  data.problem = &p;
  data.q_perp = settings.weights.perpendicular;
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(m));
  opt.set_lower_bounds(std::vector<double>(p.lower().data(), p.lower().data() + m));
  opt.set_upper_bounds(std::vector<double>(p.upper().data(), p.upper().data() + m));
  opt.set_min_objective(objective, &data);
  opt.add_equality_constraint(parallel_constraint, &data, 0.1 * settings.tolerance);
  opt.set_xtol_abs(0.1 * settings.timing_tolerance);
  opt.set_ftol_rel(1e-14);
  opt.set_maxeval(50 * settings.max_iterations);
  std::vector<double> x(static_cast<std::size_t>(m), 0.0);
  double value = 0.0;
  nlopt::result code = nlopt::FAILURE;
  bool failed = false;
  try {
    code = opt.optimize(x, value);
  } catch (const std::runtime_error& e) {
    // roundoff_limited, forced_stop and SLSQP's line-search failures (NLOPT_FAILURE) near the
    // optimum, where the central differences are noisy: x holds the last iterate, judged below.
    code = nlopt::FAILURE;
    out.message = std::string("NLopt stopped: ") + (*e.what() ? e.what() : "failure");
  } catch (const std::exception& e) {
    failed = true;
    out.message = std::string("NLopt: ") + e.what();
  }
  for (int j = 0; j < m; ++j) dT[j] = x[static_cast<std::size_t>(j)];
  finish_timing_result(p, leg, settings, dT, out);
  out.iterations = data.objective_calls;
  if (failed) {
    out.status = TimingStatus::qp_failed;
  } else {
    const bool feasible = std::abs(p.remaining(out.com)) < settings.tolerance;
    if (code == nlopt::MAXEVAL_REACHED) {
      out.status = TimingStatus::max_iterations;
    } else if (feasible) {
      out.status = TimingStatus::converged;
    } else {
      out.status = TimingStatus::max_iterations;
      out.message +=
          " (code " + std::to_string(static_cast<int>(code)) + ", adjustment not reached)";
    }
  }
  return out;
}

}  // namespace fmpc::wbc
