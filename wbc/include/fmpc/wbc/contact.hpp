#pragma once
/// @file contact.hpp
/// Contact model of the whole-body QP (dissertation 5.5): each contact point's force is a
/// nonnegative combination f = Σ_j β_j ρ_j of the unit edge vectors β_j of a linearized
/// friction cone (a pyramid with `edges` faces and friction coefficient μ), so unilaterality and
/// friction become the plain bounds ρ ≥ ρ_min. A foot carries four contact points: the sole
/// corners in flat contact, or two points on the toe line in toe-off (5.5.2); see docs/wbc.md.

#include <array>
#include <string>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/rigid_body.hpp"

namespace fmpc::wbc {

/// Number of contact points per foot in the QP (fixed, so the QP keeps its size at contact
/// switches; inactive points get zero force columns).
inline constexpr int kPointsPerFoot = 4;

/// Linearized friction cone of every contact point.
struct FrictionSettings {
  double mu = 0.7;       ///< friction coefficient of the pyramid (its faces touch the cone)
  int edges = 4;         ///< edges of the pyramid (>= 3)
  double rho_min = 0.0;  ///< lower bound of each ρ of an active point (>= 0)
};

/// How a foot touches the ground.
enum class ContactMode {
  none,     ///< in the air: no force
  flat,     ///< the four sole corners
  toe_off,  ///< two points on the toe line (5.5.2); the foot may pitch about it
};
const char* to_string(ContactMode mode);

/// Unit edge vectors β_j (columns, 3 x edges) of the pyramid about `normal` (unit): the edges
/// lie on the cone of half-angle atan(μ), evenly spaced in azimuth. Throws std::invalid_argument
/// for edges < 3, μ <= 0 or a non-unit normal.
Eigen::Matrix3Xd friction_pyramid(const Eigen::Vector3d& normal, double mu, int edges);

/// Sole geometry of one foot in its sole frame (x forward, z up, origin below the ankle).
struct FootGeometry {
  int sole_frame = -1;                                  ///< frame index of the sole ("l_sole")
  std::array<Eigen::Vector2d, kPointsPerFoot> corners;  ///< fl, fr, rl, rr (sole frame)
  double toe_x = 0.0;  ///< x of the toe-off line in the sole frame (the toe frame's x)

  /// Contact points (sole frame, z = 0) and their activity for a contact mode: the corners
  /// when flat; the toe line's ends (toe_x, y of the front corners) when in toe-off, the two
  /// rear points then inactive; nothing active when in the air.
  void points(ContactMode mode, std::array<Eigen::Vector2d, kPointsPerFoot>& offsets,
              std::array<bool, kPointsPerFoot>& active) const;
};

/// Reads the sole, corner and toe frames of one foot ("l_sole", "l_sole_fl", ..., "l_toe" for
/// the left). Throws std::invalid_argument naming a missing frame.
FootGeometry foot_geometry(const dynamics::Model& model, dynamics::Side side);

}  // namespace fmpc::wbc
