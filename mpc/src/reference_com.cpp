#include "fmpc/mpc/reference_com.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "fmpc/mpc/mpc_problem.hpp"

namespace fmpc::mpc {

namespace {

Eigen::Vector2d cop_of(const dynamics::FootPose& f, dynamics::Side side,
                       const dynamics::RobotDescription& robot, double offset) {
  return cop_point(f.position.head<2>(), f.yaw, side, robot, offset);
}

// d^k/dτ^k of the minimum-jerk blend 10τ³ − 15τ⁴ + 6τ⁵ (the profile of vrp_reference_weights).
double min_jerk_derivative(double tau, int k) {
  switch (k) {
    case 0:
      return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
    case 1:
      return tau * tau * (30.0 + tau * (-60.0 + 30.0 * tau));
    case 2:
      return tau * (60.0 + tau * (-180.0 + 120.0 * tau));
    case 3:
      return 60.0 + tau * (-360.0 + 360.0 * tau);
    case 4:
      return -360.0 + 720.0 * tau;
    case 5:
      return 720.0;
    default:
      return 0.0;
  }
}

}  // namespace

ReferenceCom::ReferenceCom(const dynamics::FootstepPlan& plan,
                           const dynamics::RobotDescription& robot, double cop_inward_offset) {
  plan.validate();
  robot.validate();
  if (!(std::isfinite(cop_inward_offset) && cop_inward_offset >= 0.0)) {
    throw std::invalid_argument("ReferenceCom: expected cop_inward_offset >= 0, got " +
                                std::to_string(cop_inward_offset));
  }
  omega_ = std::sqrt(dynamics::kGravity / robot.com_height);
  const std::size_t n = plan.steps.size();
  using dynamics::Side;
  start_ = 0.5 * (cop_of(plan.initial_left, Side::left, robot, cop_inward_offset) +
                  cop_of(plan.initial_right, Side::right, robot, cop_inward_offset));
  rest_ = 0.5 * (cop_of(plan.foot_before(Side::left, n), Side::left, robot, cop_inward_offset) +
                 cop_of(plan.foot_before(Side::right, n), Side::right, robot, cop_inward_offset));
  // The phases of the MPC's VRP reference (mpc_problem.cpp, reference_weights): each transfer
  // blends from the previous support point to the stance foot of the coming swing, the swing
  // holds it, the final transfer blends to the final feet's midpoint.
  double t = 0.0;
  Eigen::Vector2d previous = start_;
  auto add = [&](double duration, const Eigen::Vector2d& to, bool blend) {
    if (duration > 0.0) {
      Segment s;
      s.begin = t;
      s.duration = duration;
      s.from = blend ? previous : to;
      s.to = to;
      s.blend = blend;
      segments_.push_back(s);
    }
    t += duration;
    previous = to;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const Side stance = dynamics::opposite(plan.steps[i].side);
    const Eigen::Vector2d p = cop_of(plan.foot_before(stance, i), stance, robot, cop_inward_offset);
    add(plan.steps[i].transfer_time, p, true);
    add(plan.steps[i].swing_time, p, false);
  }
  add(plan.final_transfer_time, rest_, true);
  // Backward from rest (ξ = rest after the end), forward from rest at the start.
  Eigen::Vector2d xi = rest_;
  for (std::size_t k = segments_.size(); k-- > 0;) {
    segments_[k].dcm_end = xi;
    xi = dcm_on(segments_[k], segments_[k].begin);
  }
  Eigen::Vector2d x = start_;
  for (Segment& s : segments_) {
    s.com_begin = x;
    x = com_on(s, s.begin + s.duration);
  }
}

std::size_t ReferenceCom::segment_at(double t) const {
  std::size_t k = 0;
  while (k + 1 < segments_.size() && t >= segments_[k + 1].begin) ++k;
  return k;
}

Eigen::Vector2d ReferenceCom::vrp_derivative(const Segment& s, double t, int k) const {
  if (!s.blend) return k == 0 ? s.to : Eigen::Vector2d::Zero();
  const double tau = std::clamp((t - s.begin) / s.duration, 0.0, 1.0);
  const double scale = std::pow(s.duration, -k);
  const Eigen::Vector2d base = k == 0 ? s.from : Eigen::Vector2d::Zero();
  return base + (s.to - s.from) * (min_jerk_derivative(tau, k) * scale);
}

Eigen::Vector2d ReferenceCom::dcm_particular(const Segment& s, double t) const {
  // ξ_p' = Σ y^(k+1)/ω^k = ω(ξ_p − y): the series ends at the quintic's fifth derivative.
  Eigen::Vector2d out = Eigen::Vector2d::Zero();
  double w = 1.0;
  for (int k = 0; k <= 5; ++k, w /= omega_) out += w * vrp_derivative(s, t, k);
  return out;
}

Eigen::Vector2d ReferenceCom::com_particular(const Segment& s, double t) const {
  // x' = ω(ξ_p − x) has x_p = Σ_j (−1)^j ξ_p^(j)/ω^j = Σ_m y^(m)/ω^m Σ_{j≤m} (−1)^j: the even
  // derivatives only.
  const double w2 = 1.0 / (omega_ * omega_);
  return vrp_derivative(s, t, 0) + w2 * vrp_derivative(s, t, 2) + w2 * w2 * vrp_derivative(s, t, 4);
}

Eigen::Vector2d ReferenceCom::dcm_on(const Segment& s, double t) const {
  // ξ = ξ_p + e^{ω(t − t_e)} (ξ(t_e) − ξ_p(t_e)): the solution of 2.8 (constant ω) that ends at
  // the phase's end value.
  const double te = s.begin + s.duration;
  return dcm_particular(s, t) + std::exp(omega_ * (t - te)) * (s.dcm_end - dcm_particular(s, te));
}

Eigen::Vector2d ReferenceCom::com_on(const Segment& s, double t) const {
  // With ξ = ξ_p + c e^{ω(t − t_e)}: x = x_p + (c/2) e^{ω(t − t_e)} + h e^{−ω(t − t_b)}, h from
  // the CoM at the phase start.
  const double tb = s.begin, te = s.begin + s.duration;
  const Eigen::Vector2d c = s.dcm_end - dcm_particular(s, te);
  const Eigen::Vector2d h =
      s.com_begin - com_particular(s, tb) - 0.5 * std::exp(omega_ * (tb - te)) * c;
  return com_particular(s, t) + 0.5 * std::exp(omega_ * (t - te)) * c +
         std::exp(-omega_ * (t - tb)) * h;
}

Eigen::Vector2d ReferenceCom::vrp(double t) const {
  if (segments_.empty() || t <= 0.0) return start_;
  const Segment& last = segments_.back();
  if (t >= last.begin + last.duration) return rest_;
  return vrp_derivative(segments_[segment_at(t)], t, 0);
}

Eigen::Vector2d ReferenceCom::dcm(double t) const {
  if (segments_.empty()) return rest_;
  const Segment& last = segments_.back();
  if (t >= last.begin + last.duration) return rest_;
  return dcm_on(segments_[segment_at(std::max(t, 0.0))], std::max(t, 0.0));
}

Eigen::Vector2d ReferenceCom::com(double t) const {
  if (segments_.empty() || t <= 0.0) return start_;
  const Segment& last = segments_.back();
  const double tf = last.begin + last.duration;
  if (t >= tf) {
    // At rest on the final point: x' = ω(rest − x).
    const Eigen::Vector2d xf = com_on(last, tf);
    return rest_ + std::exp(-omega_ * (t - tf)) * (xf - rest_);
  }
  return com_on(segments_[segment_at(t)], t);
}

double touchdown_time(const dynamics::FootstepPlan& plan, std::size_t step) {
  if (step >= plan.steps.size()) {
    throw std::invalid_argument("touchdown_time: expected step < " +
                                std::to_string(plan.steps.size()) + ", got " +
                                std::to_string(step));
  }
  double t = 0.0;
  for (std::size_t i = 0; i <= step; ++i)
    t += plan.steps[i].transfer_time + plan.steps[i].swing_time;
  return t;
}

}  // namespace fmpc::mpc
