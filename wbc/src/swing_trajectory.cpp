#include "fmpc/wbc/swing_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fmpc::wbc {

namespace {
// Bump b(u) = 64 u³(1 − u)³: zero value, slope and curvature at both ends, 1 at u = ½.
void bump(double u, double T, double& p, double& v, double& a) {
  if (u <= 0.0 || u >= 1.0) {
    p = v = a = 0.0;
    return;
  }
  const double w = 1.0 - u;
  p = 64.0 * u * u * u * w * w * w;
  const double dp = 64.0 * (3.0 * u * u * w * w * w - 3.0 * u * u * u * w * w);
  const double ddp = 64.0 * (6.0 * u * w * w * w - 18.0 * u * u * w * w + 6.0 * u * u * u * w);
  v = dp / T;
  a = ddp / (T * T);
}
}  // namespace

void SwingTrajectory::Quintic::fit(double p0, double v0, double a0, double p1, double v1, double a1,
                                   double T) {
  // Boundary values in u = t/T: derivatives scale by T and T².
  const double V0 = v0 * T, A0 = a0 * T * T, V1 = v1 * T, A1 = a1 * T * T;
  c[0] = p0;
  c[1] = V0;
  c[2] = 0.5 * A0;
  const double r0 = p1 - (c[0] + c[1] + c[2]);
  const double r1 = V1 - (c[1] + 2.0 * c[2]);
  const double r2 = A1 - 2.0 * c[2];
  // Solve for c3, c4, c5 from  c3 + c4 + c5 = r0,  3c3 + 4c4 + 5c5 = r1,  6c3 + 12c4 + 20c5 = r2.
  c[3] = 10.0 * r0 - 4.0 * r1 + 0.5 * r2;
  c[4] = -15.0 * r0 + 7.0 * r1 - r2;
  c[5] = 6.0 * r0 - 3.0 * r1 + 0.5 * r2;
}

void SwingTrajectory::Quintic::eval(double u, double T, double& p, double& v, double& a) const {
  p = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
  const double dp = c[1] + u * (2.0 * c[2] + u * (3.0 * c[3] + u * (4.0 * c[4] + u * 5.0 * c[5])));
  const double ddp = 2.0 * c[2] + u * (6.0 * c[3] + u * (12.0 * c[4] + u * 20.0 * c[5]));
  v = dp / T;
  a = ddp / (T * T);
}

SwingTrajectory::SwingTrajectory(const dynamics::FootPose& start, const dynamics::FootPose& end,
                                 double t0, double t1, const SwingSettings& settings)
    : settings_(settings),
      end_(end),
      t_start_(t0),
      t_fit_(t0),
      t1_(t1),
      t_xy_(t0 + settings.lift_fraction * (t1 - t0)),
      t_fit_xy_(t_xy_),
      t_z_(t0 + settings.drop_fraction * (t1 - t0)),
      t_fit_z_(t_z_),
      fraction_t0_(t0),
      fraction_T_(t1 - t0) {
  if (!(t1 > t0)) {
    throw std::invalid_argument("SwingTrajectory: expected touchdown time > lift-off time, got " +
                                std::to_string(t1) + " <= " + std::to_string(t0));
  }
  if (!(settings.drop_fraction >= 0.0 && settings.drop_fraction < 1.0)) {
    throw std::invalid_argument("SwingSettings: drop_fraction: expected in [0, 1), got " +
                                std::to_string(settings.drop_fraction));
  }
  if (!(settings.lift_fraction >= 0.0 && settings.lift_fraction < 1.0)) {
    throw std::invalid_argument("SwingSettings: lift_fraction: expected in [0, 1), got " +
                                std::to_string(settings.lift_fraction));
  }
  if (!(settings.height >= 0.0) || !(settings.touchdown_velocity >= 0.0)) {
    throw std::invalid_argument(
        "SwingSettings: expected height >= 0 and touchdown_velocity >= 0, got " +
        std::to_string(settings.height) + " and " + std::to_string(settings.touchdown_velocity));
  }
  fit_base(start.position, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), start.yaw, 0.0, 0.0,
           t0);
}

void SwingTrajectory::fit_base(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                               const Eigen::Vector3d& a, double yaw, double yaw_rate,
                               double yaw_acc, double t) {
  t_fit_ = t;
  t_fit_xy_ = std::max(t, t_xy_);
  t_fit_z_ = std::max(t, t_z_);
  const double T_xy = t1_ - t_fit_xy_;
  const double T_z = t1_ - t_fit_z_;
  // Before t_z_ the straight-line height is the start's, at rest (as x, y before t_xy_); after
  // a retime before the drop, pre_z_ brings it to rest at pre_z_rest_ by t_z_.
  if (pre_z_active_ && t < t_z_) {
    base_[2].fit(pre_z_rest_, 0.0, 0.0, end_.position.z(), -settings_.touchdown_velocity, 0.0, T_z);
  } else {
    base_[2].fit(p.z(), v.z(), a.z(), end_.position.z(), -settings_.touchdown_velocity, 0.0, T_z);
  }
  // Before t_xy_ the horizontal state is the start at rest, so fitting from it over
  // [t_fit_xy_, t1] is continuous.
  for (int k = 0; k < 2; ++k) {
    base_[static_cast<std::size_t>(k)].fit(p[k], v[k], a[k], end_.position[k], 0.0, 0.0, T_xy);
  }
  base_[3].fit(yaw, yaw_rate, yaw_acc, end_.yaw, 0.0, 0.0, T_xy);
}

void SwingTrajectory::retarget(const dynamics::FootPose& end, double time) {
  // Too late to re-plan smoothly: the foot is in its final descent (5.4.2), whose position
  // follows end_; moving end_ now would make the reference jump, so the descent keeps its
  // touchdown point.
  if (time >= t1_ - 1e-3) return;
  const SwingSample s = base_sample(time);
  end_ = end;
  fit_base(s.position, s.velocity, s.acceleration, s.yaw, s.yaw_rate, s.yaw_acceleration,
           std::max(time, t_fit_));
}

void SwingTrajectory::retime(double touchdown_time, double time) {
  if (touchdown_time == t1_) return;
  // As retarget: the final descent (5.4.2) is not re-planned.
  if (time >= t1_ - 1e-3) return;
  if (!(touchdown_time > time)) {
    throw std::invalid_argument("SwingTrajectory::retime: expected touchdown time > " +
                                std::to_string(time) + ", got " + std::to_string(touchdown_time));
  }
  const double t = std::max(time, t_start_);
  const SwingSample full = sample(t);
  // The fraction keeps its value u at t and reaches 1 at the new touchdown; the bump, a function
  // of the fraction, runs its remaining part over the new remaining time.
  const double u = fraction(t);
  const double T = (touchdown_time - t) / (1.0 - u);
  fraction_t0_ = t - u * T;
  fraction_T_ = T;
  t1_ = touchdown_time;
  // The lift (lift_fraction) and drop (drop_fraction) phases, if still to come, start at the
  // same fraction of the re-timed swing. Before them the axes are at rest, so a fit that starts
  // there is continuous.
  if (t < t_xy_) t_xy_ = t + (settings_.lift_fraction - u) * T;
  const bool before_drop = t < t_z_;
  if (before_drop) t_z_ = t + (settings_.drop_fraction - u) * T;
  // The base path is what remains of the reference once the re-timed bump is taken out, so
  // base + bump is continuous to the acceleration at t.
  double bp, bv, ba;
  bump(u, T, bp, bv, ba);
  Eigen::Vector3d p = full.position, v = full.velocity, a = full.acceleration;
  p.z() -= settings_.height * bp;
  v.z() -= settings_.height * bv;
  a.z() -= settings_.height * ba;
  if (before_drop) {
    // The base z is at rest before the drop; the bump's changed rate leaves it with (v, a),
    // brought back to rest at the same height by the time the drop starts.
    pre_z_active_ = true;
    t_pre_z_ = t;
    pre_z_rest_ = p.z();
    pre_z_.fit(p.z(), v.z(), a.z(), p.z(), 0.0, 0.0, t_z_ - t);
  }
  fit_base(p, v, a, full.yaw, full.yaw_rate, full.yaw_acceleration, t);
}

double SwingTrajectory::fraction(double time) const { return (time - fraction_t0_) / fraction_T_; }

SwingSample SwingTrajectory::base_sample(double time) const {
  SwingSample s;
  if (time >= t1_) {
    // 5.4.2: past the expected touchdown the foot keeps going down at constant speed.
    s.position = end_.position;
    s.position.z() -= settings_.touchdown_velocity * (time - t1_);
    s.velocity = Eigen::Vector3d(0.0, 0.0, -settings_.touchdown_velocity);
    s.yaw = end_.yaw;
    return s;
  }
  const double T_z = t1_ - t_fit_z_;
  const double u_z = std::clamp((time - t_fit_z_) / T_z, 0.0, 1.0);
  base_[2].eval(u_z, T_z, s.position.z(), s.velocity.z(), s.acceleration.z());
  const double T_xy = t1_ - t_fit_xy_;
  const double u_xy = std::clamp((time - t_fit_xy_) / T_xy, 0.0, 1.0);
  for (int k = 0; k < 2; ++k) {
    base_[static_cast<std::size_t>(k)].eval(u_xy, T_xy, s.position[k], s.velocity[k],
                                            s.acceleration[k]);
  }
  base_[3].eval(u_xy, T_xy, s.yaw, s.yaw_rate, s.yaw_acceleration);
  if (time < t_fit_z_) {  // before the height change starts: at rest vertically
    s.velocity.z() = 0.0;
    s.acceleration.z() = 0.0;
    if (pre_z_active_ && time >= t_pre_z_) {  // after a retime before the drop (see pre_z_)
      const double T_pre = t_z_ - t_pre_z_;
      pre_z_.eval((time - t_pre_z_) / T_pre, T_pre, s.position.z(), s.velocity.z(),
                  s.acceleration.z());
    }
  }
  if (time < t_fit_xy_) {  // before the horizontal motion starts: at rest horizontally
    s.velocity.head<2>().setZero();
    s.acceleration.head<2>().setZero();
    s.yaw_rate = 0.0;
    s.yaw_acceleration = 0.0;
  }
  return s;
}

SwingSample SwingTrajectory::sample(double time) const {
  SwingSample s = base_sample(time);
  double p, v, a;
  bump(fraction(time), fraction_T_, p, v, a);
  s.position.z() += settings_.height * p;
  s.velocity.z() += settings_.height * v;
  s.acceleration.z() += settings_.height * a;
  return s;
}

double lift_off_alpha(double fraction, const SwingSettings& settings) {
  const double r = settings.alpha_ramp_fraction;
  const double s = r > 0.0 ? std::clamp(fraction / r, 0.0, 1.0) : 1.0;
  const double smooth = s * s * (3.0 - 2.0 * s);
  return settings.alpha_start + (1.0 - settings.alpha_start) * smooth;
}

double late_swing_weight_factor(double t_late, const SwingSettings& settings) {
  return 1.0 + settings.swing_weight_rate * std::max(0.0, t_late);
}

double late_pelvis_weight_factor(double t_late, const SwingSettings& settings) {
  return std::max(settings.pelvis_weight_floor,
                  1.0 - settings.pelvis_weight_rate * std::max(0.0, t_late));
}

}  // namespace fmpc::wbc
