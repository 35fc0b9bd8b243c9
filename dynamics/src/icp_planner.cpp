#include "fmpc/dynamics/icp_planner.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fmpc/dynamics/lipm.hpp"
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::dynamics {
namespace {

using miqp::refuse;

void check_duration(const std::string& field, double v) {
  if (!std::isfinite(v) || v < 0.0) refuse(field, "a non-negative duration", v);
}

void check_durations(const std::string& field, const StepDurations& d) {
  check_duration(field + ".initial_transfer", d.initial_transfer);
  check_duration(field + ".end_transfer", d.end_transfer);
  check_duration(field + ".initial_swing", d.initial_swing);
  check_duration(field + ".end_swing", d.end_swing);
  if (!(d.swing() > 0.0)) refuse(field + ".swing", "a positive swing time", d.swing());
}

Eigen::Vector2d foot_frame_point(const FootPose& foot, double x, double y) {
  const double c = std::cos(foot.yaw);
  const double s = std::sin(foot.yaw);
  return foot.position.head<2>() + Eigen::Vector2d(c * x - s * y, s * x + c * y);
}

// A constant-CMP interval of the unsmoothed plan, from its switch time to the next one.
struct CmpHold {
  double start = 0.0;
  Eigen::Vector2d cmp = Eigen::Vector2d::Zero();
  Eigen::Vector2d dcm_start = Eigen::Vector2d::Zero();  // corner point at the switch
};

}  // namespace

std::string to_string(IcpSegmentKind kind) {
  switch (kind) {
    case IcpSegmentKind::exponential:
      return "exponential";
    case IcpSegmentKind::cubic:
      return "cubic";
    case IcpSegmentKind::hold:
      return "hold";
  }
  return "unknown";
}

void IcpPlannerSettings::validate() const {
  if (!std::isfinite(omega) || omega <= 0.0) refuse("omega", "a positive frequency", omega);
  const double values[] = {sole_center_x, sole_center_y, heel_cmp_x, toe_cmp_x, cmp_inward};
  const char* names[] = {"sole_center_x", "sole_center_y", "heel_cmp_x", "toe_cmp_x", "cmp_inward"};
  for (int i = 0; i < 5; ++i) {
    if (!std::isfinite(values[i])) refuse(names[i], "a finite offset", values[i]);
  }
  if (!(transfer_split >= 0.0 && transfer_split <= 1.0)) {
    refuse("transfer_split", "a fraction in [0, 1]", transfer_split);
  }
  if (!(swing_split > 0.0 && swing_split < 1.0)) {
    refuse("swing_split", "a fraction in (0, 1)", swing_split);
  }
  check_duration("heel_toe_blend", heel_toe_blend);
}

IcpPlannerSettings IcpPlannerSettings::for_robot(const RobotDescription& robot) {
  robot.validate();
  IcpPlannerSettings s;
  s.omega = omega_from_height(robot.com_height);
  s.sole_center_x = robot.sole_center_x();
  s.sole_center_y = robot.sole_center_y();
  // Heel and toe CMPs a quarter of the way in from each end of the sole.
  s.heel_cmp_x = -0.25 * robot.foot_length;
  s.toe_cmp_x = 0.25 * robot.foot_length;
  return s;
}

Eigen::Matrix<double, 2, 4> cubic_hermite(const Eigen::Vector2d& p0, const Eigen::Vector2d& v0,
                                          const Eigen::Vector2d& p1, const Eigen::Vector2d& v1,
                                          double duration) {
  if (!(duration > 0.0)) refuse("duration", "a positive duration", duration);
  const double t = duration;
  Eigen::Matrix<double, 2, 4> c;
  c.col(0) = p0;
  c.col(1) = v0;
  c.col(2) = (3.0 * (p1 - p0) / t - 2.0 * v0 - v1) / t;
  c.col(3) = (2.0 * (p0 - p1) / t + v0 + v1) / (t * t);
  return c;
}

IcpPlanner::IcpPlanner(const FootstepPlan& plan, const IcpPlannerSettings& settings,
                       std::optional<Eigen::Vector2d> initial_dcm)
    : plan_(plan), settings_(settings) {
  plan_.validate();
  settings_.validate();
  // A step's own split (set by a timing optimization) overrides the settings' one.
  auto split = [](double own, double fallback) { return std::isnan(own) ? fallback : own; };
  for (const Step& s : plan_.steps) {
    StepDurations d;
    d.initial_transfer = split(s.transfer_split, settings_.transfer_split) * s.transfer_time;
    d.end_transfer = s.transfer_time - d.initial_transfer;
    d.initial_swing = split(s.swing_split, settings_.swing_split) * s.swing_time;
    d.end_swing = s.swing_time - d.initial_swing;
    durations_.push_back(d);
  }
  const double fs = split(plan_.final_transfer_split, settings_.transfer_split);
  final_durations_ =
      Eigen::Vector2d(fs * plan_.final_transfer_time, (1.0 - fs) * plan_.final_transfer_time);
  const Eigen::Vector2d lc =
      foot_frame_point(plan_.initial_left, settings_.sole_center_x, settings_.sole_center_y);
  const Eigen::Vector2d rc =
      foot_frame_point(plan_.initial_right, settings_.sole_center_x, -settings_.sole_center_y);
  initial_dcm_ = initial_dcm.value_or(0.5 * (lc + rc));
  if (!initial_dcm_.allFinite()) refuse("initial_dcm", "a finite point", initial_dcm_.norm());
  replan();
}

Eigen::Vector2d IcpPlanner::heel_cmp(const FootPose& foot, Side side) const {
  // Right-foot offsets mirror the left foot's about the foot's x axis.
  const double sign = side == Side::left ? 1.0 : -1.0;
  return foot_frame_point(foot, settings_.sole_center_x + settings_.heel_cmp_x,
                          sign * (settings_.sole_center_y - settings_.cmp_inward));
}

Eigen::Vector2d IcpPlanner::toe_cmp(const FootPose& foot, Side side) const {
  const double sign = side == Side::left ? 1.0 : -1.0;
  return foot_frame_point(foot, settings_.sole_center_x + settings_.toe_cmp_x,
                          sign * (settings_.sole_center_y - settings_.cmp_inward));
}

const StepDurations& IcpPlanner::step_durations(std::size_t i) const {
  if (i >= durations_.size()) {
    refuse("step index", "below " + std::to_string(durations_.size()), static_cast<double>(i));
  }
  return durations_[i];
}

void IcpPlanner::set_step_durations(std::size_t i, const StepDurations& durations) {
  step_durations(i);
  check_durations("durations", durations);
  const StepDurations old = durations_[i];
  durations_[i] = durations;
  try {
    replan();
  } catch (...) {
    durations_[i] = old;  // keep the last valid plan
    replan();
    throw;
  }
}

void IcpPlanner::set_final_transfer_durations(const Eigen::Vector2d& d) {
  check_duration("final_transfer_durations[0]", d[0]);
  check_duration("final_transfer_durations[1]", d[1]);
  if (!(d.sum() > 0.0)) refuse("final_transfer_durations", "a positive final transfer", d.sum());
  final_durations_ = d;
  replan();
}

Eigen::VectorXd IcpPlanner::timing_vector() const {
  Eigen::VectorXd v(4 * static_cast<Eigen::Index>(durations_.size()));
  for (std::size_t i = 0; i < durations_.size(); ++i) {
    const Eigen::Index k = 4 * static_cast<Eigen::Index>(i);
    v[k] = durations_[i].initial_transfer;
    v[k + 1] = durations_[i].end_transfer;
    v[k + 2] = durations_[i].initial_swing;
    v[k + 3] = durations_[i].end_swing;
  }
  return v;
}

void IcpPlanner::set_timing_vector(const Eigen::Ref<const Eigen::VectorXd>& timing) {
  if (timing.size() != 4 * static_cast<Eigen::Index>(durations_.size())) {
    refuse("timing", "a vector of " + std::to_string(4 * durations_.size()) + " durations",
           static_cast<double>(timing.size()));
  }
  std::vector<StepDurations> d(durations_.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    const Eigen::Index k = 4 * static_cast<Eigen::Index>(i);
    d[i] = {timing[k], timing[k + 1], timing[k + 2], timing[k + 3]};
    check_durations("timing[step " + std::to_string(i) + "]", d[i]);
  }
  std::swap(durations_, d);
  try {
    replan();
  } catch (...) {
    std::swap(durations_, d);  // keep the last valid plan
    replan();
    throw;
  }
}

double IcpPlanner::transfer_start(std::size_t i) const {
  if (i > durations_.size()) {
    refuse("step index", "at most " + std::to_string(durations_.size()), static_cast<double>(i));
  }
  return transfer_start_[i];
}

double IcpPlanner::swing_start(std::size_t i) const {
  return transfer_start(i) + step_durations(i).transfer();
}

Eigen::Vector2d IcpPlanner::touchdown_dcm(std::size_t i) const {
  return sample(swing_start(i) + step_durations(i).swing()).dcm;
}

void IcpPlanner::replan() {
  const double w = settings_.omega;
  const std::size_t n = durations_.size();
  // The first transfer carries the ICP from rest onto the first stance foot; without it the
  // reference would jump.
  const double first = n > 0 ? durations_[0].transfer() : final_durations_.sum();
  if (!(first > 0.0)) refuse("first transfer time", "a positive duration", first);
  transfer_start_.assign(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    transfer_start_[i + 1] = transfer_start_[i] + durations_[i].transfer() + durations_[i].swing();
  duration_ = transfer_start_[n] + final_durations_.sum();

  // Final rest: midpoint of the final feet's sole centres.
  const FootPose lf = plan_.foot_before(Side::left, n);
  const FootPose rf = plan_.foot_before(Side::right, n);
  final_dcm_ = 0.5 * (foot_frame_point(lf, settings_.sole_center_x, settings_.sole_center_y) +
                      foot_frame_point(rf, settings_.sole_center_x, -settings_.sole_center_y));

  // 1. The unsmoothed plan: heel and toe holds of every stance foot, then the final rest.
  std::vector<CmpHold> holds;
  std::vector<Side> stance_side(n);
  std::vector<FootPose> stance(n);
  for (std::size_t i = 0; i < n; ++i) {
    stance_side[i] = opposite(plan_.steps[i].side);
    stance[i] = plan_.foot_before(stance_side[i], i);
    const double sw = transfer_start_[i] + durations_[i].transfer();
    holds.push_back({transfer_start_[i] + durations_[i].initial_transfer,
                     heel_cmp(stance[i], stance_side[i]), Eigen::Vector2d::Zero()});
    holds.push_back({sw + durations_[i].initial_swing, toe_cmp(stance[i], stance_side[i]),
                     Eigen::Vector2d::Zero()});
  }
  holds.push_back({transfer_start_[n] + final_durations_[0], final_dcm_, final_dcm_});
  // Corner points backward from the final rest (4.3 solved for the start of each hold).
  for (std::size_t j = holds.size() - 1; j-- > 0;) {
    const double T = holds[j + 1].start - holds[j].start;
    holds[j].dcm_start = holds[j].cmp + std::exp(-w * T) * (holds[j + 1].dcm_start - holds[j].cmp);
  }
  corners_.clear();
  for (std::size_t j = 0; j < holds.size(); ++j) {
    IcpCorner c;
    c.time = holds[j].start;
    c.dcm = holds[j].dcm_start;
    c.cmp_before = j == 0 ? initial_dcm_ : holds[j - 1].cmp;
    c.cmp_after = holds[j].cmp;
    corners_.push_back(c);
  }
  // ICP state on hold j at time t (exponential about its CMP, 4.3).
  auto on_hold = [&](std::size_t j, double t, Eigen::Vector2d& p, Eigen::Vector2d& v) {
    const double e = std::exp(w * (t - holds[j].start));
    p = holds[j].cmp + e * (holds[j].dcm_start - holds[j].cmp);
    v = w * (p - holds[j].cmp);
  };

  // 2. Segments in time order.
  segments_.clear();
  auto add_cubic = [&](double t0, double t1, const Eigen::Vector2d& p0, const Eigen::Vector2d& v0,
                       const Eigen::Vector2d& p1, const Eigen::Vector2d& v1, PhaseKind ph,
                       std::size_t step) {
    if (!(t1 > t0)) return;
    IcpSegment s;
    s.kind = IcpSegmentKind::cubic;
    s.t_begin = t0;
    s.t_end = t1;
    s.phase = ph;
    s.step_index = step;
    s.dcm_begin = p0;
    s.dcm_velocity_begin = v0;
    s.dcm_end = p1;
    s.dcm_velocity_end = v1;
    s.coefficients = cubic_hermite(p0, v0, p1, v1, t1 - t0);
    segments_.push_back(s);
  };
  auto add_exponential = [&](std::size_t j, double t0, double t1, PhaseKind ph, std::size_t step) {
    if (!(t1 > t0)) return;
    IcpSegment s;
    s.kind = IcpSegmentKind::exponential;
    s.t_begin = t0;
    s.t_end = t1;
    s.phase = ph;
    s.step_index = step;
    s.cmp = holds[j].cmp;
    on_hold(j, t0, s.dcm_begin, s.dcm_velocity_begin);
    on_hold(j, t1, s.dcm_end, s.dcm_velocity_end);
    segments_.push_back(s);
  };
  Eigen::Vector2d prev_p = initial_dcm_;
  Eigen::Vector2d prev_v = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t heel = 2 * i;
    const std::size_t toe = 2 * i + 1;
    const double t_ds0 = transfer_start_[i];
    const double t_ss0 = t_ds0 + durations_[i].transfer();
    const double t_ss1 = t_ss0 + durations_[i].swing();
    // Double support: cubic from the previous state to the heel exponential (3.5, 3.6).
    Eigen::Vector2d p1, v1;
    on_hold(heel, t_ss0, p1, v1);
    if (t_ss0 > t_ds0) {
      if (i > 0) on_hold(heel - 1, t_ds0, prev_p, prev_v);
      add_cubic(t_ds0, t_ss0, prev_p, prev_v, p1, v1, PhaseKind::transfer, i);
    }
    // Swing: heel exponential, cubic blend around the heel-to-toe switch, toe exponential.
    const double t_switch = holds[toe].start;
    const double half = 0.5 * std::min({settings_.heel_toe_blend, 2.0 * durations_[i].initial_swing,
                                        2.0 * durations_[i].end_swing});
    add_exponential(heel, t_ss0, t_switch - half, PhaseKind::swing, i);
    if (half > 0.0) {
      Eigen::Vector2d a, va, b, vb;
      on_hold(heel, t_switch - half, a, va);
      on_hold(toe, t_switch + half, b, vb);
      add_cubic(t_switch - half, t_switch + half, a, va, b, vb, PhaseKind::swing, i);
    }
    add_exponential(toe, t_switch + half, t_ss1, PhaseKind::swing, i);
    on_hold(toe, t_ss1, prev_p, prev_v);
  }
  // Final transfer: cubic to the resting point with zero velocity, then hold.
  add_cubic(transfer_start_[n], duration_, prev_p, prev_v, final_dcm_, Eigen::Vector2d::Zero(),
            PhaseKind::final_transfer, n);
  IcpSegment rest;
  rest.kind = IcpSegmentKind::hold;
  rest.t_begin = duration_;
  rest.t_end = duration_;
  rest.phase = PhaseKind::final_transfer;
  rest.step_index = n;
  rest.cmp = final_dcm_;
  rest.dcm_begin = rest.dcm_end = final_dcm_;
  segments_.push_back(rest);

  // 3. Analytic CoM from rest at the initial ICP, segment by segment (4.5, 4.7).
  Eigen::Vector2d com = initial_dcm_;
  for (IcpSegment& s : segments_) {
    s.com_begin = com;
    const double T = s.t_end - s.t_begin;
    if (s.kind == IcpSegmentKind::cubic) {
      com = com_cubic_icp(com, s.coefficients, w, T);
    } else {
      com = com_constant_cmp(com, s.dcm_begin, s.cmp, w, T);
    }
  }
}

const IcpSegment& IcpPlanner::segment_at(double t) const {
  // Segments are contiguous; the last one (hold) covers everything after the plan.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double v, const IcpSegment& s) { return v < s.t_end; });
  if (it == segments_.end()) return segments_.back();
  return *it;
}

IcpSample IcpPlanner::sample(double t) const {
  const double w = settings_.omega;
  IcpSample out;
  if (t < 0.0) {  // before the plan: at rest on the initial ICP
    out.dcm = initial_dcm_;
    out.cmp = initial_dcm_;
    out.com = initial_dcm_;
    return out;
  }
  const IcpSegment& s = segment_at(t);
  const double tau = std::max(0.0, t - s.t_begin);
  switch (s.kind) {
    case IcpSegmentKind::cubic: {
      const Eigen::Matrix<double, 2, 4>& c = s.coefficients;
      out.dcm = ((c.col(3) * tau + c.col(2)) * tau + c.col(1)) * tau + c.col(0);
      out.dcm_velocity = (3.0 * c.col(3) * tau + 2.0 * c.col(2)) * tau + c.col(1);
      out.cmp = cmp_from_icp(out.dcm, out.dcm_velocity, w);  // eq. 3.3
      out.com = com_cubic_icp(s.com_begin, c, w, tau);
      break;
    }
    case IcpSegmentKind::exponential:
    case IcpSegmentKind::hold:
      out.dcm = dcm_evolve(s.dcm_begin, s.cmp, w, tau);
      out.dcm_velocity = dcm_velocity(out.dcm, s.cmp, w);
      out.cmp = s.cmp;
      out.com = com_constant_cmp(s.com_begin, s.dcm_begin, s.cmp, w, tau);
      break;
  }
  out.com_velocity = com_velocity_from_dcm(out.com, out.dcm, w);  // eq. 2.6
  return out;
}

}  // namespace fmpc::dynamics
