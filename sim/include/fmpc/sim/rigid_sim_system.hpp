#pragma once
/// @file rigid_sim_system.hpp
/// What the rigid-body simulator needs from a floating-base multibody with point contacts.
/// Two implementations: a single free rigid body (closed-form dynamics, the reference system of
/// the tests, `rigid_sim_free_body.hpp`) and the URDF humanoid over `dynamics/rigid_body.hpp`
/// (`rigid_sim_humanoid.hpp`).
///
/// Usage: `update(q, v)` once, then any of the queries; they refer to that (q, v).

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fmpc::sim {

class ContactSystem {
 public:
  virtual ~ContactSystem() = default;

  /// Configuration size (with a unit quaternion for the base) and velocity size.
  virtual int nq() const = 0;
  virtual int nv() const = 0;
  /// Actuated joints: their positions are the last `num_actuated()` entries of q, their
  /// velocities and torques the last `num_actuated()` entries of v.
  virtual int num_actuated() const = 0;
  /// Contact points, and the group (foot) each one belongs to.
  virtual int num_contacts() const = 0;
  virtual int num_contact_groups() const = 0;
  virtual int contact_group(int point) const = 0;
  virtual std::string contact_group_name(int group) const = 0;
  /// Gravity magnitude along −z [m/s²].
  virtual double gravity() const = 0;

  /// Stores (q, v) (normalizing the base quaternion of the copy) and computes the kinematics
  /// of the contact points.
  virtual void update(const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& v) = 0;
  /// World position and velocity of contact point i.
  virtual Eigen::Vector3d contact_position(int i) const = 0;
  virtual Eigen::Vector3d contact_velocity(int i) const = 0;
  /// The 3 x nv translational Jacobian of contact point i (world frame).
  virtual void contact_jacobian(int i, Eigen::Ref<Eigen::MatrixXd> jacobian) = 0;
  /// Forgets the external forces added so far.
  virtual void clear_external_forces() = 0;
  /// Adds a world force at contact point i (its generalized force is J_iᵀ f).
  virtual void add_contact_force(int i, const Eigen::Vector3d& force) = 0;
  /// Adds a world wrench on the base: a force through the base origin and a torque.
  virtual void add_base_wrench(const Eigen::Vector3d& force, const Eigen::Vector3d& torque) = 0;
  /// Forward dynamics under gravity: vdot from the generalized force tau (size nv) plus the
  /// external forces added since clear_external_forces().
  virtual void forward_dynamics(const Eigen::Ref<const Eigen::VectorXd>& tau,
                                Eigen::Ref<Eigen::VectorXd> vdot) = 0;
  /// The nv x nv joint-space mass matrix.
  virtual void mass_matrix(Eigen::Ref<Eigen::MatrixXd> mass) = 0;

  /// The nq x nv map G(q) with qdot = G v.
  virtual void velocity_map(const Eigen::Ref<const Eigen::VectorXd>& q,
                            Eigen::Ref<Eigen::MatrixXd> map) const = 0;
  /// q_out = q ⊕ v dt (exact on the quaternion; q_out may alias q).
  virtual void integrate(const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                         Eigen::Ref<Eigen::VectorXd> q_out) const = 0;
  /// Normalizes the base quaternion of q in place.
  virtual void normalize(Eigen::Ref<Eigen::VectorXd> q) const = 0;

  /// Base pose and world-frame twist (linear velocity of the base origin, angular velocity).
  virtual Eigen::Vector3d base_position() const = 0;
  virtual Eigen::Quaterniond base_orientation() const = 0;
  virtual Eigen::Vector3d base_linear_velocity() const = 0;
  virtual Eigen::Vector3d base_angular_velocity() const = 0;
  /// Centre of mass, its velocity, and the total mass.
  virtual Eigen::Vector3d com() = 0;
  virtual Eigen::Vector3d com_velocity() = 0;
  virtual double total_mass() const = 0;
  /// Kinetic plus gravitational potential energy (zero height at z = 0).
  virtual double mechanical_energy() = 0;
  /// Angular momentum about the centre of mass (world frame).
  virtual Eigen::Vector3d angular_momentum() = 0;
};

}  // namespace fmpc::sim
