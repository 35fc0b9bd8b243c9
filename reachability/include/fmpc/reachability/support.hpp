#pragma once
/// @file support.hpp
/// Support polygons of the current contacts: the convex hull (CGAL) of the contact points of one
/// or two feet, each flat (four sole corners), on its toe line (two front corners) or on a single
/// toe-off point (dissertation 5.5.1, Figure 5.6). Shrink and expand for 3.44 and 3.45 are
/// ConvexPolygon::shrink / expand.

#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "fmpc/reachability/polygon.hpp"

namespace fmpc::reachability {

/// The sole as a rectangle in the foot (ankle) frame, x forward, y to the left.
struct FootShape {
  double x_min = -0.11;  ///< heel
  double x_max = 0.11;   ///< toe
  double y_min = -0.06;
  double y_max = 0.06;
  /// Throws std::invalid_argument unless finite with min < max.
  void validate() const;
  /// A sole of the given length and width centred on the ankle.
  static FootShape centred(double length, double width);
  /// Corners in counter-clockwise order from the back right one (foot frame).
  std::vector<Eigen::Vector2d> corners() const;
  /// The toe-off point: the middle of the front edge (foot frame).
  Eigen::Vector2d toe_point() const { return {x_max, 0.5 * (y_min + y_max)}; }
};

/// A planar foot pose.
struct Pose2 {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double yaw = 0.0;
  /// Foot-frame point to the world frame.
  Eigen::Vector2d to_world(const Eigen::Vector2d& local) const;
};

enum class ContactMode {
  flat,       ///< the four sole corners
  toe_line,   ///< the two front corners
  toe_point,  ///< the single toe-off point
};

constexpr std::string_view to_string(ContactMode m) {
  switch (m) {
    case ContactMode::flat:
      return "flat";
    case ContactMode::toe_line:
      return "toe_line";
    case ContactMode::toe_point:
      return "toe_point";
  }
  return "unknown";
}

struct FootContact {
  Pose2 pose;
  FootShape shape;
  ContactMode mode = ContactMode::flat;
  /// The contact points in the world frame.
  std::vector<Eigen::Vector2d> points() const;
};

/// Convex hull of all contact points; throws std::invalid_argument when the points span no area
/// (e.g. a lone toe point or toe line).
ConvexPolygon support_polygon(const std::vector<FootContact>& contacts);

}  // namespace fmpc::reachability
