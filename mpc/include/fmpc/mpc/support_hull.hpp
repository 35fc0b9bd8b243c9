#pragma once
/// @file support_hull.hpp
/// A convex polygon held in fixed-capacity storage, for the support polygon of the feet in
/// contact that the MPC adapter rebuilds at every control tick (docs/mpc.md, "Angular momentum
/// in the loop"): the hull of at most a few dozen points by Andrew's monotone chain with an
/// exact orientation test, the edge normals, and the queries split_vrp needs, without touching
/// the heap. The vertices, their order (counter-clockwise from the lexicographically smallest
/// vertex) and every normal are the numbers reachability::ConvexPolygon computes from CGAL's
/// hull of the same points, so both give the same CoP and CMP.

#include <array>

#include <Eigen/Core>

#include "fmpc/dynamics/robot.hpp"
#include "fmpc/dynamics/walking_control.hpp"
#include "fmpc/reachability/polygon.hpp"

namespace fmpc::mpc {

/// Sign of the orientation of (a, b, c): +1 counter-clockwise, -1 clockwise, 0 collinear,
/// decided exactly for double inputs (a floating-point filter, then an error-free expansion).
int orientation(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

/// A convex polygon of at most kCapacity vertices, counter-clockwise (no heap storage).
class FixedPolygon {
 public:
  static constexpr int kCapacity = 32;       ///< vertices
  static constexpr int kMaxPoints = 64;      ///< points a hull is taken of
  static constexpr double kFeasTol = 1e-10;  ///< as reachability::ConvexPolygon's arrangement

  /// Replaces the polygon by the convex hull of points[0..count) (collinear and repeated points
  /// dropped). Returns false, leaving the polygon empty, when count exceeds kMaxPoints or the
  /// hull has fewer than three vertices.
  bool set_hull(const Eigen::Vector2d* points, int count);
  /// The polygon moved out by d >= 0 (every edge line shifted outward by d, as
  /// reachability::ConvexPolygon::expand): false when the arrangement has too many vertices.
  bool expand(double d, FixedPolygon& out) const;

  int size() const { return n_; }
  const Eigen::Vector2d& vertex(int k) const { return v_[static_cast<std::size_t>(k)]; }
  /// Unit outward normal and offset of edge k (from vertex k to k + 1): nᵀx <= b inside.
  const Eigen::Vector2d& normal(int k) const { return a_[static_cast<std::size_t>(k)]; }
  double offset(int k) const { return b_[static_cast<std::size_t>(k)]; }

  /// nᵀp − b <= tol for every edge.
  bool contains(const Eigen::Vector2d& p, double tol = 0.0) const;
  /// Negative inside (the largest edge slack), else the distance to the boundary.
  double signed_distance(const Eigen::Vector2d& p) const;
  /// The nearest point of the polygon to p (p itself when inside).
  Eigen::Vector2d nearest_point(const Eigen::Vector2d& p) const;
  /// The same polygon as a reachability::ConvexPolygon (allocates; for tests and callers that
  /// need one).
  reachability::ConvexPolygon to_polygon() const;

 private:
  void set_edges();
  std::array<Eigen::Vector2d, kCapacity> v_{};
  std::array<Eigen::Vector2d, kCapacity> a_{};
  std::array<double, kCapacity> b_{};
  int n_ = 0;
};

/// The support polygon of the feet in contact in an observation (both soles or the stance
/// sole), written into `out` without allocation: the same polygon as observed_support().
/// Throws std::invalid_argument when no foot is in contact or a pose is not finite.
void observed_support(const dynamics::RobotDescription& robot,
                      const dynamics::WalkingObservation& observation, FixedPolygon& out);

}  // namespace fmpc::mpc
