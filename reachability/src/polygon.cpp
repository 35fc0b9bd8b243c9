#include "fmpc/reachability/polygon.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_2.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::reachability {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_2;

using miqp::refuse;

// Relative tolerance for deciding that a vertex of a half-plane arrangement satisfies the other
// half-planes (the data are metres, of order 1).
constexpr double kFeasTol = 1e-10;

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

Eigen::Vector2d nearest_boundary_point(std::span<const Eigen::Vector2d> vertices,
                                       const Eigen::Vector2d& p) {
  const std::size_t n = vertices.size();
  Eigen::Vector2d best = vertices.front();
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d& a = vertices[k];
    const Eigen::Vector2d ab = vertices[(k + 1) % n] - a;
    const double u = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const Eigen::Vector2d q = a + u * ab;
    const double d = (p - q).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  return best;
}

Eigen::Matrix2d rotation(double yaw) {
  Eigen::Matrix2d R;
  R << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
  return R;
}

ConvexPolygon::ConvexPolygon(std::vector<Eigen::Vector2d> ccw_vertices)
    : vertices_(std::move(ccw_vertices)) {
  const int n = static_cast<int>(vertices_.size());
  A_.resize(n, 2);
  b_.resize(n);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d e = vertices_[(k + 1) % n] - vertices_[k];
    // Counter-clockwise order: the interior is on the left, so (e_y, −e_x) points outward.
    const Eigen::Vector2d normal = Eigen::Vector2d(e.y(), -e.x()).normalized();
    A_.row(k) = normal.transpose();
    b_(k) = normal.dot(vertices_[k]);
  }
}

ConvexPolygon ConvexPolygon::from_points(const std::vector<Eigen::Vector2d>& points) {
  std::vector<Point> in;
  in.reserve(points.size());
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite()) refuse("points", "finite coordinates", "a NaN or infinite point");
    in.emplace_back(p.x(), p.y());
  }
  std::vector<Point> hull;
  // CGAL returns the extreme points in counter-clockwise order (collinear points dropped).
  CGAL::convex_hull_2(in.begin(), in.end(), std::back_inserter(hull));
  if (hull.size() < 3)
    refuse("points", "at least three non-collinear points",
           std::to_string(points.size()) + " points whose hull has " + std::to_string(hull.size()) +
               " vertices");
  std::vector<Eigen::Vector2d> v;
  v.reserve(hull.size());
  for (const Point& p : hull) v.emplace_back(p.x(), p.y());
  ConvexPolygon poly(std::move(v));
  // A sliver of nearly collinear points has no usable interior.
  double extent = 0.0;
  for (const Eigen::Vector2d& p : poly.vertices_)
    extent = std::max(extent, p.lpNorm<Eigen::Infinity>());
  if (poly.area() <= 1e-14 * std::max(1.0, extent * extent))
    refuse("points", "a hull with positive area", "area " + std::to_string(poly.area()));
  return poly;
}

ConvexPolygon ConvexPolygon::rectangle(double x_min, double x_max, double y_min, double y_max) {
  if (!(x_min < x_max))
    refuse("x_min, x_max", "x_min < x_max", std::to_string(x_min) + ", " + std::to_string(x_max));
  if (!(y_min < y_max))
    refuse("y_min, y_max", "y_min < y_max", std::to_string(y_min) + ", " + std::to_string(y_max));
  return from_points({{x_min, y_min}, {x_max, y_min}, {x_max, y_max}, {x_min, y_max}});
}

ConvexPolygon ConvexPolygon::from_halfspaces(const Eigen::Ref<const Eigen::MatrixX2d>& A,
                                             const Eigen::Ref<const Eigen::VectorXd>& b) {
  const int m = static_cast<int>(A.rows());
  if (b.size() != m)
    refuse("b", "size " + std::to_string(m) + " (rows of A)", std::to_string(b.size()));
  if (m < 3) refuse("A", "at least 3 half-planes", std::to_string(m));
  if (!A.allFinite() || !b.allFinite()) refuse("A, b", "finite entries", "NaN or infinity");
  Eigen::MatrixX2d N(m, 2);
  Eigen::VectorXd d(m);
  std::vector<double> angles;
  for (int k = 0; k < m; ++k) {
    const double len = A.row(k).norm();
    if (len == 0.0) refuse("A", "nonzero rows", "row " + std::to_string(k) + " zero");
    N.row(k) = A.row(k) / len;
    d(k) = b(k) / len;
    angles.push_back(std::atan2(N(k, 1), N(k, 0)));
  }
  // Bounded iff the outward normals leave no angular gap of π or more.
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2.0 * std::numbers::pi - angles.back();
  for (std::size_t k = 1; k < angles.size(); ++k) gap = std::max(gap, angles[k] - angles[k - 1]);
  if (gap >= std::numbers::pi - 1e-12)
    refuse("A", "outward normals that enclose a bounded region",
           "an angular gap of " + std::to_string(gap) + " rad");
  // Vertices of the arrangement that satisfy every half-plane; their hull is the polygon.
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      Eigen::Matrix2d M;
      M.row(0) = N.row(i);
      M.row(1) = N.row(j);
      const double det = M.determinant();
      if (std::abs(det) < 1e-12) continue;  // parallel edges
      const Eigen::Vector2d x = M.inverse() * Eigen::Vector2d(d(i), d(j));
      const double scale = 1.0 + x.lpNorm<Eigen::Infinity>();
      if (((N * x - d).array() <= kFeasTol * scale).all()) pts.push_back(x);
    }
  }
  if (pts.size() < 3)
    refuse("A, b", "half-planes whose intersection has an interior",
           std::to_string(pts.size()) + " feasible vertices");
  return from_points(pts);
}

bool ConvexPolygon::contains(const Eigen::Vector2d& p, double tol) const {
  return ((A_ * p - b_).array() <= tol).all();
}

double ConvexPolygon::signed_distance(const Eigen::Vector2d& p) const {
  const Eigen::VectorXd slack = A_ * p - b_;  // unit normals: distances to the edge lines
  if ((slack.array() <= 0.0).all()) return slack.maxCoeff();
  double best = std::numeric_limits<double>::infinity();
  const int n = num_edges();
  for (int k = 0; k < n; ++k)
    best = std::min(best, point_segment_distance(p, vertices_[k], vertices_[(k + 1) % n]));
  return best;
}

Eigen::Vector2d ConvexPolygon::nearest_point(const Eigen::Vector2d& p) const {
  return contains(p) ? p : nearest_boundary_point(vertices_, p);
}

double ConvexPolygon::area() const {
  double twice = 0.0;
  const int n = num_edges();
  for (int k = 0; k < n; ++k) twice += cross(vertices_[k], vertices_[(k + 1) % n]);
  return 0.5 * twice;
}

Eigen::Vector2d ConvexPolygon::centroid() const {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  const int n = num_edges();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d& p = vertices_[k];
    const Eigen::Vector2d& q = vertices_[(k + 1) % n];
    c += (p + q) * cross(p, q);
  }
  return c / (6.0 * area());
}

double ConvexPolygon::inradius() const {
  // max t s.t. a_kᵀx + t ≤ b_k: an LP in (x, t) whose optimum is at a vertex where three rows are
  // active; the polygons here have few edges, so enumerate.
  const int n = num_edges();
  double best = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        Eigen::Matrix3d M;
        M << A_(i, 0), A_(i, 1), 1.0, A_(j, 0), A_(j, 1), 1.0, A_(k, 0), A_(k, 1), 1.0;
        if (std::abs(M.determinant()) < 1e-12) continue;
        const Eigen::Vector3d z = M.partialPivLu().solve(Eigen::Vector3d(b_(i), b_(j), b_(k)));
        const Eigen::VectorXd slack = b_ - A_ * z.head<2>() - Eigen::VectorXd::Constant(n, z(2));
        if (slack.minCoeff() >= -kFeasTol) best = std::max(best, z(2));
      }
  return best;
}

ConvexPolygon ConvexPolygon::shrink(double d) const {
  if (!(d >= 0.0) || !std::isfinite(d)) refuse("d", "a finite distance >= 0", std::to_string(d));
  if (d == 0.0) return *this;
  const double rin = inradius();
  if (d >= rin - 1e-12)
    refuse("d", "a shrink distance below the inradius " + std::to_string(rin), std::to_string(d));
  return from_halfspaces(A_, b_ - Eigen::VectorXd::Constant(num_edges(), d));
}

ConvexPolygon ConvexPolygon::expand(double d) const {
  if (!(d >= 0.0) || !std::isfinite(d)) refuse("d", "a finite distance >= 0", std::to_string(d));
  if (d == 0.0) return *this;
  return from_halfspaces(A_, b_ + Eigen::VectorXd::Constant(num_edges(), d));
}

ConvexPolygon ConvexPolygon::transformed(const Eigen::Vector2d& translation, double yaw) const {
  const Eigen::Matrix2d R = rotation(yaw);
  std::vector<Eigen::Vector2d> v;
  v.reserve(vertices_.size());
  for (const Eigen::Vector2d& p : vertices_) v.push_back(R * p + translation);
  return ConvexPolygon(std::move(v));  // a rotation keeps the counter-clockwise order
}

}  // namespace fmpc::reachability
