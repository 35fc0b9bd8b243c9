#pragma once
/// @file contact.hpp
/// Compliant point contact: a Hunt-Crossley normal force and a regularized Coulomb friction
/// force, with their derivatives (the approximate Jacobian the stiff integrator needs).

#include <Eigen/Core>

namespace fmpc::sim {

/// Parameters of one compliant point contact (SI units).
///
///   normal force   f_n = max(0, k δⁿ (1 + d δ̇))           (Hunt-Crossley)
///   friction       f_t = −μ f_n v_t / sqrt(|v_t|² + ε²)    (smooth Coulomb)
///
/// δ is the penetration depth, δ̇ its rate, v_t the tangential slip velocity.
struct ContactParameters {
  double stiffness = 2.0e6;     ///< k [N/mⁿ]
  double exponent = 1.5;        ///< n >= 1 (1.5: Hertz sphere-on-plane)
  double dissipation = 20.0;    ///< d [s/m], Hunt-Crossley's 3α/2
  double friction = 0.8;        ///< μ, Coulomb coefficient
  double slip_velocity = 0.01;  ///< ε [m/s], friction regularization
  /// Throws std::invalid_argument ("FIELD: expected ..., got ...") on a bad value.
  void validate() const;
};

/// The force on the body at one contact and its derivatives, all in the world frame.
struct ContactForce {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();       ///< total (normal + friction) on the body
  double normal_force = 0.0;                             ///< f_n >= 0
  Eigen::Matrix3d d_position = Eigen::Matrix3d::Zero();  ///< ∂force/∂(contact point position)
  Eigen::Matrix3d d_velocity = Eigen::Matrix3d::Zero();  ///< ∂force/∂(contact point velocity)
};

/// Force of the terrain on a body point that penetrates it by `depth` (> 0) along the unit
/// `normal` (pointing out of the terrain) while moving with world `velocity`. Zero when
/// depth <= 0. The derivatives are filled when `with_derivatives` is true; they assume the
/// normal is locally constant (true on a face).
ContactForce contact_force(const ContactParameters& params, double depth,
                           const Eigen::Vector3d& normal, const Eigen::Vector3d& velocity,
                           bool with_derivatives);

}  // namespace fmpc::sim
