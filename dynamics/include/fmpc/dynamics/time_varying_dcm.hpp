#pragma once
// Time-varying DCM (dissertation 2.7-2.15, 2.17-2.22, Appendix A, with the corrections of
// ERRATA.md): omega(t) from the CoM height plan by reverse-time integration of the Riccati
// equation 2.11 with CVODE, VRP and eCMP, reverse-time DCM integration and its Heun
// discretization, the linear operators the MPC is built from, the tracking law and momentum rate.

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "fmpc/dynamics/com_height.hpp"
#include "fmpc/dynamics/robot.hpp"

namespace fmpc::dynamics {

/// Settings of the omega(t) integration.
struct OmegaSettings {
  double sample_dt = 0.002;  ///< spacing of the stored samples (Hermite-interpolated between)
  double rel_tol = 1e-10;
  double abs_tol = 1e-12;
};

/// omega(t) on [t_begin, t_end] solving omega' = omega^2 - alpha^2(t) (eq. 2.11), integrated
/// backward from the terminal value omega(t_end) = alpha(t_end) (ERRATA 2.11: forward in time
/// the equation is unstable; backward, omega is attracted to alpha).
class OmegaTrajectory {
 public:
  using AlphaSquared = std::function<double(double t)>;

  /// alpha2(t) = (zdd_com + g) / (z_com - z_ecmp) must be positive on the span; `breakpoints` are
  /// times where alpha2 is not smooth (the integrator restarts there).
  OmegaTrajectory(AlphaSquared alpha_squared, double t_begin, double t_end,
                  std::vector<double> breakpoints = {}, const OmegaSettings& settings = {});

  /// omega(t) for a CoM height plan with the eCMP at the support height (alpha as in 2.11).
  static OmegaTrajectory from_height_plan(const ComHeightPlan& heights, double t_begin,
                                          double t_end, double gravity = kGravity,
                                          const OmegaSettings& settings = {});

  /// omega(t); t is clamped to [t_begin, t_end].
  double omega(double t) const;
  /// omega'(t) = omega^2 - alpha^2 (2.11); t is clamped to [t_begin, t_end].
  double omega_dot(double t) const;
  /// omega(t) and omega'(t) together (one alpha^2 evaluation; the same values as omega(t) and
  /// omega_dot(t)).
  void evaluate(double t, double& omega, double& omega_dot) const;
  /// alpha^2(t) of the model.
  double alpha_squared(double t) const { return alpha_squared_(t); }
  /// D(t) = omega - omega'/omega, the rate of the time-varying DCM dynamics (2.8).
  double dcm_rate_gain(double t) const;
  double t_begin() const { return t_begin_; }
  double t_end() const { return t_end_; }
  /// Right-hand-side evaluations CVODE needed (counted across restarts).
  long rhs_calls() const { return rhs_calls_; }

 private:
  AlphaSquared alpha_squared_;
  double t_begin_ = 0.0;
  double t_end_ = 0.0;
  double h_ = 0.0;
  std::vector<double> omega_;  // samples at t_begin + i h (the last at t_end)
  // Hermite end slopes h omega' of interval i at its left and right ends (2.11).
  std::vector<double> slope_begin_, slope_end_;
  long rhs_calls_ = 0;
};

/// omega(t) on [0, t_end] for a walking plan's CoM height plan (eCMP at the support height,
/// alpha as in 2.11), as the reduced-order simulator and the MPC controller both use it: knots of
/// the height plan within rounding of a sample time are moved onto it (CVODE restarts at a knot
/// and could not reach a sample 1e-16 s further on) and knots at either end are dropped.
OmegaTrajectory plan_omega_trajectory(const ComHeightPlan& heights, double t_end,
                                      double gravity = kGravity,
                                      const OmegaSettings& settings = {});

/// omega_k, omega'_k and D_k = omega_k - omega'_k/omega_k at t_k = t0 + k dt, k = 0..N.
struct OmegaSamples {
  double t0 = 0.0;
  double dt = 0.0;
  Eigen::VectorXd omega;
  Eigen::VectorXd omega_dot;
  Eigen::VectorXd dcm_rate_gain;
};

/// Sample omega(t) at N + 1 points t0 + k dt.
OmegaSamples sample_omega(const OmegaTrajectory& omega, double t0, double dt, int n_intervals);

/// Constant-omega samples (time-invariant DCM).
OmegaSamples constant_omega_samples(double omega, double t0, double dt, int n_intervals);

/// Time-varying DCM xi = x + xdot / omega (2.7).
Eigen::Vector3d dcm_from_com(const Eigen::Vector3d& com, const Eigen::Vector3d& com_velocity,
                             double omega);

/// eCMP from the total contact force, x - f / (m (omega^2 - omega')) (2.10).
Eigen::Vector3d ecmp_from_force(const Eigen::Vector3d& com, const Eigen::Vector3d& total_force,
                                double mass, double omega, double omega_dot);

/// VRP from the eCMP (or the CoP with no angular momentum), r_ecmp + g/(omega^2 - omega') e_z
/// (2.9, 2.12).
Eigen::Vector3d vrp_from_ecmp(const Eigen::Vector3d& ecmp, double omega, double omega_dot,
                              double gravity = kGravity);

/// Time-varying DCM velocity (omega - omega'/omega)(xi - r_vrp) (2.8).
Eigen::Vector3d dcm_velocity(const Eigen::Vector3d& dcm, const Eigen::Vector3d& vrp, double omega,
                             double omega_dot);

/// Reverse-time DCM integration with CVODE: xi' = D(t)(xi - r_vrp(t)) from xi(t_final) = xi_f
/// backward to each of `times` (descending, <= t_final) (2.13 as corrected). Columns are the DCM.
Eigen::Matrix3Xd reverse_dcm_trajectory(const OmegaTrajectory& omega,
                                        const std::function<Eigen::Vector3d(double)>& vrp,
                                        const Eigen::Vector3d& dcm_final, double t_final,
                                        const std::vector<double>& times,
                                        const std::vector<double>& breakpoints = {});

/// Coefficients of one backward Heun step xi_{k-1} = A xi_k + B y_{k-1} + C y_k.
struct HeunCoefficients {
  double a = 1.0;
  double b = 0.0;
  double c = 0.0;
};

/// Heun step of xi' = D(t)(xi - y) taken backward by dt (ERRATA 2.21): predictor
/// xi~ = xi_k - dt D_k (xi_k - y_k), corrector with the mean of the slopes at k and k-1.
HeunCoefficients heun_reverse_step(double dcm_rate_gain_prev, double dcm_rate_gain, double dt);

/// Reverse-time operators over the samples k = 0..N (2.22, 2.47):
/// xi = phi_final * xi_f + phi_vrp * y, with y = [y_0 .. y_N] (y_N is the terminal VRP; for a
/// plan ending at rest y_N = xi_f). Row N is xi_N = xi_f. Same operators for every axis.
struct ReverseDcmOperators {
  Eigen::VectorXd phi_final;  ///< (N+1)
  Eigen::MatrixXd phi_vrp;    ///< (N+1) x (N+1), upper triangular (row k uses y_k..y_N)
};

/// Build the reverse-time operators from D_k samples and dt.
ReverseDcmOperators reverse_dcm_operators(const OmegaSamples& samples);

/// Forward operators of Appendix A (2.17-2.20, 2.40-2.45) for one axis: with the state
/// s_k = [xi_k, xi'_k], s_{k+1} = A s_k + B u_k (u the DCM acceleration, zero-order hold) and the
/// VRP y_k = C_k s_k, C_k = [1, -omega_k / (omega_k^2 - omega'_k)] (2.18), for k = 1..N:
/// state = phi0_state s_0 + phiu_state u, vrp = phi0_vrp s_0 + phiu_vrp u.
struct ForwardDcmOperators {
  Eigen::MatrixXd phi0_state;  ///< 2N x 2, rows 2(k-1), 2(k-1)+1 are xi_k, xi'_k
  Eigen::MatrixXd phiu_state;  ///< 2N x N
  Eigen::MatrixXd phi0_vrp;    ///< N x 2
  Eigen::MatrixXd phiu_vrp;    ///< N x N
  /// Row selectors of xi_k (position) and xi'_k (velocity) rows of the state operators.
  Eigen::MatrixXd select_position() const;
  Eigen::MatrixXd select_velocity() const;
};

/// Build the forward operators from omega samples (uses k = 1..N of the samples).
ForwardDcmOperators forward_dcm_operators(const OmegaSamples& samples);

/// Gains of the DCM tracking law.
struct DcmTrackingGains {
  double kp = 3.0;  ///< k_xi
  double ki = 0.0;  ///< k_Xi (integral)
};

/// DCM tracking law (2.14 as corrected): r_vrp = xi - (xi'_r + kp (xi_r - xi) + ki int(xi_r - xi))
/// / (omega - omega'/omega); under 2.8 the error obeys e' = -kp e - ki int e.
Eigen::Vector3d dcm_tracking_vrp(const Eigen::Vector3d& dcm, const Eigen::Vector3d& dcm_ref,
                                 const Eigen::Vector3d& dcm_ref_velocity,
                                 const Eigen::Vector3d& error_integral, double omega,
                                 double omega_dot, const DcmTrackingGains& gains);

/// Desired linear momentum rate m (omega^2 - omega')(x - r_vrp) (2.15); equals m xddot.
Eigen::Vector3d momentum_rate(double mass, const Eigen::Vector3d& com, const Eigen::Vector3d& vrp,
                              double omega, double omega_dot);

}  // namespace fmpc::dynamics
