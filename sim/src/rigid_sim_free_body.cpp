#include "fmpc/sim/rigid_sim_free_body.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fmpc::sim {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

Eigen::Quaterniond read_quaternion(const Eigen::Ref<const Eigen::VectorXd>& q) {
  // Stored as (x, y, z, w), Eigen's coefficient order.
  return Eigen::Quaterniond(q[6], q[3], q[4], q[5]);
}

}  // namespace

FreeBodySystem::FreeBodySystem(double mass, const Eigen::Vector3d& size,
                               std::vector<Eigen::Vector3d> points, double gravity)
    : mass_(mass), points_(std::move(points)), gravity_(gravity) {
  if (!(mass > 0.0) || !std::isfinite(mass))
    throw std::invalid_argument("mass: expected a finite value > 0, got " + std::to_string(mass));
  if (!(size.minCoeff() > 0.0) || !size.allFinite())
    throw std::invalid_argument("size: expected finite sides > 0, got min " +
                                std::to_string(size.minCoeff()));
  const Eigen::Vector3d s2 = size.cwiseProduct(size);
  inertia_ = (mass / 12.0 * Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()))
                 .asDiagonal();
  inertia_inv_ = inertia_.inverse();
}

FreeBodySystem FreeBodySystem::box(double mass, const Eigen::Vector3d& size,
                                   bool bottom_corners_only, double gravity) {
  std::vector<Eigen::Vector3d> corners;
  for (int k = bottom_corners_only ? 0 : -1; k <= 0; k += 1) {
    const double sz = k == 0 ? -1.0 : 1.0;
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0})
        corners.push_back(0.5 * Eigen::Vector3d(sx * size.x(), sy * size.y(), sz * size.z()));
  }
  return FreeBodySystem(mass, size, std::move(corners), gravity);
}

void FreeBodySystem::update(const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& v) {
  p_ = q.head<3>();
  quat_ = read_quaternion(q).normalized();
  rot_ = quat_.toRotationMatrix();
  pdot_ = v.head<3>();
  omega_ = v.tail<3>();
}

Eigen::Vector3d FreeBodySystem::contact_position(int i) const {
  return p_ + rot_ * points_[static_cast<std::size_t>(i)];
}

Eigen::Vector3d FreeBodySystem::contact_velocity(int i) const {
  return pdot_ + rot_ * omega_.cross(points_[static_cast<std::size_t>(i)]);
}

void FreeBodySystem::contact_jacobian(int i, Eigen::Ref<Eigen::MatrixXd> jacobian) {
  // v_c = ṗ + R (ω × r) = ṗ − R [r]× ω.
  jacobian.leftCols<3>().setIdentity();
  jacobian.rightCols<3>() = -rot_ * skew(points_[static_cast<std::size_t>(i)]);
}

void FreeBodySystem::add_contact_force(int i, const Eigen::Vector3d& force) {
  // J_iᵀ f = [f; r × Rᵀ f].
  external_.head<3>() += force;
  external_.tail<3>() += points_[static_cast<std::size_t>(i)].cross(rot_.transpose() * force);
}

void FreeBodySystem::add_base_wrench(const Eigen::Vector3d& force, const Eigen::Vector3d& torque) {
  external_.head<3>() += force;
  external_.tail<3>() += rot_.transpose() * torque;
}

void FreeBodySystem::forward_dynamics(const Eigen::Ref<const Eigen::VectorXd>& tau,
                                      Eigen::Ref<Eigen::VectorXd> vdot) {
  // Newton-Euler about the CoM: m p̈ = f − m g e_z, I ω̇ + ω × I ω = τ (body frame).
  const Eigen::Matrix<double, 6, 1> total = tau + external_;
  vdot.head<3>() = total.head<3>() / mass_ - gravity_ * Eigen::Vector3d::UnitZ();
  vdot.tail<3>() = inertia_inv_ * (total.tail<3>() - omega_.cross(inertia_ * omega_));
}

void FreeBodySystem::mass_matrix(Eigen::Ref<Eigen::MatrixXd> mass) {
  mass.setZero();
  mass.topLeftCorner<3, 3>() = mass_ * Eigen::Matrix3d::Identity();
  mass.bottomRightCorner<3, 3>() = inertia_;
}

void FreeBodySystem::velocity_map(const Eigen::Ref<const Eigen::VectorXd>& q,
                                  Eigen::Ref<Eigen::MatrixXd> map) const {
  // q̇_quat = ½ q ⊗ (ω, 0): vector part ½ (w I + [q_v]×) ω, scalar part −½ q_vᵀ ω.
  map.setZero();
  map.topLeftCorner<3, 3>().setIdentity();
  const Eigen::Vector3d qv = q.segment<3>(3);
  map.block<3, 3>(3, 3) = 0.5 * (q[6] * Eigen::Matrix3d::Identity() + skew(qv));
  map.block<1, 3>(6, 3) = -0.5 * qv.transpose();
}

void FreeBodySystem::integrate(const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                               Eigen::Ref<Eigen::VectorXd> q_out) const {
  const Eigen::Vector3d rotation = v.tail<3>() * dt;
  const double angle = rotation.norm();
  Eigen::Quaterniond dq = Eigen::Quaterniond::Identity();
  if (angle > 0.0) dq = Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation / angle));
  const Eigen::Quaterniond next = (read_quaternion(q) * dq).normalized();
  q_out.head<3>() = q.head<3>() + v.head<3>() * dt;
  q_out.segment<4>(3) = next.coeffs();
}

void FreeBodySystem::normalize(Eigen::Ref<Eigen::VectorXd> q) const { q.segment<4>(3).normalize(); }

double FreeBodySystem::mechanical_energy() {
  return 0.5 * mass_ * pdot_.squaredNorm() + 0.5 * omega_.dot(inertia_ * omega_) +
         mass_ * gravity_ * p_.z();
}

Eigen::Vector3d FreeBodySystem::angular_momentum() { return rot_ * (inertia_ * omega_); }

}  // namespace fmpc::sim
