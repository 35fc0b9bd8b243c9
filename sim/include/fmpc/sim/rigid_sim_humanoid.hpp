#pragma once
/// @file rigid_sim_humanoid.hpp
/// The URDF humanoid of `dynamics/rigid_body.hpp` as a contact system: contact points are named
/// frames (the sole corners, optionally the toe points), contact forces enter ABA as external
/// body wrenches, so no contact Jacobian is formed on the right-hand side.

#include <string>
#include <vector>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/sim/rigid_sim_system.hpp"

namespace fmpc::sim {

/// A group of contact frames (one foot).
struct ContactGroup {
  std::string name;                 ///< e.g. "left_foot"
  std::vector<std::string> frames;  ///< e.g. l_sole_fl, l_sole_fr, l_sole_rl, l_sole_rr
};

/// The four sole corners of each foot ("l_sole_fl", ... "r_sole_rr"), plus "l_toe"/"r_toe"
/// when `with_toes`.
std::vector<ContactGroup> default_foot_contacts(bool with_toes = false);

class HumanoidSystem final : public ContactSystem {
 public:
  /// The model is borrowed and must outlive this object. Throws std::invalid_argument when a
  /// frame is missing.
  HumanoidSystem(const dynamics::Model& model, const std::vector<ContactGroup>& groups);

  const dynamics::Model& model() const { return model_; }
  dynamics::Data& data() { return data_; }

  int nq() const override { return model_.nq; }
  int nv() const override { return model_.nv; }
  int num_actuated() const override { return model_.njoints(); }
  int num_contacts() const override { return static_cast<int>(frames_.size()); }
  int num_contact_groups() const override { return static_cast<int>(group_names_.size()); }
  int contact_group(int point) const override { return groups_[static_cast<std::size_t>(point)]; }
  std::string contact_group_name(int group) const override {
    return group_names_[static_cast<std::size_t>(group)];
  }
  /// The frame index of contact point i.
  int contact_frame(int point) const { return frames_[static_cast<std::size_t>(point)]; }
  double gravity() const override { return -model_.gravity.z(); }

  void update(const Eigen::Ref<const Eigen::VectorXd>& q,
              const Eigen::Ref<const Eigen::VectorXd>& v) override;
  Eigen::Vector3d contact_position(int i) const override;
  Eigen::Vector3d contact_velocity(int i) const override;
  void contact_jacobian(int i, Eigen::Ref<Eigen::MatrixXd> jacobian) override;
  void clear_external_forces() override;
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
  Eigen::Vector3d base_position() const override { return q_.head<3>(); }
  Eigen::Quaterniond base_orientation() const override;
  Eigen::Vector3d base_linear_velocity() const override;
  Eigen::Vector3d base_angular_velocity() const override;
  Eigen::Vector3d com() override;
  Eigen::Vector3d com_velocity() override;
  double total_mass() const override { return mass_; }
  double mechanical_energy() override;
  Eigen::Vector3d angular_momentum() override;

 private:
  const dynamics::Model& model_;
  dynamics::Data data_;
  double mass_;
  std::vector<int> frames_;               // per contact point
  std::vector<int> bodies_;               // body of each contact frame
  std::vector<Eigen::Vector3d> offsets_;  // frame origin in its body frame
  std::vector<int> groups_;
  std::vector<std::string> group_names_;
  std::vector<dynamics::Vector6> f_ext_;  // per body, body frame
  Eigen::VectorXd q_, v_;
  Eigen::MatrixXd j6_;
};

}  // namespace fmpc::sim
