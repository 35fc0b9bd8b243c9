#include "fmpc/sim/rigid_sim_humanoid.hpp"

#include <stdexcept>

namespace fmpc::sim {

std::vector<ContactGroup> default_foot_contacts(bool with_toes) {
  std::vector<ContactGroup> out;
  for (const char* side : {"l", "r"}) {
    ContactGroup g;
    g.name = std::string(side[0] == 'l' ? "left" : "right") + "_foot";
    for (const char* corner : {"fl", "fr", "rl", "rr"})
      g.frames.push_back(std::string(side) + "_sole_" + corner);
    if (with_toes) g.frames.push_back(std::string(side) + "_toe");
    out.push_back(std::move(g));
  }
  return out;
}

HumanoidSystem::HumanoidSystem(const dynamics::Model& model,
                               const std::vector<ContactGroup>& groups)
    : model_(model), data_(model), mass_(model.total_mass()) {
  for (std::size_t g = 0; g < groups.size(); ++g) {
    group_names_.push_back(groups[g].name);
    for (const std::string& name : groups[g].frames) {
      if (!model.has_frame(name))
        throw std::invalid_argument("contacts." + groups[g].name + ": expected a frame of " +
                                    model.name + ", got '" + name + "'");
      const int f = model.frame_id(name);
      const dynamics::Frame& frame = model.frames[static_cast<std::size_t>(f)];
      frames_.push_back(f);
      bodies_.push_back(frame.body);
      offsets_.push_back(frame.placement.p);
      groups_.push_back(static_cast<int>(g));
    }
  }
  f_ext_.assign(static_cast<std::size_t>(model.nbodies), dynamics::Vector6::Zero());
  q_ = model.neutral();
  v_ = Eigen::VectorXd::Zero(model.nv);
  j6_.resize(6, model.nv);
  update(q_, v_);
}

void HumanoidSystem::update(const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& v) {
  q_ = q;
  dynamics::normalize(model_, q_);
  v_ = v;
  dynamics::forward_kinematics(model_, data_, q_, v_);
}

Eigen::Vector3d HumanoidSystem::contact_position(int i) const {
  const auto k = static_cast<std::size_t>(i);
  return data_.oMi[static_cast<std::size_t>(bodies_[k])].apply(offsets_[k]);
}

Eigen::Vector3d HumanoidSystem::contact_velocity(int i) const {
  const auto k = static_cast<std::size_t>(i);
  const auto b = static_cast<std::size_t>(bodies_[k]);
  // Body twist [linear; angular] in the body frame, about the body origin.
  const dynamics::Vector6& t = data_.v[b];
  const Eigen::Vector3d local = t.head<3>() + t.tail<3>().cross(offsets_[k]);
  return data_.oMi[b].R * local;
}

void HumanoidSystem::contact_jacobian(int i, Eigen::Ref<Eigen::MatrixXd> jacobian) {
  dynamics::frame_jacobian(model_, data_, frames_[static_cast<std::size_t>(i)],
                           dynamics::ReferenceFrame::local_world_aligned, j6_);
  jacobian = j6_.topRows<3>();
}

void HumanoidSystem::clear_external_forces() {
  for (dynamics::Vector6& f : f_ext_) f.setZero();
}

void HumanoidSystem::add_contact_force(int i, const Eigen::Vector3d& force) {
  const auto k = static_cast<std::size_t>(i);
  const int b = bodies_[k];
  // Body-frame wrench about the body origin of a world force at the point.
  const dynamics::Transform& x = data_.oMi[static_cast<std::size_t>(b)];
  const Eigen::Vector3d f_body = x.R.transpose() * force;
  dynamics::Vector6& w = f_ext_[static_cast<std::size_t>(b)];
  w.head<3>() += f_body;
  w.tail<3>() += offsets_[k].cross(f_body);
}

void HumanoidSystem::add_base_wrench(const Eigen::Vector3d& force, const Eigen::Vector3d& torque) {
  const Eigen::Matrix3d& r = data_.oMi[0].R;
  f_ext_[0].head<3>() += r.transpose() * force;
  f_ext_[0].tail<3>() += r.transpose() * torque;
}

void HumanoidSystem::forward_dynamics(const Eigen::Ref<const Eigen::VectorXd>& tau,
                                      Eigen::Ref<Eigen::VectorXd> vdot) {
  vdot = dynamics::aba(model_, data_, q_, v_, tau, f_ext_);
}

void HumanoidSystem::mass_matrix(Eigen::Ref<Eigen::MatrixXd> mass) {
  mass = dynamics::crba(model_, data_, q_);
}

void HumanoidSystem::velocity_map(const Eigen::Ref<const Eigen::VectorXd>& q,
                                  Eigen::Ref<Eigen::MatrixXd> map) const {
  // ṗ = R v_lin (base-frame linear velocity); quaternion (w, x, y, z):
  // q̇ = ½ q ⊗ (0, ω): ẇ = −½ q_vᵀ ω, q̇_v = ½ (w I + [q_v]×) ω; joints: identity.
  map.setZero();
  const double w = q[3];
  const Eigen::Vector3d qv = q.segment<3>(4);
  const Eigen::Quaterniond quat = Eigen::Quaterniond(w, qv.x(), qv.y(), qv.z()).normalized();
  map.topLeftCorner<3, 3>() = quat.toRotationMatrix();
  map.block<1, 3>(3, 3) = -0.5 * qv.transpose();
  map.block<3, 3>(4, 3) = 0.5 * (w * Eigen::Matrix3d::Identity() + dynamics::skew(qv));
  const int nj = model_.njoints();
  map.bottomRightCorner(nj, nj).setIdentity();
}

void HumanoidSystem::integrate(const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                               Eigen::Ref<Eigen::VectorXd> q_out) const {
  dynamics::integrate(model_, q, v, dt, q_out);
}

void HumanoidSystem::normalize(Eigen::Ref<Eigen::VectorXd> q) const {
  dynamics::normalize(model_, q);
}

Eigen::Quaterniond HumanoidSystem::base_orientation() const {
  return Eigen::Quaterniond(q_[3], q_[4], q_[5], q_[6]);
}

Eigen::Vector3d HumanoidSystem::base_linear_velocity() const {
  return data_.oMi[0].R * v_.head<3>();
}

Eigen::Vector3d HumanoidSystem::base_angular_velocity() const {
  return data_.oMi[0].R * v_.segment<3>(3);
}

Eigen::Vector3d HumanoidSystem::com() {
  dynamics::forward_kinematics(model_, data_, q_);
  return dynamics::center_of_mass(model_, data_);
}

Eigen::Vector3d HumanoidSystem::com_velocity() {
  dynamics::centroidal_momentum(model_, data_, q_, v_);
  return data_.vcom;
}

double HumanoidSystem::mechanical_energy() {
  dynamics::forward_kinematics(model_, data_, q_, v_);
  return dynamics::kinetic_energy(model_, data_) + dynamics::potential_energy(model_, data_);
}

Eigen::Vector3d HumanoidSystem::angular_momentum() {
  dynamics::centroidal_momentum(model_, data_, q_, v_);
  return data_.hg.tail<3>();
}

}  // namespace fmpc::sim
