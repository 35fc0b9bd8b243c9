#include "fmpc/dynamics/com_height.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fmpc::dynamics {

HeightSample minimum_jerk(double u) {
  // The quintic with zero velocity and acceleration at both ends (minimum jerk between rests).
  const double u2 = u * u;
  const double u3 = u2 * u;
  return {u3 * (10.0 - 15.0 * u + 6.0 * u2), 30.0 * u2 * (1.0 - 2.0 * u + u2),
          60.0 * u * (1.0 - 3.0 * u + 2.0 * u2)};
}

MinimumJerkProfile::MinimumJerkProfile(std::vector<double> times, std::vector<double> heights)
    : times_(std::move(times)), heights_(std::move(heights)) {
  if (times_.empty() || times_.size() != heights_.size()) {
    std::ostringstream os;
    os << "heights: expected " << times_.size()
       << " knot heights (one per time, at least one), got " << heights_.size();
    throw std::invalid_argument(os.str());
  }
  for (std::size_t i = 0; i < times_.size(); ++i) {
    if (!std::isfinite(times_[i]) || (i > 0 && times_[i] < times_[i - 1])) {
      std::ostringstream os;
      os << "times[" << i << "]: expected finite non-decreasing knot times, got " << times_[i];
      throw std::invalid_argument(os.str());
    }
    if (!std::isfinite(heights_[i])) {
      std::ostringstream os;
      os << "heights[" << i << "]: expected a finite height, got " << heights_[i];
      throw std::invalid_argument(os.str());
    }
  }
}

HeightSample MinimumJerkProfile::operator()(double t) const {
  if (t <= times_.front()) return {heights_.front(), 0.0, 0.0};
  if (t >= times_.back()) return {heights_.back(), 0.0, 0.0};
  const std::size_t i = static_cast<std::size_t>(std::lower_bound(times_.begin(), times_.end(), t) -
                                                 times_.begin());  // t0 < t <= t1
  const double t0 = times_[i - 1];
  const double dt = times_[i] - t0;
  const double dh = heights_[i] - heights_[i - 1];
  if (dt <= 0.0) return {heights_[i], 0.0, 0.0};
  const HeightSample s = minimum_jerk((t - t0) / dt);
  return {heights_[i - 1] + dh * s.z, dh * s.zd / dt, dh * s.zdd / (dt * dt)};
}

ComHeightPlan::ComHeightPlan(MinimumJerkProfile support, MinimumJerkProfile com)
    : support_(std::move(support)), com_(std::move(com)) {}

ComHeightPlan ComHeightPlan::from_plan(const FootstepPlan& plan, double com_height) {
  if (!std::isfinite(com_height) || com_height <= 0.0) {
    std::ostringstream os;
    os << "com_height: expected a positive CoM height above the support, got " << com_height;
    throw std::invalid_argument(os.str());
  }
  const std::vector<Phase> phases = timeline(plan);
  const std::size_t n = plan.steps.size();
  const double h_start = 0.5 * (plan.initial_left.position.z() + plan.initial_right.position.z());
  const double h_end = 0.5 * (plan.foot_before(Side::left, n).position.z() +
                              plan.foot_before(Side::right, n).position.z());
  // Support: ramps over each transfer, holds during swings.
  std::vector<double> st{0.0}, sh{h_start};
  // CoM: ramps over each transfer plus its swing (or the final transfer alone).
  std::vector<double> ct{0.0}, ch{h_start + com_height};
  double h = h_start;
  for (const Phase& ph : phases) {
    if (ph.kind == PhaseKind::swing) continue;
    const bool last = ph.kind == PhaseKind::final_transfer;
    const double target = last ? h_end : ph.stance.position.z();
    if (st.back() < ph.t_begin) {
      st.push_back(ph.t_begin);
      sh.push_back(h);
    }
    st.push_back(ph.t_end);
    sh.push_back(target);
    // The last step's CoM ramp runs on through the final transfer to the final rest height, so
    // that a short final transfer between feet at different heights needs no large acceleration.
    const bool last_step = !last && ph.step_index + 1 == n;
    if (!(last && n > 0)) {
      const double c_target = last_step ? h_end : target;
      const double c_end =
          last_step || last ? phases.back().t_end : phases[2 * ph.step_index + 1].t_end;
      if (ct.back() < ph.t_begin) {
        ct.push_back(ph.t_begin);
        ch.push_back(ch.back());
      }
      ct.push_back(c_end);
      ch.push_back(c_target + com_height);
    }
    h = target;
  }
  return ComHeightPlan(MinimumJerkProfile(std::move(st), std::move(sh)),
                       MinimumJerkProfile(std::move(ct), std::move(ch)));
}

std::vector<double> ComHeightPlan::knot_times() const {
  std::vector<double> t = support_.times();
  t.insert(t.end(), com_.times().begin(), com_.times().end());
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

}  // namespace fmpc::dynamics
