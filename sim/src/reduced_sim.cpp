#include "fmpc/sim/reduced_sim.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "fmpc/dynamics/capturability.hpp"
#include "fmpc/miqp/refuse.hpp"
#include "fmpc/reachability/support.hpp"

namespace fmpc::sim {
namespace {

using dynamics::FootPose;
using dynamics::Side;

using miqp::refuse;

int idx(Side s) { return s == Side::left ? 0 : 1; }

// The sole of one foot in its own frame; the right foot mirrors the lateral extents.
reachability::FootShape sole(const dynamics::RobotDescription& r, Side side) {
  if (side == Side::left) return {r.sole_x_min, r.sole_x_max, r.sole_y_min, r.sole_y_max};
  return {r.sole_x_min, r.sole_x_max, -r.sole_y_max, -r.sole_y_min};
}

reachability::FootContact contact_of(const dynamics::RobotDescription& r, Side side,
                                     const FootPose& pose) {
  reachability::FootContact c;
  c.pose.position = pose.position.head<2>();
  c.pose.yaw = pose.yaw;
  c.shape = sole(r, side);
  return c;
}

reachability::ConvexPolygon both_feet(const dynamics::RobotDescription& r, const FootPose& left,
                                      const FootPose& right) {
  return reachability::support_polygon(
      {contact_of(r, Side::left, left), contact_of(r, Side::right, right)});
}

Eigen::Vector2d sole_centre(const dynamics::RobotDescription& r, Side side, const FootPose& p) {
  const double cy = side == Side::left ? r.sole_center_y() : -r.sole_center_y();
  return p.position.head<2>() +
         reachability::rotation(p.yaw) * Eigen::Vector2d(r.sole_center_x(), cy);
}

// Quintic from (p0, v0, a0) to (pf, 0, 0) over T, evaluated at tau: the swing foot's horizontal
// trajectory, re-planned every simulator step so that a moving target is followed smoothly.
void quintic_step(Eigen::Vector2d& p, Eigen::Vector2d& v, Eigen::Vector2d& a,
                  const Eigen::Vector2d& pf, double T, double tau) {
  const Eigen::Vector2d d = pf - p - v * T - 0.5 * a * T * T;
  const Eigen::Vector2d dv = -v - a * T;
  const Eigen::Vector2d da = -a;
  const Eigen::Vector2d c3 = (10.0 * d - 4.0 * dv * T + 0.5 * da * T * T) / (T * T * T);
  const Eigen::Vector2d c4 = (-15.0 * d + 7.0 * dv * T - da * T * T) / (T * T * T * T);
  const Eigen::Vector2d c5 = (6.0 * d - 3.0 * dv * T + 0.5 * da * T * T) / (T * T * T * T * T);
  const double t2 = tau * tau, t3 = t2 * tau, t4 = t3 * tau, t5 = t4 * tau;
  const Eigen::Vector2d p1 = p + v * tau + 0.5 * a * t2 + c3 * t3 + c4 * t4 + c5 * t5;
  const Eigen::Vector2d v1 = v + a * tau + 3.0 * c3 * t2 + 4.0 * c4 * t3 + 5.0 * c5 * t4;
  const Eigen::Vector2d a1 = a + 6.0 * c3 * tau + 12.0 * c4 * t2 + 20.0 * c5 * t3;
  p = p1;
  v = v1;
  a = a1;
}

}  // namespace

Push Push::from_polar(double magnitude, double direction, double start, double duration) {
  Push p;
  p.force = magnitude * Eigen::Vector2d(std::cos(direction), std::sin(direction));
  p.start = start;
  p.duration = duration;
  return p;
}

void Push::validate() const {
  if (!force.allFinite()) refuse("push.force", "finite components", force.norm());
  if (!std::isfinite(start)) refuse("push.start", "a finite time", start);
  if (!(duration >= 0.0) || !std::isfinite(duration))
    refuse("push.duration", "a finite duration >= 0", duration);
}

std::string to_string(FallReason reason) {
  switch (reason) {
    case FallReason::none:
      return "none";
    case FallReason::not_capturable:
      return "not_capturable";
    case FallReason::step_out_of_reach:
      return "step_out_of_reach";
    case FallReason::step_off_terrain:
      return "step_off_terrain";
    case FallReason::not_at_rest:
      return "not_at_rest";
  }
  return "unknown";
}

void ReducedSimSettings::validate() const {
  if (!(dt > 0.0) || !std::isfinite(dt)) refuse("sim.dt", "a positive step", dt);
  if (!(swing_height >= 0.0) || !std::isfinite(swing_height))
    refuse("sim.swing_height", "a finite height >= 0", swing_height);
  if (!(capture_min_step_time >= 0.0) || !std::isfinite(capture_min_step_time))
    refuse("sim.capture_min_step_time", "a finite time >= 0", capture_min_step_time);
  if (!(rest_tolerance >= 0.0) || !std::isfinite(rest_tolerance))
    refuse("sim.rest_tolerance", "a finite distance >= 0", rest_tolerance);
  if (!(reach_tolerance >= 0.0) || !std::isfinite(reach_tolerance))
    refuse("sim.reach_tolerance", "a finite distance >= 0", reach_tolerance);
  if (!std::isfinite(cmp_margin)) refuse("sim.cmp_margin", "a finite distance", cmp_margin);
}

ReducedSimulator::ReducedSimulator(const dynamics::RobotDescription& robot,
                                   const dynamics::FootstepPlan& plan,
                                   const ReducedSimSettings& settings, std::vector<Push> pushes,
                                   std::optional<reachability::Terrain> terrain,
                                   std::optional<Eigen::Vector2d> initial_com_xy)
    : robot_((robot.validate(), robot)),
      plan_((plan.validate(), plan)),
      settings_((settings.validate(), settings)),
      pushes_(std::move(pushes)),
      terrain_(std::move(terrain)),
      heights_(dynamics::ComHeightPlan::from_plan(plan, robot.com_height)),
      omega_(dynamics::plan_omega_trajectory(heights_, plan.duration())),
      support_(both_feet(robot, plan.initial_left, plan.initial_right)),
      support_expanded_(support_) {
  for (const Push& p : pushes_) p.validate();
  feet_[0] = plan_.initial_left;
  feet_[1] = plan_.initial_right;
  const Eigen::Vector2d mid = 0.5 * (sole_centre(robot_, Side::left, feet_[0]) +
                                     sole_centre(robot_, Side::right, feet_[1]));
  const Eigen::Vector2d xy = initial_com_xy.value_or(mid);
  if (!xy.allFinite()) refuse("initial_com_xy", "a finite point", xy.norm());
  const dynamics::HeightSample z = heights_.com(0.0);
  state_.com = Eigen::Vector3d(xy.x(), xy.y(), z.z);
  state_.com_velocity = Eigen::Vector3d(0.0, 0.0, z.zd);
  cop_ = xy;
  cmp_ = xy;
  update_support();
}

double ReducedSimulator::cmp_margin() const {
  return settings_.cmp_margin >= 0.0
             ? settings_.cmp_margin
             : std::max(robot_.cmp_margin, robot_.cmp_margin_plan_inversion);
}

double ReducedSimulator::omega() const { return omega_.omega(state_.time); }

Eigen::Vector3d ReducedSimulator::dcm() const {
  return state_.com + state_.com_velocity / omega();  // 2.2 with omega(t)
}

Eigen::Vector2d ReducedSimulator::push_at(double t) const {
  Eigen::Vector2d f = Eigen::Vector2d::Zero();
  for (const Push& p : pushes_) {
    if (t >= p.start && t < p.start + p.duration) f += p.force;
  }
  return f;
}

void ReducedSimulator::update_support() {
  if (in_swing_) {
    const Side st = dynamics::opposite(swing_side_);
    support_ = reachability::support_polygon({contact_of(robot_, st, feet_[idx(st)])});
  } else {
    support_ = both_feet(robot_, feet_[0], feet_[1]);
  }
  support_expanded_ = support_.expand(cmp_margin());
}

dynamics::WalkingObservation ReducedSimulator::observe() const {
  dynamics::WalkingObservation o;
  o.time = state_.time;
  o.com = state_.com;
  o.com_velocity = state_.com_velocity;
  o.omega = omega();
  o.omega_dot = omega_.omega_dot(state_.time);
  o.dcm = dcm();
  o.left_foot = feet_[0];
  o.right_foot = feet_[1];
  o.left_contact = contact_[0];
  o.right_contact = contact_[1];
  o.steps_completed = steps_completed_;
  o.in_swing = in_swing_;
  o.swing_side = swing_side_;
  o.phase_start_time = phase_start_;
  o.cop = cop_;
  o.cmp = cmp_;
  return o;
}

void ReducedSimulator::fall(FallReason reason) {
  if (fall_reason_ != FallReason::none) return;
  fall_reason_ = reason;
  fall_time_ = state_.time;
}

void ReducedSimulator::step(const dynamics::WalkingCommand& command) {
  if (fallen()) return;
  const double dt = settings_.dt;
  const double t0 = state_.time;

  // CoP clipped to the support polygon; the moment offset keeps the CMP within the polygon
  // expanded by the CMP margin (angular momentum bound).
  cop_ = support_.nearest_point(command.cop);
  cmp_ = support_expanded_.nearest_point(cop_ + (command.cmp - command.cop));
  cmp_outside_ = std::max(0.0, support_.signed_distance(cmp_));
  push_ = push_at(t0);

  // Horizontal CoM: x'' = alpha^2(t) (x - r_cmp) + F/m with alpha^2 = (z'' + g)/(z - z_ecmp)
  // (2.10-2.11: the eCMP at the support height, so omega^2 - omega' = alpha^2), integrated by
  // RK4 with the CMP and the push held over the step.
  const Eigen::Vector2d accel_push = push_ / robot_.mass;
  const auto alpha2 = [this](double t) {
    const dynamics::HeightSample c = heights_.com(t);
    const dynamics::HeightSample s = heights_.support(t);
    return (c.zdd + dynamics::kGravity) / (c.z - s.z);
  };
  const auto rhs = [&](double t, const Eigen::Vector4d& s) {
    Eigen::Vector4d d;
    d.head<2>() = s.tail<2>();
    d.tail<2>() = alpha2(t) * (s.head<2>() - cmp_) + accel_push;
    return d;
  };
  Eigen::Vector4d s;
  s << state_.com.head<2>(), state_.com_velocity.head<2>();
  const Eigen::Vector4d k1 = rhs(t0, s);
  const Eigen::Vector4d k2 = rhs(t0 + 0.5 * dt, s + 0.5 * dt * k1);
  const Eigen::Vector4d k3 = rhs(t0 + 0.5 * dt, s + 0.5 * dt * k2);
  const Eigen::Vector4d k4 = rhs(t0 + dt, s + dt * k3);
  s += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  // Step count times dt (not repeated addition) keeps the clock free of drift.
  ++ticks_;
  const double t1 = static_cast<double>(ticks_) * dt;
  const dynamics::HeightSample z = heights_.com(t1);
  state_.com = Eigen::Vector3d(s[0], s[1], z.z);
  state_.com_velocity = Eigen::Vector3d(s[2], s[3], z.zd);
  state_.time = t1;

  // Swing foot: follow the latest command for the step in the air, land at its touchdown time.
  const dynamics::StepCommand& sc = command.step;
  if (in_swing_) {
    if (sc.active && sc.index == steps_completed_ && sc.side == swing_side_) {
      swing_target_ = sc.target;
      swing_touchdown_ = sc.touchdown_time;
    }
    advance_swing_foot(t1);
    if (t1 >= swing_touchdown_ - 0.5 * dt) touch_down();
  } else if (sc.active && sc.index == steps_completed_ && sc.index < plan_.steps.size() &&
             t1 >= sc.lift_off_time - 0.5 * dt) {
    in_swing_ = true;
    swing_side_ = sc.side;
    contact_[idx(sc.side)] = false;
    swing_lift_ = feet_[idx(sc.side)];
    swing_lift_time_ = t1;
    swing_target_ = sc.target;
    swing_touchdown_ = sc.touchdown_time;
    swing_vel_.setZero();
    swing_acc_.setZero();
    phase_start_ = t1;
    update_support();
  }
  if (!fallen()) check_capturable();
}

void ReducedSimulator::advance_swing_foot(double t_next) {
  FootPose& f = feet_[idx(swing_side_)];
  const double dt = settings_.dt;
  const double remaining = std::max(swing_touchdown_ - (t_next - dt), dt);
  Eigen::Vector2d p = f.position.head<2>();
  quintic_step(p, swing_vel_, swing_acc_, swing_target_.position.head<2>(), remaining, dt);
  // Height: blend from the lift-off height to the landing height plus a bump of
  // `swing_height` at mid-swing, by the fraction of the (current) swing duration.
  const double total = std::max(swing_touchdown_ - swing_lift_time_, dt);
  const double u = std::clamp((t_next - swing_lift_time_) / total, 0.0, 1.0);
  const double z_land = swing_target_.position.z();
  const double blend = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  const double bump = 16.0 * u * u * (1.0 - u) * (1.0 - u);
  f.position = Eigen::Vector3d(
      p.x(), p.y(),
      swing_lift_.position.z() + (z_land - swing_lift_.position.z()) * blend +
          (settings_.swing_height + 0.5 * std::abs(z_land - swing_lift_.position.z())) * bump);
  f.yaw = swing_lift_.yaw + (swing_target_.yaw - swing_lift_.yaw) * blend;
}

void ReducedSimulator::touch_down() {
  const Side side = swing_side_;
  FootPose& f = feet_[idx(side)];
  f.yaw = swing_target_.yaw;
  double z = swing_target_.position.z();
  bool off_terrain = false;
  if (terrain_) {
    const std::optional<double> h = terrain_->height_at(f.position.head<2>());
    if (h) {
      z = *h;
    } else {
      off_terrain = true;
    }
  }
  f.position.z() = z;
  contact_[idx(side)] = true;
  in_swing_ = false;
  phase_start_ = state_.time;
  Touchdown td;
  td.index = steps_completed_;
  td.side = side;
  td.pose = f;
  td.target = swing_target_;
  td.time = state_.time;
  touchdowns_.push_back(td);
  ++steps_completed_;
  update_support();

  // Reach: the landed ankle in the stance foot's frame, lateral distance toward the swing side.
  const FootPose& st = feet_[idx(dynamics::opposite(side))];
  const Eigen::Vector2d d =
      reachability::rotation(st.yaw).transpose() * (f.position.head<2>() - st.position.head<2>());
  const double lateral = side == Side::left ? d.y() : -d.y();
  const double tol = settings_.reach_tolerance;
  if (off_terrain) {
    fall(FallReason::step_off_terrain);
  } else if (d.x() < robot_.reach_x_min - tol || d.x() > robot_.reach_x_max + tol ||
             lateral < robot_.reach_y_min - tol || lateral > robot_.reach_y_max + tol) {
    fall(FallReason::step_out_of_reach);
  }
}

void ReducedSimulator::check_capturable() {
  const Eigen::Vector2d xi = dcm().head<2>();
  const std::size_t remaining = plan_.steps.size() - steps_completed_;
  if (remaining == 0) {
    // Every step has landed: beyond the CMP's reach the DCM can only diverge.
    if (support_expanded_.signed_distance(xi) > 0.0) fall(FallReason::not_capturable);
    return;
  }
  // N-step capturability (Koolen et al. 2012) about the ankle that carries the next swing,
  // with optimistic limits: the CoP anywhere within the sole's circumradius plus the CMP
  // margin, steps as long as the farthest corner of the reach box, landing capture_min_step_time
  // from now. Outside d_N no controller of this model recovers with the remaining N steps.
  const Side next_side = in_swing_ ? swing_side_ : plan_.steps[steps_completed_].side;
  const FootPose& ankle = feet_[idx(dynamics::opposite(next_side))];
  dynamics::CaptureLimits lim;
  lim.omega = omega();
  lim.min_step_time = settings_.capture_min_step_time;
  lim.max_step_length =
      std::hypot(std::max(-robot_.reach_x_min, robot_.reach_x_max), robot_.reach_y_max);
  double r = 0.0;
  for (const Eigen::Vector2d& c : sole(robot_, dynamics::opposite(next_side)).corners())
    r = std::max(r, c.norm());
  lim.cop_radius = r + cmp_margin();
  const double d = dynamics::capture_margin(lim, static_cast<int>(remaining));
  if ((xi - ankle.position.head<2>()).norm() > d) fall(FallReason::not_capturable);
}

void ReducedSimulator::finish() {
  if (fallen()) return;
  if (in_swing_ || support_.signed_distance(dcm().head<2>()) > settings_.rest_tolerance)
    fall(FallReason::not_at_rest);
}

}  // namespace fmpc::sim
