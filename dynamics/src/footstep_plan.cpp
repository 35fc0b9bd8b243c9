#include "fmpc/dynamics/footstep_plan.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::dynamics {
namespace {

using miqp::refuse;

void check_finite(const std::string& field, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i])) refuse(field, "a finite position", v[i]);
  }
}

void check_pose(const std::string& field, const FootPose& pose) {
  if (!pose.position.allFinite()) check_finite(field + ".position", pose.position);
  if (!std::isfinite(pose.yaw)) refuse(field + ".yaw", "a finite yaw", pose.yaw);
}

Eigen::Vector3d lateral(double heading, double offset) {
  return Eigen::Vector3d(-std::sin(heading) * offset, std::cos(heading) * offset, 0.0);
}

double side_sign(Side side) { return side == Side::left ? 1.0 : -1.0; }

void check_generator(const std::string& field, double value, bool strictly_positive) {
  if (!std::isfinite(value) || (strictly_positive ? value <= 0.0 : value < 0.0)) {
    refuse(field, strictly_positive ? "a positive value" : "a non-negative value", value);
  }
}

FootstepPlan empty_plan(double step_width, const GaitTiming& timing) {
  check_generator("step_width", step_width, true);
  FootstepPlan plan = standing_stance(step_width);
  plan.final_transfer_time = timing.final_transfer_time;
  return plan;
}

Step make_step(Side side, const Eigen::Vector3d& position, double yaw, const GaitTiming& timing) {
  Step s;
  s.side = side;
  s.position = position;
  s.yaw = yaw;
  s.swing_time = timing.swing_time;
  s.transfer_time = timing.transfer_time;
  return s;
}

}  // namespace

std::string to_string(Side side) { return side == Side::left ? "left" : "right"; }

Side opposite(Side side) { return side == Side::left ? Side::right : Side::left; }

std::string to_string(PhaseKind kind) {
  switch (kind) {
    case PhaseKind::transfer:
      return "transfer";
    case PhaseKind::swing:
      return "swing";
    case PhaseKind::final_transfer:
      return "final_transfer";
  }
  return "unknown";
}

void FootstepPlan::validate() const {
  check_pose("initial_left", initial_left);
  check_pose("initial_right", initial_right);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    // The field name is built only when a check fails: the MPC validates its plan every
    // solve, and a passing validation allocates nothing.
    auto field = [i](const char* key) { return "steps[" + std::to_string(i) + "]." + key; };
    const Eigen::Vector3d& p = steps[i].position;
    if (!p.allFinite()) check_finite(field("position"), p);
    if (!std::isfinite(steps[i].yaw)) refuse(field("yaw"), "a finite yaw", steps[i].yaw);
    if (!std::isfinite(steps[i].swing_time) || steps[i].swing_time <= 0.0) {
      refuse(field("swing_time"), "a positive duration", steps[i].swing_time);
    }
    if (!std::isfinite(steps[i].transfer_time) || steps[i].transfer_time < 0.0) {
      refuse(field("transfer_time"), "a non-negative duration", steps[i].transfer_time);
    }
    const double ts = steps[i].transfer_split, ss = steps[i].swing_split;
    if (!std::isnan(ts) && !(ts >= 0.0 && ts <= 1.0)) {
      refuse(field("transfer_split"), "a fraction in [0, 1] (or unset)", ts);
    }
    if (!std::isnan(ss) && !(ss > 0.0 && ss < 1.0)) {
      refuse(field("swing_split"), "a fraction in (0, 1) (or unset)", ss);
    }
  }
  if (!std::isnan(final_transfer_split) &&
      !(final_transfer_split >= 0.0 && final_transfer_split <= 1.0)) {
    refuse("final_transfer_split", "a fraction in [0, 1] (or unset)", final_transfer_split);
  }
  if (!std::isfinite(final_transfer_time) || final_transfer_time <= 0.0) {
    refuse("final_transfer_time", "a positive duration", final_transfer_time);
  }
}

FootPose FootstepPlan::foot_before(Side side, std::size_t step_index) const {
  if (step_index > steps.size()) {
    refuse("step_index", "at most " + std::to_string(steps.size()),
           static_cast<double>(step_index));
  }
  FootPose pose = side == Side::left ? initial_left : initial_right;
  for (std::size_t i = 0; i < step_index; ++i) {
    if (steps[i].side == side) {
      pose.position = steps[i].position;
      pose.yaw = steps[i].yaw;
    }
  }
  return pose;
}

double FootstepPlan::duration() const {
  double t = final_transfer_time;
  for (const Step& s : steps) t += s.transfer_time + s.swing_time;
  return t;
}

std::vector<Phase> timeline(const FootstepPlan& plan) {
  std::vector<Phase> phases;
  timeline(plan, phases);
  return phases;
}

void timeline(const FootstepPlan& plan, std::vector<Phase>& phases) {
  plan.validate();
  phases.clear();
  double t = 0.0;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const Step& s = plan.steps[i];
    const Side stance_side = opposite(s.side);
    const FootPose stance = plan.foot_before(stance_side, i);
    phases.push_back({PhaseKind::transfer, i, t, t + s.transfer_time, stance_side, stance});
    t += s.transfer_time;
    phases.push_back({PhaseKind::swing, i, t, t + s.swing_time, stance_side, stance});
    t += s.swing_time;
  }
  const std::size_t n = plan.steps.size();
  const Side last = n > 0 ? plan.steps.back().side : Side::left;
  phases.push_back({PhaseKind::final_transfer, n, t, t + plan.final_transfer_time, last,
                    plan.foot_before(last, n)});
}

FootstepPlan standing_stance(double width, const Eigen::Vector3d& midpoint, double yaw) {
  FootstepPlan plan;
  plan.initial_left.position = midpoint + lateral(yaw, 0.5 * width);
  plan.initial_left.yaw = yaw;
  plan.initial_right.position = midpoint + lateral(yaw, -0.5 * width);
  plan.initial_right.yaw = yaw;
  return plan;
}

FootstepPlan turning_walking(int n_steps, double step_length, double step_width,
                             double yaw_per_step, const GaitTiming& timing) {
  if (n_steps < 0) refuse("n_steps", "a non-negative count", n_steps);
  if (!std::isfinite(step_length)) refuse("step_length", "a finite length", step_length);
  if (!std::isfinite(yaw_per_step)) refuse("yaw_per_step", "a finite angle", yaw_per_step);
  FootstepPlan plan = empty_plan(step_width, timing);
  // The walking path advances step_length per step along a heading that turns by yaw_per_step;
  // each foot sits half the step width to its side of the path.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double heading = 0.0;
  Side side = timing.first_side;
  for (int i = 0; i < n_steps; ++i) {
    heading += yaw_per_step;
    centre += step_length * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
    plan.steps.push_back(make_step(
        side, centre + lateral(heading, 0.5 * step_width * side_sign(side)), heading, timing));
    side = opposite(side);
  }
  plan.validate();
  return plan;
}

FootstepPlan straight_walking(int n_steps, double step_length, double step_width,
                              const GaitTiming& timing) {
  return turning_walking(n_steps, step_length, step_width, 0.0, timing);
}

FootstepPlan stepping_in_place(int n_steps, double step_width, const GaitTiming& timing) {
  return turning_walking(n_steps, 0.0, step_width, 0.0, timing);
}

FootstepPlan stairs(int n_stairs, double tread, double step_width, double rise,
                    const GaitTiming& timing) {
  if (n_stairs < 1) refuse("n_stairs", "at least 1", n_stairs);
  check_generator("tread", tread, true);
  if (!std::isfinite(rise)) refuse("rise", "a finite height", rise);
  FootstepPlan plan = empty_plan(step_width, timing);
  Side side = timing.first_side;
  for (int k = 1; k <= n_stairs; ++k) {
    const Eigen::Vector3d centre(k * tread, 0.0, k * rise);
    plan.steps.push_back(
        make_step(side, centre + lateral(0.0, 0.5 * step_width * side_sign(side)), 0.0, timing));
    side = opposite(side);
  }
  // The trailing foot joins the leading one on the top stair.
  const Eigen::Vector3d top(n_stairs * tread, 0.0, n_stairs * rise);
  plan.steps.push_back(
      make_step(side, top + lateral(0.0, 0.5 * step_width * side_sign(side)), 0.0, timing));
  plan.validate();
  return plan;
}

FootstepPlan cinder_blocks(const std::vector<double>& heights, double step_length,
                           double step_width, const GaitTiming& timing) {
  check_generator("step_length", step_length, false);
  FootstepPlan plan = empty_plan(step_width, timing);
  Side side = timing.first_side;
  for (std::size_t i = 0; i < heights.size(); ++i) {
    if (!std::isfinite(heights[i])) {
      refuse("heights[" + std::to_string(i) + "]", "a finite height", heights[i]);
    }
    const Eigen::Vector3d centre((static_cast<double>(i) + 1.0) * step_length, 0.0, heights[i]);
    plan.steps.push_back(
        make_step(side, centre + lateral(0.0, 0.5 * step_width * side_sign(side)), 0.0, timing));
    side = opposite(side);
  }
  plan.validate();
  return plan;
}

}  // namespace fmpc::dynamics
