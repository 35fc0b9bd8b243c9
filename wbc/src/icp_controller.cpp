// The chapter 3 ICP feedback controllers in closed loop (docs/closed_loop.md, "ICP controllers").
#include "fmpc/wbc/icp_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "fmpc/dynamics/capturability.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/miqp/refuse.hpp"
#include "fmpc/reachability/polygon.hpp"
#include "fmpc/reachability/support.hpp"
#include "fmpc/wbc/simple_adjustment.hpp"

namespace fmpc::wbc {
namespace {

using dynamics::FootPose;
using dynamics::Side;

using miqp::refuse;

reachability::FootContact contact_of(const dynamics::RobotDescription& r, Side side,
                                     const FootPose& pose) {
  reachability::FootContact c;
  c.pose.position = pose.position.head<2>();
  c.pose.yaw = pose.yaw;
  c.shape = side == Side::left
                ? reachability::FootShape{r.sole_x_min, r.sole_x_max, r.sole_y_min, r.sole_y_max}
                : reachability::FootShape{r.sole_x_min, r.sole_x_max, -r.sole_y_max, -r.sole_y_min};
  return c;
}

// The reach rectangle of 3.46 for a step of `side` from the stance foot `stance`, in the world.
reachability::ConvexPolygon reach_region(const dynamics::RobotDescription& r, Side side,
                                         const FootPose& stance) {
  const reachability::ConvexPolygon box =
      side == Side::left ? reachability::ConvexPolygon::rectangle(r.reach_x_min, r.reach_x_max,
                                                                  r.reach_y_min, r.reach_y_max)
                         : reachability::ConvexPolygon::rectangle(r.reach_x_min, r.reach_x_max,
                                                                  -r.reach_y_max, -r.reach_y_min);
  return box.transformed(stance.position.head<2>(), stance.yaw);
}

}  // namespace

IcpWalkingController::IcpWalkingController(const IcpControllerOptions& options,
                                           std::optional<reachability::Terrain> terrain)
    : options_(options), terrain_(std::move(terrain)) {
  options_.validate();
}

std::vector<std::string> IcpWalkingController::extra_columns() const {
  return {"plan_time_shift", "step_target_x", "step_target_y", "touchdown_time",
          "delta_x",         "delta_y",       "kappa_x",       "kappa_y",
          "eta_x",           "eta_y",         "qp_iterations"};
}

void IcpWalkingController::reset(const dynamics::ControllerContext& ctx) {
  robot_ = ctx.robot;
  plan_ = ctx.plan;
  settings_ = dynamics::IcpPlannerSettings::for_robot(robot_);
  // The reference starts where the robot stands (the simulator's CoM at rest).
  initial_dcm_ = ctx.initial.dcm.head<2>();
  rebuild();
  const bool adjust = options_.step_adjustment != StepAdjustmentMode::none;
  FeedbackQpSettings qs;
  qs.num_steps =
      options_.step_adjustment == StepAdjustmentMode::plan_inversion ? options_.adjusted_steps : 1;
  qs.use_slack = options_.use_slack;
  qs.angular_momentum = options_.angular_momentum;
  qs.step_adjustment = adjust;
  qs.weights = options_.weights;
  qp_.emplace(qs);
  candidate_qp_.emplace(qs);
  cmp_expand_ = options_.cmp_expand >= 0.0
                    ? options_.cmp_expand
                    : (options_.step_adjustment == StepAdjustmentMode::plan_inversion
                           ? robot_.cmp_margin_plan_inversion
                           : robot_.cmp_margin);
  shift_ = 0.0;
  swing_shift_base_ = 0.0;
  steps_seen_ = 0;
  swing_index_ = std::numeric_limits<std::size_t>::max();
}

dynamics::WalkingCommand IcpWalkingController::tick(const dynamics::WalkingObservation& obs) {
  const double t = obs.time;
  const std::size_t n = plan_.steps.size();
  // A step landed: put the achieved foot into the plan and replan the reference from it.
  if (obs.steps_completed != steps_seen_) {
    for (std::size_t i = steps_seen_; i < obs.steps_completed && i < n; ++i) {
      const FootPose& landed = obs.foot(plan_.steps[i].side);
      plan_.steps[i].position = landed.position;
      plan_.steps[i].yaw = landed.yaw;
    }
    steps_seen_ = obs.steps_completed;
    rebuild();
    qp_->reset();
  }
  const std::size_t i = obs.steps_completed;
  const Eigen::Vector2d xi = obs.dcm.head<2>();

  // Support polygons of 3.44 (shrunk) and 3.45 (expanded) from the feet in contact.
  std::vector<reachability::FootContact> contacts;
  if (obs.left_contact) contacts.push_back(contact_of(robot_, Side::left, obs.left_foot));
  if (obs.right_contact) contacts.push_back(contact_of(robot_, Side::right, obs.right_foot));
  const reachability::ConvexPolygon support = reachability::support_polygon(contacts);
  const reachability::ConvexPolygon cop_poly = support.shrink(options_.cop_shrink);
  const reachability::ConvexPolygon cmp_poly = support.expand(cmp_expand_);
  qp_->set_support(cop_poly.A(), cop_poly.b(), cmp_poly.A(), cmp_poly.b());
  candidate_qp_->set_support(cop_poly.A(), cop_poly.b(), cmp_poly.A(), cmp_poly.b());
  set_regions(obs, i);

  // Swing speed-up (only in single support of step i).
  if (obs.in_swing && i < n) {
    if (swing_index_ != i) {
      swing_index_ = i;
      swing_shift_base_ = shift_;
      swing_real_start_ = obs.phase_start_time;
      if (options_.speed_up == SpeedUpMode::optimization) {
        SwingDescentSettings ds = options_.descent;
        ds.min_time = std::min(options_.min_swing_time, nominal_swing(i));
        ds.max_time = nominal_swing(i);
        descent_.emplace(ds);
        descent_->start(nominal_swing(i));
      }
    }
    if (options_.speed_up == SpeedUpMode::dynamics) dynamics_speed_up(obs, i);
    if (options_.speed_up == SpeedUpMode::optimization) optimization_speed_up(obs, i);
  }

  const double tau = t + shift_;
  build_input(tau, i, xi, input_);
  if (hooks_.before_solve) hooks_.before_solve();
  const FeedbackOutput& out = qp_->solve(input_);
  if (hooks_.after_solve) hooks_.after_solve(*qp_, out);
  const bool ok = out.status == miqp::Status::solved || out.status == miqp::Status::almost_solved;

  dynamics::WalkingCommand cmd;
  const dynamics::IcpSample ref = planner_->sample(tau);
  cmd.dcm_ref = ref.dcm;
  cmd.vrp_ref = ref.cmp;
  cmd.solved = true;
  cmd.solve_failed = !ok;
  if (ok) {
    cmd.cop = out.cop;
    cmd.cmp = out.cmp;
  } else {
    // The proportional law 3.9 as a fallback; the simulator clips it.
    cmd.cop = ref.cmp + options_.weights.k_xi.cwiseProduct(xi - ref.dcm);
    cmd.cmp = cmd.cop;
  }
  Eigen::Vector2d target = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  if (i < n) {
    const dynamics::Step& st = plan_.steps[i];
    target = (ok && options_.step_adjustment != StepAdjustmentMode::none)
                 ? Eigen::Vector2d(out.steps.row(0).transpose())
                 : Eigen::Vector2d(st.position.head<2>());
    cmd.step.active = true;
    cmd.step.index = i;
    cmd.step.side = st.side;
    cmd.step.target.position = Eigen::Vector3d(target.x(), target.y(), st.position.z());
    if (terrain_) {
      if (const std::optional<double> h = terrain_->height_at(target))
        cmd.step.target.position.z() = *h;
    }
    cmd.step.target.yaw = st.yaw;
    cmd.step.lift_off_time = planner_->swing_start(i) - shift_;
    cmd.step.touchdown_time = planner_->transfer_start(i + 1) - shift_;
  }
  cmd.extras = {shift_,
                target.x(),
                target.y(),
                cmd.step.active ? cmd.step.touchdown_time : std::nan(""),
                out.cop_feedback.x(),
                out.cop_feedback.y(),
                out.angular.x(),
                out.angular.y(),
                out.slack.x(),
                out.slack.y(),
                static_cast<double>(out.iterations)};
  return cmd;
}

double IcpWalkingController::nominal_swing(std::size_t i) const {
  return planner_->step_durations(i).swing();
}

void IcpWalkingController::rebuild() {
  planner_.emplace(plan_, settings_, initial_dcm_);
  if (options_.step_adjustment == StepAdjustmentMode::plan_inversion)
    inversion_.emplace(plan_, *planner_);
}

// Region rows (3.46) of the window steps: step i from the foot it leaves on the ground, the
// later ones from the previous window step's nominal pose.
void IcpWalkingController::set_regions(const dynamics::WalkingObservation& obs, std::size_t i) {
  const int N = qp_->settings().num_steps;
  const std::size_t n = plan_.steps.size();
  for (int k = 0; k < N; ++k) {
    const std::size_t j = i + static_cast<std::size_t>(k);
    if (j >= n) {
      // No such step: an unconstrained region (Γ = 0 and the step cost keep it nominal).
      const Eigen::MatrixX2d A(0, 2);
      const Eigen::VectorXd b(0);
      qp_->set_step_region(k, A, b);
      candidate_qp_->set_step_region(k, A, b);
      continue;
    }
    const Side side = plan_.steps[j].side;
    const FootPose stance = k == 0 ? obs.foot(dynamics::opposite(side))
                                   : plan_.foot_before(dynamics::opposite(side), j);
    const reachability::ConvexPolygon region = reach_region(robot_, side, stance);
    qp_->set_step_region(k, region.A(), region.b());
    candidate_qp_->set_step_region(k, region.A(), region.b());
  }
}

// The QP input at plan time tau for the window that starts at step i (padded with Γ = 0 past
// the last step; with no adjustment Γ = 0 and b is the reference itself).
void IcpWalkingController::build_input(double tau, std::size_t i, const Eigen::Vector2d& xi,
                                       FeedbackInput& in) {
  const std::size_t n = plan_.steps.size();
  const int N = qp_->settings().num_steps;
  const dynamics::IcpSample ref = planner_->sample(tau);
  in.dcm = xi;
  in.cmp_ref = ref.cmp;
  in.gamma.setZero(N);
  in.nominal_steps.resize(N, 2);
  for (int k = 0; k < N; ++k) {
    const std::size_t j = std::min(i + static_cast<std::size_t>(k), n == 0 ? 0 : n - 1);
    if (n == 0) {
      in.nominal_steps.row(k).setZero();
    } else {
      in.nominal_steps.row(k) = plan_.steps[j].position.head<2>().transpose();
    }
  }
  in.b = ref.dcm;
  if (i >= n || options_.step_adjustment == StepAdjustmentMode::none) return;
  if (options_.step_adjustment == StepAdjustmentMode::simple) {
    SimpleAdjustmentInput si;
    si.omega = settings_.omega;
    si.remaining_swing = std::max(0.0, planner_->transfer_start(i + 1) - tau);
    si.next_transfer = i + 1 < n ? planner_->step_durations(i + 1).initial_transfer
                                 : planner_->final_transfer_durations()[0];
    si.transfer_split = 1.0;
    si.safety_factor = options_.simple_safety_factor;
    const double gamma = simple_step_multiplier(si);
    in.gamma[0] = gamma;
    in.b = ref.dcm - gamma * plan_.steps[i].position.head<2>();  // 3.29
    return;
  }
  const std::size_t count = std::min<std::size_t>(static_cast<std::size_t>(N), n - i);
  inversion_->map(tau, i, count, map_);
  for (std::size_t k = 0; k < count; ++k)
    in.gamma[static_cast<Eigen::Index>(k)] = map_.gamma[static_cast<Eigen::Index>(k)];
  in.b = map_.b;
}

// Dynamics-based speed-up (3.10-3.13, ERRATA): the measured ICP projected on the planned path
// is ahead of the reference by dt with the CMP held; the plan clock jumps by dt, so the
// touchdown comes dt sooner, as long as the real swing stays >= min_swing_time.
void IcpWalkingController::dynamics_speed_up(const dynamics::WalkingObservation& obs,
                                             std::size_t i) {
  const double tau = obs.time + shift_;
  const dynamics::IcpSample ref = planner_->sample(tau);
  const double T = nominal_swing(i);
  // the simulator lifts off within half a step of the plan's swing start
  const double t_in_swing = std::clamp(tau - planner_->swing_start(i), 0.0, T);
  const dynamics::SwingSpeedUp su =
      dynamics::swing_speed_up(obs.dcm.head<2>(), ref.dcm, planner_->touchdown_dcm(i), ref.cmp,
                               settings_.omega, t_in_swing, T, options_.min_swing_time);
  if (!std::isfinite(su.unclamped_time_advance) || su.unclamped_time_advance <= 0.0) return;
  const double used = shift_ - swing_shift_base_;
  const double budget = std::max(0.0, T - options_.min_swing_time - used);
  const double remaining = std::max(0.0, T - t_in_swing - options_.speed_up_notice);
  shift_ += std::min({su.unclamped_time_advance, budget, remaining});
}

// Optimization-based speed-up (3.47-3.51): descent on the swing time T of the QP cost at the
// plan time the re-timed swing implies, J(T) + R_t (T − T_nominal)², a few iterations a tick.
void IcpWalkingController::optimization_speed_up(const dynamics::WalkingObservation& obs,
                                                 std::size_t i) {
  const double T_nom = nominal_swing(i);
  const double elapsed = obs.time - swing_real_start_;
  const Eigen::Vector2d xi = obs.dcm.head<2>();
  const auto cost = [&](double T) {
    const double tau = obs.time + swing_shift_base_ + (T_nom - T);
    build_input(tau, i, xi, candidate_input_);
    candidate_qp_->reset();
    const FeedbackOutput& o = candidate_qp_->solve(candidate_input_);
    const double J = (o.status == miqp::Status::solved || o.status == miqp::Status::almost_solved)
                         ? o.objective
                         : 1e12;
    return J + options_.speed_up_weight * (T - T_nom) * (T - T_nom);
  };
  descent_->iterate(cost);
  // The swing cannot end before now (plus the notice a real foot needs to come down).
  const double T = std::max(descent_->time(), elapsed + std::max(1e-9, options_.speed_up_notice));
  shift_ = std::max(shift_, swing_shift_base_ + (T_nom - T));
}

std::string to_string(SpeedUpMode mode) {
  switch (mode) {
    case SpeedUpMode::none:
      return "none";
    case SpeedUpMode::dynamics:
      return "dynamics";
    case SpeedUpMode::optimization:
      return "optimization";
  }
  return "unknown";
}

std::string to_string(StepAdjustmentMode mode) {
  switch (mode) {
    case StepAdjustmentMode::none:
      return "none";
    case StepAdjustmentMode::simple:
      return "simple";
    case StepAdjustmentMode::plan_inversion:
      return "plan_inversion";
  }
  return "unknown";
}

void IcpControllerOptions::validate() const {
  if (adjusted_steps < 1)
    refuse("adjusted_steps", "an integer >= 1", std::to_string(adjusted_steps));
  if (!(simple_safety_factor > 0.0) || !std::isfinite(simple_safety_factor))
    refuse("simple_safety_factor", "a positive number", std::to_string(simple_safety_factor));
  if (!(min_swing_time > 0.0) || !std::isfinite(min_swing_time))
    refuse("min_swing_time", "a positive time", std::to_string(min_swing_time));
  if (!(speed_up_notice >= 0.0) || !std::isfinite(speed_up_notice))
    refuse("speed_up_notice", "a finite time >= 0", std::to_string(speed_up_notice));
  if (!(cop_shrink >= 0.0) || !std::isfinite(cop_shrink))
    refuse("cop_shrink", "a finite distance >= 0", std::to_string(cop_shrink));
  if (!std::isfinite(cmp_expand))
    refuse("cmp_expand", "a finite distance (negative: the robot's)", std::to_string(cmp_expand));
  if (!(speed_up_weight >= 0.0) || !std::isfinite(speed_up_weight))
    refuse("speed_up_weight", "a finite weight >= 0", std::to_string(speed_up_weight));
  descent.validate();
}

std::string IcpControllerOptions::variant_name() const {
  std::string s = "icp[feedback";
  if (angular_momentum) s += ",am";
  if (speed_up != SpeedUpMode::none) s += ",speedup=" + to_string(speed_up);
  if (step_adjustment != StepAdjustmentMode::none) s += ",steps=" + to_string(step_adjustment);
  return s + "]";
}

std::unique_ptr<dynamics::WalkingController> make_icp_controller(
    const IcpControllerOptions& options, std::optional<reachability::Terrain> terrain) {
  return std::make_unique<IcpWalkingController>(options, std::move(terrain));
}

}  // namespace fmpc::wbc
