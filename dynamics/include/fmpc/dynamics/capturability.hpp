#pragma once
// Capturability of the LIPM (Koolen et al. 2012, "Capturability-based analysis and control of
// legged locomotion, Part 1") and the dynamics-based swing speed-up (dissertation 3.10-3.13 as
// corrected in ERRATA.md).

#include <optional>

#include <Eigen/Core>

namespace fmpc::dynamics {

/// Limits of the capturability analysis. The CoP region is a disk of `cop_radius` about the
/// ankle (0: point foot); for a rectangular sole the inscribed radius gives a conservative and
/// the circumscribed radius an optimistic bound.
struct CaptureLimits {
  double omega = 3.2;            ///< LIPM natural frequency
  double min_step_time = 0.3;    ///< Delta t_s: no step can land sooner
  double max_step_length = 0.6;  ///< l_max: the next ankle lies within this distance
  double cop_radius = 0.0;       ///< r_max: CoP within this distance of the ankle

  /// Throws std::invalid_argument ("expected ..., got ...") naming the bad field.
  void validate() const;
};

/// N-step capture margin d_N: a state is N-step capturable iff its ICP lies within d_N of the
/// stance ankle. d_0 = r_max, d_N = r_max + (d_{N-1} + l_max - r_max) e^{-omega dt_s}.
double capture_margin(const CaptureLimits& limits, int n_steps);

/// Limit of d_N as N grows: r_max + l_max e^{-omega dt_s} / (1 - e^{-omega dt_s}).
double capture_margin_infinite(const CaptureLimits& limits);

/// Fewest steps (<= max_steps) that capture the state, or nullopt.
std::optional<int> steps_to_capture(const Eigen::Vector2d& icp, const Eigen::Vector2d& ankle,
                                    const CaptureLimits& limits, int max_steps);

/// ICP projected onto the planned ICP path through xi_r toward the touchdown ICP xi_t:
/// xi_p = xi_r + ((xi - xi_r).d / |d|^2) d, d = xi_t - xi_r (3.10 corrected).
Eigen::Vector2d project_onto_icp_plan(const Eigen::Vector2d& icp, const Eigen::Vector2d& icp_ref,
                                      const Eigen::Vector2d& icp_touchdown);

/// Result of the swing speed-up.
struct SwingSpeedUp {
  Eigen::Vector2d projected_icp = Eigen::Vector2d::Zero();
  double unclamped_time_advance = 0.0;  ///< (1/omega) ln(lambda), -inf if lambda <= 0
  double time_advance = 0.0;            ///< clamped to [0, T_SS - max(t, T_min)]
  double speed_up_factor = 1.0;         ///< sigma = (T_SS - t) / (T_SS - t - dt) (3.13)
  bool clamped = false;
};

/// Time advance of the ICP plan (3.11, 3.12 corrected): with the CMP r held, xi_p lies
/// lambda = (xi_p - r).(xi_r - r) / |xi_r - r|^2 times as far from r as xi_r, so the plan is
/// dt = (1/omega) ln(lambda) ahead; clamped so the swing is never slowed down and never shorter
/// than `min_swing_time`. `time_in_swing` is t, `swing_time` is T_SS.
SwingSpeedUp swing_speed_up(const Eigen::Vector2d& icp, const Eigen::Vector2d& icp_ref,
                            const Eigen::Vector2d& icp_touchdown, const Eigen::Vector2d& cmp_ref,
                            double omega, double time_in_swing, double swing_time,
                            double min_swing_time);

}  // namespace fmpc::dynamics
