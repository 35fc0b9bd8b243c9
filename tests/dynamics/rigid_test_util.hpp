#pragma once
// Shared helpers for the rigid-body tests: robot paths and seeded random states.
#include <random>
#include <string>

#include <Eigen/Core>

#include "fmpc/dynamics/rigid_body.hpp"

namespace fmpc::dynamics::testing {

inline std::string robot_urdf(const std::string& name) {
  return std::string(FMPC_SOURCE_DIR) + "/data/robots/" + name + ".urdf";
}

/// Random configuration: base anywhere near the origin, random unit quaternion, joints uniform
/// within their limits.
inline Eigen::VectorXd random_q(const Model& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd q(m.nq);
  q.head<3>() = Eigen::Vector3d(u(rng), u(rng), 1.0 + u(rng));
  Eigen::Vector4d quat(u(rng), u(rng), u(rng), u(rng));
  quat.normalize();
  q.segment<4>(3) = quat;
  for (int j = 0; j < m.njoints(); ++j) {
    const double lo = std::max(m.lower_limit[j], -3.0), hi = std::min(m.upper_limit[j], 3.0);
    q[7 + j] = lo + 0.5 * (u(rng) + 1.0) * (hi - lo);
  }
  return q;
}

inline Eigen::VectorXd random_v(const Model& m, std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(m.nv);
  for (int k = 0; k < m.nv; ++k) v[k] = u(rng);
  return v;
}

inline double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

}  // namespace fmpc::dynamics::testing
