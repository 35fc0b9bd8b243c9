#pragma once
/// @file toe_off.hpp
/// The toe-off criteria of dissertation 5.5.1 (Figure 5.6). Toe-off starts only when all hold:
///  1. the desired and the current ICP lie inside the toe-off support polygon (the convex hull
///     of the leading foot and the trailing foot's toe line);
///  2. both are within a distance of the leading foothold;
///  3. the trailing foot's CoP is within a distance of its toe line;
///  4. the desired CMP is within a distance of the toe-off support polygon;
///  5. the trailing knee is straight enough.
/// The control side (5.5.2: contact points on the toe line, the foot's pitch left free) is in
/// contact.hpp and the controller.

#include <Eigen/Core>
#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/wbc/contact.hpp"

namespace fmpc::wbc {

struct ToeOffSettings {
  double icp_foothold_distance = 0.25;  ///< criterion 2 [m]
  double cop_toe_distance = 0.06;       ///< criterion 3 [m]
  /// Criterion 4 [m]. 6 cm: on 0.4 m steps the feedback CMP of a trailing foot that is about
  /// to roll sits a few cm behind the toe polygon; 3 cm delayed toe-off by ~0.1 s and the
  /// leading knee collapsed meanwhile (docs/wbc.md).
  double cmp_polygon_distance = 0.06;
  double knee_max = 0.6;  ///< criterion 5: trailing knee angle at most [rad]
};

struct ToeOffInput {
  dynamics::FootPose trailing;  ///< trailing (toe-off) foot's sole pose
  dynamics::FootPose leading;   ///< leading foot's sole pose (the foothold)
  Eigen::Vector2d desired_icp = Eigen::Vector2d::Zero();
  Eigen::Vector2d icp = Eigen::Vector2d::Zero();
  Eigen::Vector2d trailing_cop = Eigen::Vector2d::Zero();
  Eigen::Vector2d desired_cmp = Eigen::Vector2d::Zero();
  double trailing_knee = 0.0;
};

/// Which criteria passed.
struct ToeOffCheck {
  bool icp_in_polygon = false;
  bool icp_near_foothold = false;
  bool cop_near_toe = false;
  bool cmp_near_polygon = false;
  bool knee_straight = false;
  bool ok() const {
    return icp_in_polygon && icp_near_foothold && cop_near_toe && cmp_near_polygon && knee_straight;
  }
};

/// Evaluates 5.5.1 for two feet of the given sole geometry (the same for both feet).
ToeOffCheck toe_off_check(const ToeOffInput& in, const FootGeometry& trailing_foot,
                          const FootGeometry& leading_foot, const ToeOffSettings& settings);

/// World xy vertices of a foot's contact points in a mode (active points only).
std::vector<Eigen::Vector2d> support_points(const dynamics::FootPose& pose,
                                            const FootGeometry& foot, ContactMode mode);

}  // namespace fmpc::wbc
