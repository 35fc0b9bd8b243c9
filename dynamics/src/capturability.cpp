#include "fmpc/dynamics/capturability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::dynamics {
namespace {

using miqp::refuse;

}  // namespace

void CaptureLimits::validate() const {
  if (!std::isfinite(omega) || omega <= 0.0) refuse("omega", "a positive frequency", omega);
  if (!std::isfinite(min_step_time) || min_step_time <= 0.0) {
    refuse("min_step_time", "a positive duration", min_step_time);
  }
  if (!std::isfinite(max_step_length) || max_step_length < 0.0) {
    refuse("max_step_length", "a non-negative length", max_step_length);
  }
  if (!std::isfinite(cop_radius) || cop_radius < 0.0) {
    refuse("cop_radius", "a non-negative radius", cop_radius);
  }
}

double capture_margin(const CaptureLimits& limits, int n_steps) {
  limits.validate();
  if (n_steps < 0) refuse("n_steps", "a non-negative step count", n_steps);
  // Koolen et al. 2012: holding the CoP on the disk edge toward the ICP, the ICP distance from
  // the ankle grows from d to r + (d - r) e^{w dt_s} by the earliest touchdown; the step then
  // removes up to l_max of it. Inverting gives the recursion.
  const double b = std::exp(-limits.omega * limits.min_step_time);
  double d = limits.cop_radius;
  for (int k = 0; k < n_steps; ++k) {
    d = limits.cop_radius + (d + limits.max_step_length - limits.cop_radius) * b;
  }
  return d;
}

double capture_margin_infinite(const CaptureLimits& limits) {
  limits.validate();
  const double b = std::exp(-limits.omega * limits.min_step_time);
  return limits.cop_radius + limits.max_step_length * b / (1.0 - b);
}

std::optional<int> steps_to_capture(const Eigen::Vector2d& icp, const Eigen::Vector2d& ankle,
                                    const CaptureLimits& limits, int max_steps) {
  const double dist = (icp - ankle).norm();
  for (int n = 0; n <= max_steps; ++n) {
    if (dist <= capture_margin(limits, n)) return n;
  }
  return std::nullopt;
}

Eigen::Vector2d project_onto_icp_plan(const Eigen::Vector2d& icp, const Eigen::Vector2d& icp_ref,
                                      const Eigen::Vector2d& icp_touchdown) {
  const Eigen::Vector2d d = icp_touchdown - icp_ref;
  const double dd = d.squaredNorm();
  if (!(dd > 0.0)) return icp_ref;  // no planned motion left: nothing to project onto
  return icp_ref + ((icp - icp_ref).dot(d) / dd) * d;  // 3.10 as a true projection
}

SwingSpeedUp swing_speed_up(const Eigen::Vector2d& icp, const Eigen::Vector2d& icp_ref,
                            const Eigen::Vector2d& icp_touchdown, const Eigen::Vector2d& cmp_ref,
                            double omega, double time_in_swing, double swing_time,
                            double min_swing_time) {
  if (!std::isfinite(omega) || omega <= 0.0) refuse("omega", "a positive frequency", omega);
  if (!std::isfinite(swing_time) || swing_time <= 0.0) {
    refuse("swing_time", "a positive duration", swing_time);
  }
  if (!std::isfinite(time_in_swing) || time_in_swing < 0.0 || time_in_swing > swing_time) {
    refuse("time_in_swing", "a time in [0, swing_time]", time_in_swing);
  }
  if (!std::isfinite(min_swing_time) || min_swing_time < 0.0) {
    refuse("min_swing_time", "a non-negative duration", min_swing_time);
  }
  SwingSpeedUp out;
  out.projected_icp = project_onto_icp_plan(icp, icp_ref, icp_touchdown);
  const Eigen::Vector2d a = icp_ref - cmp_ref;
  const double aa = a.squaredNorm();
  const double lambda = aa > 0.0 ? (out.projected_icp - cmp_ref).dot(a) / aa : 1.0;
  out.unclamped_time_advance = lambda > 0.0 ? std::log(lambda) / omega  // 3.12 corrected
                                            : -std::numeric_limits<double>::infinity();
  const double max_advance = std::max(0.0, swing_time - std::max(time_in_swing, min_swing_time));
  out.time_advance = std::clamp(out.unclamped_time_advance, 0.0, max_advance);
  out.clamped = out.time_advance != out.unclamped_time_advance;
  const double remaining = swing_time - time_in_swing - out.time_advance;
  out.speed_up_factor = remaining > 0.0 ? (swing_time - time_in_swing) / remaining  // 3.13
                                        : std::numeric_limits<double>::infinity();
  return out;
}

}  // namespace fmpc::dynamics
