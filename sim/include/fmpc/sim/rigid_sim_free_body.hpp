#pragma once
/// @file rigid_sim_free_body.hpp
/// A single free rigid box with point contacts at chosen body points: closed-form Newton-Euler
/// dynamics, the reference system on which the simulator is tested.
///
/// q = [p (3, CoM in world), quaternion (x, y, z, w)], v = [ṗ (world), ω (body frame)].

#include <vector>

#include "fmpc/sim/rigid_sim_system.hpp"

namespace fmpc::sim {

class FreeBodySystem final : public ContactSystem {
 public:
  /// A box of `mass` and side lengths `size` with contacts at `points` (body frame, about the
  /// CoM), all in one contact group.
  FreeBodySystem(double mass, const Eigen::Vector3d& size, std::vector<Eigen::Vector3d> points,
                 double gravity = 9.81);
  /// The box with a contact at each of its 8 corners (or the 4 bottom ones).
  static FreeBodySystem box(double mass, const Eigen::Vector3d& size, bool bottom_corners_only,
                            double gravity = 9.81);

  const Eigen::Matrix3d& inertia() const { return inertia_; }

  int nq() const override { return 7; }
  int nv() const override { return 6; }
  int num_actuated() const override { return 0; }
  int num_contacts() const override { return static_cast<int>(points_.size()); }
  int num_contact_groups() const override { return 1; }
  int contact_group(int) const override { return 0; }
  std::string contact_group_name(int) const override { return "box"; }
  double gravity() const override { return gravity_; }

  void update(const Eigen::Ref<const Eigen::VectorXd>& q,
              const Eigen::Ref<const Eigen::VectorXd>& v) override;
  Eigen::Vector3d contact_position(int i) const override;
  Eigen::Vector3d contact_velocity(int i) const override;
  void contact_jacobian(int i, Eigen::Ref<Eigen::MatrixXd> jacobian) override;
  void clear_external_forces() override { external_.setZero(); }
  void add_contact_force(int i, const Eigen::Vector3d& force) override;
  void add_base_wrench(const Eigen::Vector3d& force, const Eigen::Vector3d& torque) override;
  void forward_dynamics(const Eigen::Ref<const Eigen::VectorXd>& tau,
                        Eigen::Ref<Eigen::VectorXd> vdot) override;
  void mass_matrix(Eigen::Ref<Eigen::MatrixXd> mass) override;
  void velocity_map(const Eigen::Ref<const Eigen::VectorXd>& q,
                    Eigen::Ref<Eigen::MatrixXd> map) const override;
  void integrate(const Eigen::Ref<const Eigen::VectorXd>& q,
                 const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                 Eigen::Ref<Eigen::VectorXd> q_out) const override;
  void normalize(Eigen::Ref<Eigen::VectorXd> q) const override;
  Eigen::Vector3d base_position() const override { return p_; }
  Eigen::Quaterniond base_orientation() const override { return quat_; }
  Eigen::Vector3d base_linear_velocity() const override { return pdot_; }
  Eigen::Vector3d base_angular_velocity() const override { return rot_ * omega_; }
  Eigen::Vector3d com() override { return p_; }
  Eigen::Vector3d com_velocity() override { return pdot_; }
  double total_mass() const override { return mass_; }
  double mechanical_energy() override;
  Eigen::Vector3d angular_momentum() override;

 private:
  double mass_;
  Eigen::Matrix3d inertia_;
  Eigen::Matrix3d inertia_inv_;
  std::vector<Eigen::Vector3d> points_;
  double gravity_;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond quat_ = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d rot_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d pdot_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_ = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 1> external_ = Eigen::Matrix<double, 6, 1>::Zero();  // generalized
};

}  // namespace fmpc::sim
