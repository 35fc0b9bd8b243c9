#pragma once
// Linear inverted pendulum (LIPM) and its instantaneous capture point (ICP) / divergent component
// of motion (DCM) with a constant natural frequency omega (dissertation 2.1-2.6, 3.1-3.4, 4.1-4.7).
// Horizontal quantities are Eigen::Vector2d; the same formulas hold per axis.

#include <Eigen/Core>

#include "fmpc/dynamics/robot.hpp"

namespace fmpc::dynamics {

/// omega_0 = sqrt(g / dz) for a CoM height dz above the CMP (2.1). Throws for dz <= 0.
double omega_from_height(double com_height, double gravity = kGravity);

/// Horizontal CoM state.
struct LipmState {
  Eigen::Vector2d com = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_velocity = Eigen::Vector2d::Zero();
};

/// ICP/DCM xi = x + xdot / omega (2.2, 3.1).
Eigen::Vector2d dcm_from_com(const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity,
                             double omega);

/// CoM velocity from CoM and ICP, xdot = omega (xi - x) (2.6).
Eigen::Vector2d com_velocity_from_dcm(const Eigen::Vector2d& com, const Eigen::Vector2d& dcm,
                                      double omega);

/// CoM acceleration of the LIPM, xddot = omega^2 (x - p) (2.1).
Eigen::Vector2d lipm_acceleration(const Eigen::Vector2d& com, const Eigen::Vector2d& cmp,
                                  double omega);

/// Closed-form LIPM state after t under a constant CMP (cosh/sinh solution of 2.1).
LipmState lipm_evolve(const LipmState& state, const Eigen::Vector2d& cmp, double omega, double t);

/// Closed-form ICP after t under a constant CMP, xi(t) = e^{omega t}(xi0 - r) + r (3.4, 4.3).
Eigen::Vector2d dcm_evolve(const Eigen::Vector2d& dcm, const Eigen::Vector2d& cmp, double omega,
                           double t);

/// ICP velocity under a CMP, xidot = omega (xi - r) (2.3, 3.2).
Eigen::Vector2d dcm_velocity(const Eigen::Vector2d& dcm, const Eigen::Vector2d& cmp, double omega);

/// CMP recovered from an ICP trajectory, r = xi - xidot / omega (3.3).
Eigen::Vector2d cmp_from_icp(const Eigen::Vector2d& icp, const Eigen::Vector2d& icp_velocity,
                             double omega);

/// CoM after t along an ICP trajectory with a constant CMP, from CoM x0 and ICP xi0 (4.5).
Eigen::Vector2d com_constant_cmp(const Eigen::Vector2d& com0, const Eigen::Vector2d& dcm0,
                                 const Eigen::Vector2d& cmp, double omega, double t);

/// CoM after t along the cubic ICP xi(t) = c0 + c1 t + c2 t^2 + c3 t^3 (columns of `coefficients`
/// are c0..c3) from CoM x0 (4.7).
Eigen::Vector2d com_cubic_icp(const Eigen::Vector2d& com0,
                              const Eigen::Matrix<double, 2, 4>& coeffs, double omega, double t);

/// DCM after the solve delay dt_s with the VRP held at vrp_ref (2.39); works for 2-D or 3-D.
Eigen::Vector3d predict_dcm(const Eigen::Vector3d& dcm, const Eigen::Vector3d& vrp_ref,
                            double omega, double solve_delay);

}  // namespace fmpc::dynamics
