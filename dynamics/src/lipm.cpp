#include "fmpc/dynamics/lipm.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fmpc::dynamics {
namespace {

void check_omega(double omega) {
  if (!std::isfinite(omega) || omega <= 0.0) {
    std::ostringstream os;
    os << "omega: expected a positive natural frequency, got " << omega;
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

double omega_from_height(double com_height, double gravity) {
  if (!std::isfinite(com_height) || com_height <= 0.0) {
    std::ostringstream os;
    os << "com_height: expected a positive height, got " << com_height;
    throw std::invalid_argument(os.str());
  }
  if (!std::isfinite(gravity) || gravity <= 0.0) {
    std::ostringstream os;
    os << "gravity: expected a positive value, got " << gravity;
    throw std::invalid_argument(os.str());
  }
  return std::sqrt(gravity / com_height);
}

Eigen::Vector2d dcm_from_com(const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity,
                             double omega) {
  check_omega(omega);
  return com + com_velocity / omega;
}

Eigen::Vector2d com_velocity_from_dcm(const Eigen::Vector2d& com, const Eigen::Vector2d& dcm,
                                      double omega) {
  return omega * (dcm - com);
}

Eigen::Vector2d lipm_acceleration(const Eigen::Vector2d& com, const Eigen::Vector2d& cmp,
                                  double omega) {
  return omega * omega * (com - cmp);
}

LipmState lipm_evolve(const LipmState& state, const Eigen::Vector2d& cmp, double omega, double t) {
  check_omega(omega);
  // x - p obeys e'' = omega^2 e: e(t) = e0 cosh(omega t) + (v0 / omega) sinh(omega t).
  const double c = std::cosh(omega * t);
  const double s = std::sinh(omega * t);
  const Eigen::Vector2d e0 = state.com - cmp;
  LipmState out;
  out.com = cmp + c * e0 + (s / omega) * state.com_velocity;
  out.com_velocity = omega * s * e0 + c * state.com_velocity;
  return out;
}

Eigen::Vector2d dcm_evolve(const Eigen::Vector2d& dcm, const Eigen::Vector2d& cmp, double omega,
                           double t) {
  return cmp + std::exp(omega * t) * (dcm - cmp);
}

Eigen::Vector2d dcm_velocity(const Eigen::Vector2d& dcm, const Eigen::Vector2d& cmp, double omega) {
  return omega * (dcm - cmp);
}

Eigen::Vector2d cmp_from_icp(const Eigen::Vector2d& icp, const Eigen::Vector2d& icp_velocity,
                             double omega) {
  check_omega(omega);
  return icp - icp_velocity / omega;
}

Eigen::Vector2d com_constant_cmp(const Eigen::Vector2d& com0, const Eigen::Vector2d& dcm0,
                                 const Eigen::Vector2d& cmp, double omega, double t) {
  // Eq. 4.5: the ICP grows as e^{omega t}, the CoM's stable part decays as e^{-omega t}.
  const double ep = std::exp(omega * t);
  const double em = std::exp(-omega * t);
  return 0.5 * ep * (dcm0 - cmp) - 0.5 * em * (dcm0 + cmp - 2.0 * com0) + cmp;
}

Eigen::Vector2d com_cubic_icp(const Eigen::Vector2d& com0, const Eigen::Matrix<double, 2, 4>& c,
                              double omega, double t) {
  check_omega(omega);
  // Eq. 4.7: particular solution p = xi - xi'/w + xi''/w^2 - xi'''/w^3 plus the decaying
  // homogeneous part that matches x(0) = x0.
  const double w = omega;
  const Eigen::Vector2d k3 = c.col(3);
  const Eigen::Vector2d k2 = c.col(2) - (3.0 / w) * c.col(3);
  const Eigen::Vector2d k1 = c.col(1) - (2.0 / w) * c.col(2) + (6.0 / (w * w)) * c.col(3);
  const Eigen::Vector2d k0 =
      c.col(0) - c.col(1) / w + (2.0 / (w * w)) * c.col(2) - (6.0 / (w * w * w)) * c.col(3);
  return ((k3 * t + k2) * t + k1) * t + k0 + std::exp(-w * t) * (com0 - k0);
}

Eigen::Vector3d predict_dcm(const Eigen::Vector3d& dcm, const Eigen::Vector3d& vrp_ref,
                            double omega, double solve_delay) {
  check_omega(omega);
  if (!std::isfinite(solve_delay) || solve_delay < 0.0) {
    std::ostringstream os;
    os << "solve_delay: expected a non-negative duration, got " << solve_delay;
    throw std::invalid_argument(os.str());
  }
  return vrp_ref + std::exp(omega * solve_delay) * (dcm - vrp_ref);  // eq. 2.39
}

}  // namespace fmpc::dynamics
