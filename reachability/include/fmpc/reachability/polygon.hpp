#pragma once
/// @file polygon.hpp
/// Convex polygons in the plane, kept in both representations: counter-clockwise vertices and
/// half-planes A x ≤ b with unit outward normals (the rows of A). Used for reach rectangles and
/// polygons (dissertation 3.46), support polygons (3.42-3.45) and terrain footprints.

#include <Eigen/Dense>
#include <span>
#include <vector>

namespace fmpc::reachability {

/// Distance from p to the segment from a to b (a != b).
double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b);

/// Nearest point to p on the closed boundary through `vertices` (edge k from vertex k to vertex
/// k + 1, the last back to the first; at least one vertex); of equally near edges the first
/// one's point. Allocates nothing.
Eigen::Vector2d nearest_boundary_point(std::span<const Eigen::Vector2d> vertices,
                                       const Eigen::Vector2d& p);

/// A bounded convex polygon with nonempty interior.
class ConvexPolygon {
 public:
  /// Convex hull (CGAL convex_hull_2) of at least three non-collinear points; throws
  /// std::invalid_argument when the hull has no interior or a point is not finite.
  static ConvexPolygon from_points(const std::vector<Eigen::Vector2d>& points);
  /// Axis-aligned rectangle [x_min, x_max] x [y_min, y_max]; throws unless min < max.
  static ConvexPolygon rectangle(double x_min, double x_max, double y_min, double y_max);
  /// Intersection of the half-planes a_kᵀx ≤ b_k (rows of A need not be normalised, but must be
  /// nonzero); throws when the intersection is unbounded or has no interior.
  static ConvexPolygon from_halfspaces(const Eigen::Ref<const Eigen::MatrixX2d>& A,
                                       const Eigen::Ref<const Eigen::VectorXd>& b);

  /// Vertices in counter-clockwise order, no three collinear.
  const std::vector<Eigen::Vector2d>& vertices() const { return vertices_; }
  /// Unit outward normals; row k belongs to the edge from vertex k to vertex k+1.
  const Eigen::MatrixX2d& A() const { return A_; }
  /// Offsets: the polygon is {x : A x ≤ b}.
  const Eigen::VectorXd& b() const { return b_; }
  int num_edges() const { return static_cast<int>(vertices_.size()); }

  /// max_k (a_kᵀp − b_k) ≤ tol.
  bool contains(const Eigen::Vector2d& p, double tol = 0.0) const;
  /// Euclidean signed distance to the boundary: negative inside, positive outside.
  double signed_distance(const Eigen::Vector2d& p) const;
  /// Nearest point of the polygon to p: p itself when contains(p), else
  /// nearest_boundary_point(vertices(), p).
  Eigen::Vector2d nearest_point(const Eigen::Vector2d& p) const;
  double area() const;
  Eigen::Vector2d centroid() const;
  /// Radius of the largest inscribed disc (a small LP solved by enumeration of edge triples).
  double inradius() const;

  /// Every edge moved inward by distance d ≥ 0 (dissertation 3.44): exactly the points at least d
  /// inside the boundary. Edges may disappear; throws when d ≥ inradius() (nothing left).
  ConvexPolygon shrink(double d) const;
  /// Every edge moved outward by distance d ≥ 0 (dissertation 3.45), corners mitered: the
  /// half-planes a_kᵀx ≤ b_k + d.
  ConvexPolygon expand(double d) const;
  /// Rigid motion: rotate by yaw about the origin, then translate.
  ConvexPolygon transformed(const Eigen::Vector2d& translation, double yaw) const;

 private:
  explicit ConvexPolygon(std::vector<Eigen::Vector2d> ccw_vertices);
  std::vector<Eigen::Vector2d> vertices_;
  Eigen::MatrixX2d A_;
  Eigen::VectorXd b_;
};

/// 2-D rotation matrix of angle yaw.
Eigen::Matrix2d rotation(double yaw);

}  // namespace fmpc::reachability
