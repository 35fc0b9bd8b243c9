#include "fmpc/wbc/contact.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace fmpc::wbc {

const char* to_string(ContactMode mode) {
  switch (mode) {
    case ContactMode::none:
      return "none";
    case ContactMode::flat:
      return "flat";
    case ContactMode::toe_off:
      return "toe_off";
  }
  return "unknown";
}

Eigen::Matrix3Xd friction_pyramid(const Eigen::Vector3d& normal, double mu, int edges) {
  if (edges < 3) {
    throw std::invalid_argument("friction_pyramid: edges: expected >= 3, got " +
                                std::to_string(edges));
  }
  if (!(mu > 0.0) || !std::isfinite(mu)) {
    throw std::invalid_argument("friction_pyramid: mu: expected > 0, got " + std::to_string(mu));
  }
  if (!(std::abs(normal.norm() - 1.0) < 1e-9)) {
    throw std::invalid_argument("friction_pyramid: normal: expected a unit vector, got norm " +
                                std::to_string(normal.norm()));
  }
  // Two tangents completing the normal to a right-handed frame.
  const Eigen::Vector3d helper =
      std::abs(normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = (helper - helper.dot(normal) * normal).normalized();
  const Eigen::Vector3d t2 = normal.cross(t1);
  // An inscribed pyramid: its edges lie on the cone |f_t| = μ f_n, so every force it allows
  // is inside the true cone (conservative for the simulator's Coulomb friction).
  Eigen::Matrix3Xd beta(3, edges);
  const double scale = 1.0 / std::sqrt(1.0 + mu * mu);
  for (int j = 0; j < edges; ++j) {
    const double a = 2.0 * std::numbers::pi * j / edges;
    beta.col(j) = scale * (normal + mu * (std::cos(a) * t1 + std::sin(a) * t2));
  }
  return beta;
}

void FootGeometry::points(ContactMode mode, std::array<Eigen::Vector2d, kPointsPerFoot>& offsets,
                          std::array<bool, kPointsPerFoot>& active) const {
  offsets = corners;
  switch (mode) {
    case ContactMode::none:
      active = {false, false, false, false};
      return;
    case ContactMode::flat:
      active = {true, true, true, true};
      return;
    case ContactMode::toe_off:
      // 5.5.2: the support shrinks to the toe; the two points at the ends of the toe line
      // (rather than the dissertation's single point) keep the roll torque available.
      offsets[0] = {toe_x, corners[0].y()};
      offsets[1] = {toe_x, corners[1].y()};
      active = {true, true, false, false};
      return;
  }
}

FootGeometry foot_geometry(const dynamics::Model& model, dynamics::Side side) {
  const std::string s = side == dynamics::Side::left ? "l" : "r";
  FootGeometry g;
  g.sole_frame = model.frame_id(s + "_sole");
  const dynamics::Frame& sole = model.frames[static_cast<std::size_t>(g.sole_frame)];
  const char* names[kPointsPerFoot] = {"_sole_fl", "_sole_fr", "_sole_rl", "_sole_rr"};
  // Offsets in the sole frame: both frames hang on the same foot body.
  auto offset = [&](const std::string& name) {
    const dynamics::Frame& f = model.frames[static_cast<std::size_t>(model.frame_id(name))];
    if (f.body != sole.body) {
      throw std::invalid_argument("foot_geometry: " + name + ": expected a frame on the body of " +
                                  s + "_sole, got body " + std::to_string(f.body));
    }
    const Eigen::Vector3d p = sole.placement.R.transpose() * (f.placement.p - sole.placement.p);
    return p;
  };
  for (int i = 0; i < kPointsPerFoot; ++i) {
    const Eigen::Vector3d p = offset(s + names[i]);
    g.corners[static_cast<std::size_t>(i)] = p.head<2>();
  }
  g.toe_x = offset(s + "_toe").x();
  return g;
}

}  // namespace fmpc::wbc
