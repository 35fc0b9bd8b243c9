#include "fmpc/dynamics/time_varying_dcm.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "cvode_ode.hpp"
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::dynamics {
namespace {

using miqp::refuse;

double rate_gain(double omega, double omega_dot) { return omega - omega_dot / omega; }

// omega^2 - omega' = alpha^2 along a solution of 2.11; it must be positive for 2.9, 2.10, 2.15.
double stiffness(double omega, double omega_dot) {
  const double s = omega * omega - omega_dot;
  if (!(s > 0.0)) refuse("omega^2 - omega_dot", "a positive value", s);
  return s;
}

}  // namespace

OmegaTrajectory::OmegaTrajectory(AlphaSquared alpha_squared, double t_begin, double t_end,
                                 std::vector<double> breakpoints, const OmegaSettings& settings)
    : alpha_squared_(std::move(alpha_squared)), t_begin_(t_begin), t_end_(t_end) {
  if (!alpha_squared_) refuse("alpha_squared", "a callable", 0.0);
  if (!std::isfinite(t_begin) || !std::isfinite(t_end) || !(t_end > t_begin)) {
    refuse("t_end", "a finite time after t_begin = " + std::to_string(t_begin), t_end);
  }
  if (!std::isfinite(settings.sample_dt) || settings.sample_dt <= 0.0) {
    refuse("sample_dt", "a positive spacing", settings.sample_dt);
  }
  const int n = std::max(1, static_cast<int>(std::ceil((t_end - t_begin) / settings.sample_dt)));
  h_ = (t_end - t_begin) / n;
  std::vector<double> times;
  times.reserve(n);
  for (int i = n - 1; i >= 0; --i) times.push_back(i == 0 ? t_begin : t_begin + i * h_);
  for (int i = 0; i <= n; ++i) {
    const double a2 = alpha_squared_(t_begin + i * h_);
    if (!std::isfinite(a2) || a2 <= 0.0) {
      refuse("alpha_squared(" + std::to_string(t_begin + i * h_) + ")",
             "a positive value ((zdd + g) > 0 and z_com > z_ecmp)", a2);
    }
  }
  const double omega_final = std::sqrt(alpha_squared_(t_end));  // ERRATA 2.11: rest at t_f
  const detail::OdeRhs rhs = [this](double t, const Eigen::VectorXd& y, Eigen::VectorXd& yd) {
    yd[0] = y[0] * y[0] - alpha_squared_(t);  // eq. 2.11
  };
  detail::OdeOptions opt;
  opt.rel_tol = settings.rel_tol;
  opt.abs_tol = settings.abs_tol;
  const detail::OdeSolution sol = detail::integrate_ode(
      rhs, t_end, Eigen::VectorXd::Constant(1, omega_final), times, std::move(breakpoints), opt);
  rhs_calls_ = sol.rhs_calls;
  omega_.assign(static_cast<std::size_t>(n) + 1, omega_final);
  for (int j = 0; j < n; ++j) omega_[static_cast<std::size_t>(n - 1 - j)] = sol.states(0, j);
  // The Hermite end slopes of every sample interval, h (ω² − α²) at its two ends (2.11), are
  // computed once here instead of at every evaluation: omega(t) then calls α² not at all and
  // omega_dot(t) once. Each slope is computed from the same expressions an evaluation used
  // before (the right end at t0 + h, not at t_begin + (i + 1) h), so the values are the same.
  slope_begin_.resize(static_cast<std::size_t>(n));
  slope_end_.resize(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    const double t0 = t_begin_ + static_cast<double>(i) * h_;
    const double w0 = omega_[i];
    const double w1 = omega_[i + 1];
    slope_begin_[i] = (w0 * w0 - alpha_squared_(t0)) * h_;
    slope_end_[i] = (w1 * w1 - alpha_squared_(t0 + h_)) * h_;
  }
}

OmegaTrajectory OmegaTrajectory::from_height_plan(const ComHeightPlan& heights, double t_begin,
                                                  double t_end, double gravity,
                                                  const OmegaSettings& settings) {
  const ComHeightPlan plan = heights;
  auto alpha2 = [plan, gravity](double t) {
    const HeightSample com = plan.com(t);
    const HeightSample ecmp = plan.support(t);
    return (com.zdd + gravity) / (com.z - ecmp.z);  // alpha^2 of eq. 2.11
  };
  return OmegaTrajectory(alpha2, t_begin, t_end, heights.knot_times(), settings);
}

OmegaTrajectory plan_omega_trajectory(const ComHeightPlan& heights, double t_end, double gravity,
                                      const OmegaSettings& settings) {
  const int n = std::max(1, static_cast<int>(std::ceil(t_end / settings.sample_dt)));
  const double h = t_end / n;
  std::vector<double> knots;
  for (double b : heights.knot_times()) {
    const double k = std::round(b / h);
    if (std::abs(b - k * h) < 1e-9) b = k * h;
    if (b > 1e-9 && b < t_end - 1e-9) knots.push_back(b);
  }
  const ComHeightPlan plan = heights;
  auto alpha2 = [plan, gravity](double t) {
    const HeightSample com = plan.com(t);
    const HeightSample ecmp = plan.support(t);
    return (com.zdd + gravity) / (com.z - ecmp.z);  // alpha^2 of eq. 2.11
  };
  return OmegaTrajectory(alpha2, 0.0, t_end, knots, settings);
}

double OmegaTrajectory::omega(double t) const {
  t = std::clamp(t, t_begin_, t_end_);
  const std::size_t n = omega_.size() - 1;
  const double u_all = (t - t_begin_) / h_;
  std::size_t i = std::min(n - 1, static_cast<std::size_t>(std::max(0.0, std::floor(u_all))));
  const double u = u_all - static_cast<double>(i);
  const double w0 = omega_[i];
  const double w1 = omega_[i + 1];
  const double d0 = slope_begin_[i];
  const double d1 = slope_end_[i];
  // Cubic Hermite between samples, slopes from the ODE itself.
  const double u2 = u * u;
  const double u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * w0 + (u3 - 2 * u2 + u) * d0 + (-2 * u3 + 3 * u2) * w1 +
         (u3 - u2) * d1;
}

double OmegaTrajectory::omega_dot(double t) const {
  double w = 0.0, wd = 0.0;
  evaluate(t, w, wd);
  return wd;
}

void OmegaTrajectory::evaluate(double t, double& omega_out, double& omega_dot_out) const {
  t = std::clamp(t, t_begin_, t_end_);
  const double w = omega(t);
  omega_out = w;
  omega_dot_out = w * w - alpha_squared_(t);  // 2.11
}

double OmegaTrajectory::dcm_rate_gain(double t) const { return rate_gain(omega(t), omega_dot(t)); }

OmegaSamples sample_omega(const OmegaTrajectory& omega, double t0, double dt, int n_intervals) {
  if (n_intervals < 1) refuse("n_intervals", "at least 1", n_intervals);
  if (!std::isfinite(dt) || dt <= 0.0) refuse("dt", "a positive sample period", dt);
  OmegaSamples s;
  s.t0 = t0;
  s.dt = dt;
  s.omega.resize(n_intervals + 1);
  s.omega_dot.resize(n_intervals + 1);
  s.dcm_rate_gain.resize(n_intervals + 1);
  for (int k = 0; k <= n_intervals; ++k) {
    const double t = t0 + k * dt;
    omega.evaluate(t, s.omega[k], s.omega_dot[k]);
    s.dcm_rate_gain[k] = rate_gain(s.omega[k], s.omega_dot[k]);
  }
  return s;
}

OmegaSamples constant_omega_samples(double omega, double t0, double dt, int n_intervals) {
  if (n_intervals < 1) refuse("n_intervals", "at least 1", n_intervals);
  if (!std::isfinite(dt) || dt <= 0.0) refuse("dt", "a positive sample period", dt);
  if (!std::isfinite(omega) || omega <= 0.0) refuse("omega", "a positive frequency", omega);
  OmegaSamples s;
  s.t0 = t0;
  s.dt = dt;
  s.omega = Eigen::VectorXd::Constant(n_intervals + 1, omega);
  s.omega_dot = Eigen::VectorXd::Zero(n_intervals + 1);
  s.dcm_rate_gain = s.omega;
  return s;
}

Eigen::Vector3d dcm_from_com(const Eigen::Vector3d& com, const Eigen::Vector3d& com_velocity,
                             double omega) {
  if (!std::isfinite(omega) || omega <= 0.0) refuse("omega", "a positive frequency", omega);
  return com + com_velocity / omega;  // eq. 2.7
}

Eigen::Vector3d ecmp_from_force(const Eigen::Vector3d& com, const Eigen::Vector3d& total_force,
                                double mass, double omega, double omega_dot) {
  if (!std::isfinite(mass) || mass <= 0.0) refuse("mass", "a positive mass", mass);
  return com - total_force / (mass * stiffness(omega, omega_dot));  // eq. 2.10
}

Eigen::Vector3d vrp_from_ecmp(const Eigen::Vector3d& ecmp, double omega, double omega_dot,
                              double gravity) {
  return ecmp + Eigen::Vector3d(0.0, 0.0, gravity / stiffness(omega, omega_dot));  // eq. 2.9
}

Eigen::Vector3d dcm_velocity(const Eigen::Vector3d& dcm, const Eigen::Vector3d& vrp, double omega,
                             double omega_dot) {
  return rate_gain(omega, omega_dot) * (dcm - vrp);  // eq. 2.8
}

Eigen::Matrix3Xd reverse_dcm_trajectory(const OmegaTrajectory& omega,
                                        const std::function<Eigen::Vector3d(double)>& vrp,
                                        const Eigen::Vector3d& dcm_final, double t_final,
                                        const std::vector<double>& times,
                                        const std::vector<double>& breakpoints) {
  for (double t : times) {
    if (t > t_final) refuse("times", "times at or before t_final = " + std::to_string(t_final), t);
  }
  // 2.13 as corrected: in reverse time the VRP attracts the DCM; CVODE integrates the forward
  // equation 2.8 toward decreasing t, which is the same thing.
  const detail::OdeRhs rhs = [&](double t, const Eigen::VectorXd& y, Eigen::VectorXd& yd) {
    const Eigen::Vector3d xi = y.head<3>();
    yd = omega.dcm_rate_gain(t) * (xi - vrp(t));
  };
  std::vector<double> out_times;
  std::vector<int> index;
  Eigen::Matrix3Xd result(3, static_cast<Eigen::Index>(times.size()));
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (times[i] == t_final) {
      result.col(static_cast<Eigen::Index>(i)) = dcm_final;
    } else {
      out_times.push_back(times[i]);
      index.push_back(static_cast<int>(i));
    }
  }
  if (!out_times.empty()) {
    const detail::OdeSolution sol =
        detail::integrate_ode(rhs, t_final, dcm_final, out_times, breakpoints);
    for (std::size_t j = 0; j < out_times.size(); ++j) {
      result.col(index[j]) = sol.states.col(static_cast<Eigen::Index>(j));
    }
  }
  return result;
}

HeunCoefficients heun_reverse_step(double d_prev, double d, double dt) {
  // ERRATA 2.21: xi_{k-1} = xi_k - dt/2 [D_k (xi_k - y_k) + D_{k-1} (xi~ - y_{k-1})] with the
  // predictor xi~ = xi_k - dt D_k (xi_k - y_k); collecting terms gives A, B, C (A + B + C = 1).
  HeunCoefficients h;
  h.a = 1.0 - 0.5 * dt * (d + d_prev - dt * d_prev * d);
  h.b = 0.5 * dt * d_prev;
  h.c = 0.5 * dt * d * (1.0 - dt * d_prev);
  return h;
}

ReverseDcmOperators reverse_dcm_operators(const OmegaSamples& samples) {
  const Eigen::Index n1 = samples.dcm_rate_gain.size();
  if (n1 < 2) refuse("samples", "at least 2 samples", static_cast<double>(n1));
  ReverseDcmOperators op;
  op.phi_final = Eigen::VectorXd::Zero(n1);
  op.phi_vrp = Eigen::MatrixXd::Zero(n1, n1);
  op.phi_final[n1 - 1] = 1.0;
  for (Eigen::Index k = n1 - 1; k >= 1; --k) {
    const HeunCoefficients h =
        heun_reverse_step(samples.dcm_rate_gain[k - 1], samples.dcm_rate_gain[k], samples.dt);
    op.phi_final[k - 1] = h.a * op.phi_final[k];
    op.phi_vrp.row(k - 1) = h.a * op.phi_vrp.row(k);
    op.phi_vrp(k - 1, k - 1) += h.b;
    op.phi_vrp(k - 1, k) += h.c;
  }
  return op;
}

Eigen::MatrixXd ForwardDcmOperators::select_position() const {
  const Eigen::Index n = phiu_vrp.rows();
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(n, 2 * n);
  for (Eigen::Index k = 0; k < n; ++k) s(k, 2 * k) = 1.0;
  return s;
}

Eigen::MatrixXd ForwardDcmOperators::select_velocity() const {
  const Eigen::Index n = phiu_vrp.rows();
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(n, 2 * n);
  for (Eigen::Index k = 0; k < n; ++k) s(k, 2 * k + 1) = 1.0;
  return s;
}

ForwardDcmOperators forward_dcm_operators(const OmegaSamples& samples) {
  const Eigen::Index n = samples.omega.size() - 1;
  if (n < 1) refuse("samples", "at least 2 samples", static_cast<double>(n + 1));
  const double dt = samples.dt;
  Eigen::Matrix2d a;
  a << 1.0, dt, 0.0, 1.0;  // eq. 2.17
  const Eigen::Vector2d b(0.5 * dt * dt, dt);
  ForwardDcmOperators op;
  op.phi0_state = Eigen::MatrixXd::Zero(2 * n, 2);
  op.phiu_state = Eigen::MatrixXd::Zero(2 * n, n);
  op.phi0_vrp = Eigen::MatrixXd::Zero(n, 2);
  op.phiu_vrp = Eigen::MatrixXd::Zero(n, n);
  // Block row k (state k+1): A^{k+1} and A^{k-j} B (2.41, 2.42), built recursively.
  Eigen::Matrix2d a_pow = a;
  for (Eigen::Index k = 0; k < n; ++k) {
    op.phi0_state.block<2, 2>(2 * k, 0) = a_pow;
    if (k > 0) op.phiu_state.block(2 * k, 0, 2, k) = a * op.phiu_state.block(2 * (k - 1), 0, 2, k);
    op.phiu_state.block<2, 1>(2 * k, k) = b;
    a_pow = a * a_pow;
    // VRP row: C_{k+1} (2.18, 2.44, 2.45).
    const double w = samples.omega[k + 1];
    const Eigen::RowVector2d c(1.0, -w / stiffness(w, samples.omega_dot[k + 1]));
    op.phi0_vrp.row(k) = c * op.phi0_state.block<2, 2>(2 * k, 0);
    op.phiu_vrp.row(k).head(k + 1) = c * op.phiu_state.block(2 * k, 0, 2, k + 1);
  }
  return op;
}

Eigen::Vector3d dcm_tracking_vrp(const Eigen::Vector3d& dcm, const Eigen::Vector3d& dcm_ref,
                                 const Eigen::Vector3d& dcm_ref_velocity,
                                 const Eigen::Vector3d& error_integral, double omega,
                                 double omega_dot, const DcmTrackingGains& gains) {
  if (!std::isfinite(gains.kp) || gains.kp < 0.0) refuse("kp", "a non-negative gain", gains.kp);
  if (!std::isfinite(gains.ki) || gains.ki < 0.0) refuse("ki", "a non-negative gain", gains.ki);
  const double d = rate_gain(omega, omega_dot);
  if (!(d > 0.0)) refuse("omega - omega_dot/omega", "a positive DCM rate", d);
  // 2.14 with ERRATA: the desired DCM velocity is the reference velocity plus PI feedback.
  const Eigen::Vector3d desired_rate =
      dcm_ref_velocity + gains.kp * (dcm_ref - dcm) + gains.ki * error_integral;
  return dcm - desired_rate / d;
}

Eigen::Vector3d momentum_rate(double mass, const Eigen::Vector3d& com, const Eigen::Vector3d& vrp,
                              double omega, double omega_dot) {
  return mass * stiffness(omega, omega_dot) * (com - vrp);  // eq. 2.15
}

}  // namespace fmpc::dynamics
