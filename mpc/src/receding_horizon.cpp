// The receding-horizon DCM MPC controller (dissertation 2.4-2.5; 2.14, 2.15, 2.39).
#include "fmpc/mpc/receding_horizon.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fmpc/miqp/cbf_writer.hpp"
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::mpc {
namespace {

using miqp::refuse;

double min_jerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

// The plan's nominal VRP (CoP) at t from the foot weights of 2.16.
Eigen::Vector2d plan_vrp(const dynamics::FootstepPlan& plan,
                         const dynamics::RobotDescription& robot, double offset, double t) {
  Eigen::Vector2d y = Eigen::Vector2d::Zero();
  for (const auto& [id, w] : vrp_reference_weights(plan, t)) {
    dynamics::FootPose pose;
    dynamics::Side side = dynamics::Side::left;
    if (id == -1) {
      pose = plan.initial_left;
    } else if (id == -2) {
      pose = plan.initial_right;
      side = dynamics::Side::right;
    } else {
      const dynamics::Step& s = plan.steps[static_cast<std::size_t>(id)];
      pose.position = s.position;
      pose.yaw = s.yaw;
      side = s.side;
    }
    y += w * cop_point(pose.position.head<2>(), pose.yaw, side, robot, offset);
  }
  return y;
}

}  // namespace

void RecedingHorizonSettings::validate() const {
  weights.validate();
  options.validate();
  if (!std::isfinite(solve_period) || solve_period <= 0.0) {
    refuse("solve_period", "a positive period [s]", solve_period);
  }
  if (!std::isfinite(solve_latency) || solve_latency < 0.0) {
    refuse("solve_latency", "a latency >= 0 [s]", solve_latency);
  }
  if (!std::isfinite(freeze_before_touchdown) || freeze_before_touchdown < 0.0) {
    refuse("freeze_before_touchdown", "a time >= 0 [s]", freeze_before_touchdown);
  }
  if (!std::isfinite(gains.kp) || gains.kp < 0.0) refuse("gains.kp", "a gain >= 0", gains.kp);
  if (!std::isfinite(gains.ki) || gains.ki < 0.0) refuse("gains.ki", "a gain >= 0", gains.ki);
  if (bnb.time_limit_s != 0.0) {
    refuse("bnb.time_limit_s", "0 (the loop never reads the wall clock; use node_limit)",
           bnb.time_limit_s);
  }
  if (bnb.node_limit < 1) refuse("bnb.node_limit", "a node budget >= 1", bnb.node_limit);
  if (!std::isfinite(swing_height) || swing_height < 0.0) {
    refuse("swing_height", "a height >= 0 [m]", swing_height);
  }
}

RecedingHorizonController::RecedingHorizonController(dynamics::FootstepPlan nominal,
                                                     dynamics::RobotDescription robot,
                                                     RecedingHorizonSettings settings,
                                                     const dynamics::OmegaTrajectory* omega)
    : nominal_(std::move(nominal)),
      plan_(nominal_),
      robot_(std::move(robot)),
      settings_(std::move(settings)),
      omega_(omega) {
  settings_.validate();
  robot_.validate();
  phases_ = dynamics::timeline(nominal_);  // validates the plan
  if (nominal_.steps.empty()) refuse("plan.steps", "at least one step", 0);
  if (settings_.options.reachability) check_nominal_reach(nominal_, robot_);
  // Storage for the solves a plan of this duration requests (one per period, the start-up and
  // a margin), so that recording them and keeping their solutions in flight allocates nothing.
  const std::size_t solves =
      static_cast<std::size_t>(std::ceil(nominal_.duration() / settings_.solve_period)) + 4;
  const std::size_t m = static_cast<std::size_t>(settings_.weights.steps);
  records_.reserve(solves);
  record_steps_pool_.resize(solves);
  record_yaws_pool_.resize(solves);
  for (std::size_t i = 0; i < solves; ++i) {
    record_steps_pool_[i].reserve(m);
    record_yaws_pool_[i].reserve(m);
  }
  const std::size_t in_flight =
      static_cast<std::size_t>(std::ceil(settings_.solve_latency / settings_.solve_period)) + 2;
  pending_.reserve(in_flight);
  spare_solutions_.reserve(in_flight + 2);
  layouts_.resize(nominal_.steps.size());
  prepare_layouts();
}

MpcSolution RecedingHorizonController::take_spare() {
  if (spare_solutions_.empty()) return MpcSolution{};
  MpcSolution s = std::move(spare_solutions_.back());
  spare_solutions_.pop_back();
  return s;
}

void RecedingHorizonController::take_x(Eigen::VectorXd& x, Eigen::Index n) {
  if (x.size() == n) return;
  for (Eigen::VectorXd& v : x_pool_) {
    if (v.size() == n) {
      v.swap(x);  // the storage pointers change hands
      return;
    }
  }
}

void RecedingHorizonController::prepare_layouts() {
  const std::size_t n_steps = nominal_.steps.size();
  const std::size_t m_max = static_cast<std::size_t>(settings_.weights.steps);
  int max_samples = 0;
  std::vector<Eigen::Index> sizes;
  MpcInput& in = input_;
  for (std::size_t first = 0; first < n_steps; ++first) {
    // The start of the step's transfer (the touchdown before it): the earliest time whose
    // window starts at this step, so the layout's longest window.
    double t_rep = 0.0;
    for (const dynamics::Phase& ph : phases_) {
      if (ph.kind == dynamics::PhaseKind::transfer && ph.step_index == first) t_rep = ph.t_begin;
    }
    // The nominal plan (a solve's plan differs in the poses of the landed steps, which the
    // layout's kept rows take in place), from the nominal VRP at rest.
    in.plan = nominal_;
    in.robot = robot_;
    in.time = t_rep;
    in.dcm = plan_vrp(in.plan, robot_, settings_.options.cop_inward_offset, t_rep);
    in.dcm_velocity.setZero();
    in.omega = omega_;
    in.step_regions = settings_.step_regions;
    const std::size_t m = std::min(m_max, n_steps - first);
    in.previous_steps.clear();
    for (std::size_t i = 0; i < m; ++i)
      in.previous_steps.push_back(in.plan.steps[first + i].position.head<2>());
    LayoutWorkspace& ws = layouts_[first];
    try {
      build_problem_in_place(in, settings_.weights, settings_.options, build_cache_, ws.problem);
      const MpcProblem& mp = ws.problem;
      mp.nominal_point(ws.candidate);
      ws.last_x.resize(mp.problem.num_vars());
      // One search on this layout's pattern, as a solve runs it (its result is not used).
      ws.bnb.setup(mp.problem, settings_.bnb);
      ws.bnb.add_candidate(ws.candidate);
      ws.bnb.solve();
      max_samples = std::max(max_samples, mp.samples);
      sizes.push_back(mp.problem.num_vars());
    } catch (const std::exception&) {
      // Left to the layout's first solve, which builds it again and records the error.
    }
  }
  // The preparation's builds are not solves: the cache's counters count the solves' builds.
  build_cache_.hits = build_cache_.misses = 0;
  build_cache_.plan_hits = build_cache_.plan_misses = 0;
  build_cache_.layout_hits = build_cache_.layout_misses = 0;
  // Every solution buffer a run needs (the active one, those in flight and the one being
  // decoded), sized for the longest window; for each of them a decision vector of every
  // layout's size in the pool, so that a decode always finds one of its size.
  const std::size_t buffers = pending_.capacity() + 2;
  while (spare_solutions_.size() + pending_.size() + (active_ ? 1 : 0) < buffers)
    spare_solutions_.emplace_back();
  for (MpcSolution& s : spare_solutions_) s.reserve(max_samples, m_max);
  for (Pending& p : pending_) p.solution.reserve(max_samples, m_max);
  if (active_) active_->reserve(max_samples, m_max);
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  x_pool_.reserve(sizes.size() * buffers);
  for (Eigen::Index n : sizes) {
    for (std::size_t k = 0; k < buffers; ++k) x_pool_.emplace_back(n);
  }
}

bool RecedingHorizonController::replanning_allowed(double t) const {
  for (const dynamics::Phase& ph : phases_) {
    if (ph.kind == dynamics::PhaseKind::swing && t >= ph.t_begin && t < ph.t_end) {
      return t < ph.t_end - settings_.freeze_before_touchdown;
    }
  }
  return true;
}

void RecedingHorizonController::reference_at(double t, Eigen::Vector2d& dcm,
                                             Eigen::Vector2d& dcm_velocity,
                                             Eigen::Vector2d& vrp) const {
  const MpcSolution& s = *active_;
  const int n = static_cast<int>(s.times.size()) - 1;
  const double t0 = s.times.front();
  const double h = n > 0 ? s.times[1] - s.times[0] : 1.0;
  if (n <= 0 || t >= s.times.back()) {
    dcm = s.dcm().col(n);
    dcm_velocity.setZero();
    vrp = s.vrp().col(n);
    if (t < s.times.back() + 1e-12 && n > 0) dcm_velocity = s.dcm_velocity().col(n);
    return;
  }
  const double u = std::max(0.0, (t - t0) / h);
  const int k = std::min(n - 1, static_cast<int>(std::floor(u)));
  const double a = std::clamp(u - k, 0.0, 1.0);
  dcm = (1.0 - a) * s.dcm().col(k) + a * s.dcm().col(k + 1);
  dcm_velocity = (1.0 - a) * s.dcm_velocity().col(k) + a * s.dcm_velocity().col(k + 1);
  // The VRP of the DCM state at t (2.18 with the interpolated state): y = ξ − ξ'/D.
  double w = std::sqrt(dynamics::kGravity / robot_.com_height), wd = 0.0;
  if (omega_) omega_->evaluate(t, w, wd);
  const double gain = w - wd / w;
  vrp = dcm - dcm_velocity / gain;
}

void RecedingHorizonController::install(MpcSolution&& solution) {
  // The window steps of the solution replace the plan's (they have not touched down yet: a
  // solution takes effect at its t_0, before the first window step's touchdown).
  std::size_t first = nominal_.steps.size();
  for (const dynamics::Phase& ph : phases_) {
    if (ph.kind == dynamics::PhaseKind::swing && ph.t_end > solution.times.front()) {
      first = ph.step_index;
      break;
    }
  }
  for (std::size_t i = 0; i < solution.steps.size() && first + i < plan_.steps.size(); ++i) {
    plan_.steps[first + i].position.head<2>() = solution.steps[i];
    plan_.steps[first + i].yaw = solution.yaws[i];
  }
  if (active_) spare_solutions_.push_back(std::move(*active_));
  active_ = std::move(solution);
}

void RecedingHorizonController::request_solve(double t, const Eigen::Vector2d& dcm,
                                              double omega_now) {
  const double tb = t + settings_.solve_latency;
  // First window step at tb (as build_problem picks it).
  std::size_t first = nominal_.steps.size();
  for (const dynamics::Phase& ph : phases_) {
    if (ph.kind == dynamics::PhaseKind::swing && ph.t_end > tb) {
      first = ph.step_index;
      break;
    }
  }
  if (first >= nominal_.steps.size()) return;  // nothing left to adjust

  SolveRecord rec;
  rec.request_time = t;
  rec.apply_time = tb;
  rec.dcm_measured = dcm;
  rec.first_step = first;
  // Reference VRP of the solution in effect: the VRP assumed constant over the latency (2.39).
  Eigen::Vector2d ref_dcm, ref_vel, ref_vrp;
  Eigen::Vector2d dcm0 = dcm;
  Eigen::Vector2d vrp_tb;
  if (active_) {
    reference_at(t, ref_dcm, ref_vel, ref_vrp);
    if (settings_.dcm_prediction) {
      dcm0 = ref_vrp + std::exp(omega_now * settings_.solve_latency) * (dcm - ref_vrp);  // (2.39)
    }
    reference_at(tb, ref_dcm, ref_vel, vrp_tb);
  } else {
    vrp_tb = plan_vrp(plan_, robot_, settings_.options.cop_inward_offset, tb);
  }
  rec.dcm_initial = dcm0;

  MpcInput& in = input_;
  // Steps that have landed keep their adjusted positions; the window and later steps are the
  // nominal ones (R_f pulls toward the nominal plan, Q_f,p toward the previous solution).
  in.plan = nominal_;
  for (std::size_t i = 0; i < first; ++i) in.plan.steps[i] = plan_.steps[i];
  in.robot = robot_;
  in.time = tb;
  in.dcm = dcm0;
  double wb = omega_now, wdb = 0.0;
  if (omega_) omega_->evaluate(tb, wb, wdb);
  // ξ'_0 = D (ξ_0 − y): the VRP continues from the solution in effect (2.8).
  in.dcm_velocity = (wb - wdb / wb) * (dcm0 - vrp_tb);
  in.omega = omega_;
  in.step_regions = settings_.step_regions;
  const std::size_t m = std::min<std::size_t>(static_cast<std::size_t>(settings_.weights.steps),
                                              nominal_.steps.size() - first);
  in.previous_steps.clear();
  for (std::size_t i = 0; i < m; ++i)
    in.previous_steps.push_back(plan_.steps[first + i].position.head<2>());

  // Decoded into a recycled buffer; the layout's kept problem is updated in place.
  MpcSolution sol = take_spare();
  LayoutWorkspace& ws = layouts_[first];
  probe(SolveStage::input);
  try {
    build_problem_in_place(in, settings_.weights, settings_.options, build_cache_, ws.problem);
    const MpcProblem& mp = ws.problem;
    probe(SolveStage::build);
    rec.variables = mp.problem.num_vars();
    // The last accepted solution (in effect or still in flight) as the first incumbent, when it
    // has the same window (same layout); feasible, since the constraints depend only on it.
    const Eigen::VectorXd* warm = nullptr;
    if (settings_.warm_start && last_first_ == first && last_m_ == m &&
        ws.last_x.size() == mp.problem.num_vars()) {
      warm = &ws.last_x;
    }
    // mpc::solve(mp, ws.bnb, settings_.bnb, warm, sol), stage by stage.
    ws.bnb.setup(mp.problem, settings_.bnb);
    probe(SolveStage::bnb_setup);
    if (warm == nullptr) {
      mp.nominal_point(ws.candidate);
      warm = &ws.candidate;
    }
    ws.bnb.add_candidate(*warm);
    probe(SolveStage::candidate);
    const miqp::BnbResult& res = ws.bnb.solve();
    probe(SolveStage::bnb_search);
    if (res.x.size() == mp.problem.num_vars()) {
      take_x(sol.x, res.x.size());
      decode(mp, res.x, sol);
    } else {
      take_x(sol.x, 0);  // no point: an empty decision vector (its storage kept in the pool)
      sol.x.resize(0);
    }
    sol.status = res.status;
    sol.objective = res.objective;
    sol.best_bound = res.best_bound;
    sol.gap = res.gap;
    sol.nodes = res.nodes;
    sol.solve_time_s = res.solve_time_s;
    probe(SolveStage::decode);
    rec.status = sol.status;
    rec.objective = sol.objective;
    rec.gap = sol.gap;
    rec.nodes = sol.nodes;
    rec.solve_time_s = sol.solve_time_s;
    const bool finite = sol.x.size() == mp.problem.num_vars() && sol.x.allFinite() &&
                        sol.dcm().allFinite() && sol.vrp().allFinite();
    if (sol.status != miqp::MipStatus::optimal) {
      rec.failure = std::string("status ") + std::string(miqp::to_string(sol.status));
    } else if (!finite) {
      rec.failure = "non-finite solution";
    } else {
      rec.accepted = true;
      // The record's vectors come from the reserved pool (copied into, not allocated).
      if (!record_steps_pool_.empty()) {
        rec.steps = std::move(record_steps_pool_.back());
        rec.yaws = std::move(record_yaws_pool_.back());
        record_steps_pool_.pop_back();
        record_yaws_pool_.pop_back();
      }
      rec.steps.assign(sol.steps.begin(), sol.steps.end());
      rec.yaws.assign(sol.yaws.begin(), sol.yaws.end());
    }
    if (observer_) observer_(mp, sol, rec);
  } catch (const std::exception& e) {
    rec.failure = std::string("build/solve error: ") + e.what();
  }
  const bool accepted = rec.accepted;
  records_.push_back(std::move(rec));
  if (!accepted) {  // keep the previous solution (and the tracking law)
    spare_solutions_.push_back(std::move(sol));
    probe(SolveStage::record);
    return;
  }
  ws.last_x = sol.x;
  last_first_ = first;
  last_m_ = m;
  if (settings_.solve_latency == 0.0 || !active_) {
    install(std::move(sol));
  } else {
    pending_.push_back(Pending{std::move(sol), records_.size() - 1});
  }
  probe(SolveStage::record);
}

ControllerCommand RecedingHorizonController::update(double t, const Eigen::Vector3d& com,
                                                    const Eigen::Vector3d& com_velocity) {
  if (!std::isfinite(t) || t < last_time_) refuse("t", "a finite non-decreasing time", t);
  if (!com.allFinite() || !com_velocity.allFinite()) {
    refuse("com", "a finite CoM state", std::numeric_limits<double>::quiet_NaN());
  }
  double w = std::sqrt(dynamics::kGravity / robot_.com_height), wd = 0.0;
  if (omega_) omega_->evaluate(t, w, wd);
  const Eigen::Vector2d dcm = com.head<2>() + com_velocity.head<2>() / w;  // (2.7)
  ControllerCommand cmd;
  cmd.omega = w;
  cmd.omega_dot = wd;
  cmd.dcm = dcm;

  if (!started_) {
    // Start-up: one solve from the current state, in effect at once.
    const double latency = settings_.solve_latency;
    settings_.solve_latency = 0.0;
    request_solve(t, dcm, w);
    settings_.solve_latency = latency;
    started_ = true;
    next_request_ = t + settings_.solve_period;
    cmd.new_solution = active_.has_value();
  }
  // Solutions whose simulated solve time has elapsed take effect, in request order.
  while (!pending_.empty() && t >= pending_.front().solution.times.front() - 1e-9) {
    install(std::move(pending_.front().solution));
    pending_.erase(pending_.begin());
    cmd.new_solution = true;
  }
  if (t >= next_request_ - 1e-9) {
    if (replanning_allowed(t)) request_solve(t, dcm, w);
    while (next_request_ <= t + 1e-9) next_request_ += settings_.solve_period;
  }

  // Reference of the solution in effect (or the measured state when none was ever accepted).
  Eigen::Vector2d ref = dcm, ref_vel = Eigen::Vector2d::Zero(), ref_vrp = dcm;
  if (active_) reference_at(t, ref, ref_vel, ref_vrp);
  cmd.dcm_reference = ref;
  cmd.dcm_reference_velocity = ref_vel;
  cmd.vrp_reference = ref_vrp;
  const double dt = last_time_ < 0.0 ? 0.0 : t - last_time_;
  last_time_ = t;
  if (settings_.gains.ki > 0.0) error_integral_.head<2>() += dt * (ref - dcm);
  const Eigen::Vector3d xi(dcm.x(), dcm.y(), 0.0);
  const Eigen::Vector3d xr(ref.x(), ref.y(), 0.0);
  const Eigen::Vector3d xrd(ref_vel.x(), ref_vel.y(), 0.0);
  const Eigen::Vector3d vrp =
      dynamics::dcm_tracking_vrp(xi, xr, xrd, error_integral_, w, wd, settings_.gains);  // (2.14)
  cmd.vrp = vrp.head<2>();
  if (!cmd.vrp.allFinite()) cmd.vrp = ref_vrp;  // never a NaN command
  // Momentum rate (2.15) in x-y; the vertical component is left to the height plan (zero for
  // the constant-height model: the VRP is taken at the CoM height).
  const Eigen::Vector3d vrp3(cmd.vrp.x(), cmd.vrp.y(), com.z());
  cmd.momentum_rate = dynamics::momentum_rate(robot_.mass, com, vrp3, w, wd);
  return cmd;
}

SwingFoot RecedingHorizonController::swing_foot(double t) {
  SwingFoot out;
  const dynamics::Phase* swing = nullptr;
  for (const dynamics::Phase& ph : phases_) {
    if (ph.kind == dynamics::PhaseKind::swing && t >= ph.t_begin && t < ph.t_end) swing = &ph;
  }
  if (swing == nullptr) {
    swing_.reset();
    return out;
  }
  const std::size_t i = swing->step_index;
  const dynamics::Step& st = plan_.steps[i];
  const dynamics::FootPose lift = plan_.foot_before(st.side, i);
  auto eval = [](const Quintic& q, double tt, int deriv) {
    const double s = std::clamp(tt - q.t0, 0.0, q.t1 - q.t0);
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (int k = deriv; k < 6; ++k) {
      double f = 1.0;
      for (int j = 0; j < deriv; ++j) f *= static_cast<double>(k - j);
      r += q.coeff.col(k) * f * std::pow(s, k - deriv);
    }
    return r;
  };
  auto plan_quintic = [](const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                         const Eigen::Vector3d& a0, const Eigen::Vector3d& pf, double t0,
                         double t1) {
    Quintic q;
    q.t0 = t0;
    q.t1 = t1;
    q.target = pf;
    const double T = std::max(t1 - t0, 1e-6);
    const Eigen::Vector3d d = pf - p0;
    q.coeff.col(0) = p0;
    q.coeff.col(1) = v0;
    q.coeff.col(2) = 0.5 * a0;
    q.coeff.col(3) = (20.0 * d - 12.0 * v0 * T - 3.0 * a0 * T * T) / (2.0 * std::pow(T, 3));
    q.coeff.col(4) = (-30.0 * d + 16.0 * v0 * T + 3.0 * a0 * T * T) / (2.0 * std::pow(T, 4));
    q.coeff.col(5) = (12.0 * d - 6.0 * v0 * T - a0 * T * T) / (2.0 * std::pow(T, 5));
    return q;
  };
  Eigen::Vector3d target(st.position.x(), st.position.y(), 0.0);
  if (!swing_ || swing_step_ != i) {
    Eigen::Vector3d p0(lift.position.x(), lift.position.y(), 0.0);
    swing_ = plan_quintic(p0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), target,
                          swing->t_begin, swing->t_end);
    swing_step_ = i;
  } else if ((swing_->target - target).norm() > 1e-12) {
    // Re-plan (minimum jerk) from the current state to the moved step over the time left.
    const double tt = std::max(t, swing_last_t_);
    swing_ = plan_quintic(eval(*swing_, tt, 0), eval(*swing_, tt, 1), eval(*swing_, tt, 2), target,
                          std::min(tt, swing->t_end - 1e-6), swing->t_end);
  }
  swing_last_t_ = t;
  out.swinging = true;
  out.step = i;
  out.position = eval(*swing_, t, 0);
  out.velocity = eval(*swing_, t, 1);
  // Height: minimum-jerk from the lift-off height to the landing height plus a bump of
  // swing_height (16 τ²(1 − τ)² peaks at 1 at mid-swing).
  const double T = swing->t_end - swing->t_begin;
  const double tau = std::clamp((t - swing->t_begin) / T, 0.0, 1.0);
  const double z0 = lift.position.z(), z1 = st.position.z();
  const double bump = 16.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
  const double dbump = 32.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / T;
  const double dmj = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / T;
  out.position.z() = z0 + (z1 - z0) * min_jerk(tau) + settings_.swing_height * bump;
  out.velocity.z() = (z1 - z0) * dmj + settings_.swing_height * dbump;
  const double a = min_jerk(tau);
  out.yaw = (1.0 - a) * lift.yaw + a * st.yaw;
  return out;
}

void export_cbf(const MpcProblem& mpc, const std::string& path) {
  miqp::write_cbf(miqp::epigraph_form(mpc.problem), path);
}

}  // namespace fmpc::mpc
