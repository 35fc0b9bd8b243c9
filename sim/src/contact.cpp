#include "fmpc/sim/contact.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fmpc::sim {
namespace {

void refuse(const std::string& field, const std::string& expected, double got) {
  throw std::invalid_argument(field + ": expected " + expected + ", got " + std::to_string(got));
}

}  // namespace

void ContactParameters::validate() const {
  if (!(stiffness > 0.0) || !std::isfinite(stiffness))
    refuse("contact.stiffness", "a finite value > 0", stiffness);
  if (!(exponent >= 1.0) || !std::isfinite(exponent))
    refuse("contact.exponent", "a finite value >= 1", exponent);
  if (!(dissipation >= 0.0) || !std::isfinite(dissipation))
    refuse("contact.dissipation", "a finite value >= 0", dissipation);
  if (!(friction >= 0.0) || !std::isfinite(friction))
    refuse("contact.friction", "a finite value >= 0", friction);
  if (!(slip_velocity > 0.0) || !std::isfinite(slip_velocity))
    refuse("contact.slip_velocity", "a finite value > 0", slip_velocity);
}

ContactForce contact_force(const ContactParameters& p, double depth, const Eigen::Vector3d& normal,
                           const Eigen::Vector3d& velocity, bool with_derivatives) {
  ContactForce out;
  if (!(depth > 0.0)) return out;
  const double rate = -normal.dot(velocity);  // δ̇: the point moves into the terrain
  const double spring = p.stiffness * std::pow(depth, p.exponent);
  const double factor = 1.0 + p.dissipation * rate;
  if (factor <= 0.0) return out;  // separating faster than 1/d: Hunt-Crossley would pull
  const double fn = spring * factor;
  const Eigen::Vector3d vt = velocity - normal * normal.dot(velocity);
  const double s = std::sqrt(vt.squaredNorm() + p.slip_velocity * p.slip_velocity);
  const Eigen::Vector3d direction = normal - (p.friction / s) * vt;  // force per unit f_n
  out.normal_force = fn;
  out.force = fn * direction;
  if (!with_derivatives) return out;
  // ∂f_n/∂δ and ∂f_n/∂δ̇, with ∂δ/∂p = ∂δ̇/∂v = −nᵀ.
  const double dfn_ddepth = p.exponent * p.stiffness * std::pow(depth, p.exponent - 1.0) * factor;
  const double dfn_drate = spring * p.dissipation;
  out.d_position = -dfn_ddepth * direction * normal.transpose();
  const Eigen::Matrix3d tangent = Eigen::Matrix3d::Identity() - normal * normal.transpose();
  const Eigen::Matrix3d du_dvt =
      (Eigen::Matrix3d::Identity() - vt * vt.transpose() / (s * s)) / s;  // ∂(v_t/s)/∂v_t
  out.d_velocity = -dfn_drate * direction * normal.transpose() - p.friction * fn * du_dvt * tangent;
  return out;
}

}  // namespace fmpc::sim
