/// @file support_hull.cpp
/// Fixed-capacity convex hull and polygon queries for the MPC adapter's support polygon
/// (docs/mpc.md, "Angular momentum in the loop").
#include "fmpc/mpc/support_hull.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <vector>

#include "fmpc/reachability/support.hpp"

namespace fmpc::mpc {
namespace {

// Error-free transformations: a + b = s + e and a b = p + e exactly (Knuth's two-sum and the
// fused multiply-add product).
void two_sum(double a, double b, double& s, double& e) {
  s = a + b;
  const double bb = s - a;
  e = (a - (s - bb)) + (b - bb);
}

void two_product(double a, double b, double& p, double& e) {
  p = a * b;
  e = std::fma(a, b, -p);
}

// Exact sign of Σ terms: the terms are accumulated into a non-overlapping expansion of
// increasing magnitude (each new term added by a chain of two-sums), whose largest nonzero
// component carries the sign.
int exact_sign(const double* terms, int count) {
  std::array<double, 40> e{};
  int len = 0;
  for (int t = 0; t < count; ++t) {
    double q = terms[t];
    int out = 0;
    for (int i = 0; i < len; ++i) {
      double s = 0.0, h = 0.0;
      two_sum(q, e[static_cast<std::size_t>(i)], s, h);
      q = s;
      if (h != 0.0) e[static_cast<std::size_t>(out++)] = h;
    }
    if (q != 0.0) e[static_cast<std::size_t>(out++)] = q;
    len = out;
  }
  for (int i = len; i-- > 0;) {
    if (e[static_cast<std::size_t>(i)] > 0.0) return 1;
    if (e[static_cast<std::size_t>(i)] < 0.0) return -1;
  }
  return 0;
}

}  // namespace

int orientation(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double left = (b.x() - a.x()) * (c.y() - a.y());
  const double right = (b.y() - a.y()) * (c.x() - a.x());
  const double det = left - right;
  // Shewchuk's bound for this evaluation: beyond it the rounded sign is the exact one.
  constexpr double eps = std::numeric_limits<double>::epsilon() / 2.0;
  const double bound = (3.0 + 16.0 * eps) * eps * (std::abs(left) + std::abs(right));
  if (det > bound) return 1;
  if (det < -bound) return -1;
  // Exact: each difference is hi + lo (two-sum), each product of two such sums is four exact
  // products of two doubles each.
  double dx1 = 0.0, ex1 = 0.0, dy2 = 0.0, ey2 = 0.0, dy1 = 0.0, ey1 = 0.0, dx2 = 0.0, ex2 = 0.0;
  two_sum(b.x(), -a.x(), dx1, ex1);
  two_sum(c.y(), -a.y(), dy2, ey2);
  two_sum(b.y(), -a.y(), dy1, ey1);
  two_sum(c.x(), -a.x(), dx2, ex2);
  std::array<double, 16> terms{};
  int n = 0;
  auto add_product = [&](double x, double y, double sign) {
    double p = 0.0, e = 0.0;
    two_product(x, y, p, e);
    terms[static_cast<std::size_t>(n++)] = sign * p;
    terms[static_cast<std::size_t>(n++)] = sign * e;
  };
  for (double x : {dx1, ex1})
    for (double y : {dy2, ey2}) add_product(x, y, 1.0);
  for (double x : {dy1, ey1})
    for (double y : {dx2, ex2}) add_product(x, y, -1.0);
  return exact_sign(terms.data(), n);
}

bool FixedPolygon::set_hull(const Eigen::Vector2d* points, int count) {
  n_ = 0;
  if (count > kMaxPoints || count < 3) return false;
  std::array<Eigen::Vector2d, kMaxPoints> p{};
  std::copy(points, points + count, p.begin());
  auto lex = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  };
  std::sort(p.begin(), p.begin() + count, lex);
  // Andrew's monotone chain: the lower hull left to right, then the upper hull right to left;
  // a turn that is not strictly counter-clockwise drops the middle point (collinear and
  // repeated points are not vertices, as in CGAL's hull).
  std::array<Eigen::Vector2d, 2 * kMaxPoints> h{};
  int k = 0;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d& q = p[static_cast<std::size_t>(i)];
    while (k >= 2 && orientation(h[static_cast<std::size_t>(k - 2)],
                                 h[static_cast<std::size_t>(k - 1)], q) <= 0)
      --k;
    h[static_cast<std::size_t>(k++)] = q;
  }
  const int lower = k + 1;
  for (int i = count - 1; i-- > 0;) {
    const Eigen::Vector2d& q = p[static_cast<std::size_t>(i)];
    while (k >= lower && orientation(h[static_cast<std::size_t>(k - 2)],
                                     h[static_cast<std::size_t>(k - 1)], q) <= 0)
      --k;
    h[static_cast<std::size_t>(k++)] = q;
  }
  const int vertices = k - 1;  // the first point closes the chain
  if (vertices < 3 || vertices > kCapacity) return false;
  for (int i = 0; i < vertices; ++i)
    v_[static_cast<std::size_t>(i)] = h[static_cast<std::size_t>(i)];
  n_ = vertices;
  set_edges();
  return true;
}

void FixedPolygon::set_edges() {
  for (int k = 0; k < n_; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    const Eigen::Vector2d e = v_[static_cast<std::size_t>((k + 1) % n_)] - v_[i];
    // Counter-clockwise: the interior is on the left, so (e_y, −e_x) points outward.
    const Eigen::Vector2d normal = Eigen::Vector2d(e.y(), -e.x()).normalized();
    a_[i] = normal;
    b_[i] = normal.dot(v_[i]);
  }
}

bool FixedPolygon::expand(double d, FixedPolygon& out) const {
  if (!(d >= 0.0) || !std::isfinite(d)) {
    throw std::invalid_argument("d: expected a finite distance >= 0, got " + std::to_string(d));
  }
  if (d == 0.0) {
    out = *this;
    return true;
  }
  // The vertices of the arrangement of the moved edge lines that satisfy every moved line,
  // then their hull (the steps of ConvexPolygon::from_halfspaces, the same arithmetic).
  std::array<Eigen::Vector2d, kCapacity> normal{};
  std::array<double, kCapacity> dist{};
  for (int k = 0; k < n_; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    const double bk = b_[i] + d;
    const double len = a_[i].norm();
    normal[i] = a_[i] / len;
    dist[i] = bk / len;
  }
  std::array<Eigen::Vector2d, kMaxPoints> pts{};
  int count = 0;
  for (int i = 0; i < n_; ++i) {
    for (int j = i + 1; j < n_; ++j) {
      Eigen::Matrix2d M;
      M.row(0) = normal[static_cast<std::size_t>(i)].transpose();
      M.row(1) = normal[static_cast<std::size_t>(j)].transpose();
      const double det = M.determinant();
      if (std::abs(det) < 1e-12) continue;  // parallel edges
      const Eigen::Vector2d x = M.inverse() * Eigen::Vector2d(dist[static_cast<std::size_t>(i)],
                                                              dist[static_cast<std::size_t>(j)]);
      const double scale = 1.0 + x.lpNorm<Eigen::Infinity>();
      bool feasible = true;
      for (int k = 0; k < n_ && feasible; ++k) {
        const std::size_t kk = static_cast<std::size_t>(k);
        const double slack = (normal[kk].x() * x.x() + normal[kk].y() * x.y()) - dist[kk];
        feasible = slack <= kFeasTol * scale;
      }
      if (!feasible) continue;
      if (count >= kMaxPoints) return false;
      pts[static_cast<std::size_t>(count++)] = x;
    }
  }
  return out.set_hull(pts.data(), count);
}

bool FixedPolygon::contains(const Eigen::Vector2d& p, double tol) const {
  for (int k = 0; k < n_; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    if (!((a_[i].x() * p.x() + a_[i].y() * p.y()) - b_[i] <= tol)) return false;
  }
  return true;
}

double FixedPolygon::signed_distance(const Eigen::Vector2d& p) const {
  bool inside = true;
  double largest = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < n_; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    const double slack = (a_[i].x() * p.x() + a_[i].y() * p.y()) - b_[i];
    inside = inside && slack <= 0.0;
    largest = std::max(largest, slack);
  }
  if (inside) return largest;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n_; ++k) {
    best = std::min(
        best, reachability::point_segment_distance(p, v_[static_cast<std::size_t>(k)],
                                                   v_[static_cast<std::size_t>((k + 1) % n_)]));
  }
  return best;
}

Eigen::Vector2d FixedPolygon::nearest_point(const Eigen::Vector2d& p) const {
  if (contains(p)) return p;
  return reachability::nearest_boundary_point(
      std::span<const Eigen::Vector2d>(v_.data(), static_cast<std::size_t>(n_)), p);
}

reachability::ConvexPolygon FixedPolygon::to_polygon() const {
  return reachability::ConvexPolygon::from_points(
      std::vector<Eigen::Vector2d>(v_.begin(), v_.begin() + n_));
}

void observed_support(const dynamics::RobotDescription& r, const dynamics::WalkingObservation& obs,
                      FixedPolygon& out) {
  std::array<Eigen::Vector2d, 8> corners{};
  int count = 0;
  auto add = [&](dynamics::Side side, const dynamics::FootPose& pose) {
    if (!pose.position.allFinite() || !std::isfinite(pose.yaw)) {
      throw std::invalid_argument("contact pose: expected finite position and yaw, got NaN/Inf");
    }
    const reachability::FootShape shape =
        side == dynamics::Side::left
            ? reachability::FootShape{r.sole_x_min, r.sole_x_max, r.sole_y_min, r.sole_y_max}
            : reachability::FootShape{r.sole_x_min, r.sole_x_max, -r.sole_y_max, -r.sole_y_min};
    reachability::Pose2 p2;
    p2.position = pose.position.head<2>();
    p2.yaw = pose.yaw;
    // The sole corners counter-clockwise from the back right one (FootShape::corners).
    const std::array<Eigen::Vector2d, 4> local = {
        Eigen::Vector2d(shape.x_min, shape.y_min), Eigen::Vector2d(shape.x_max, shape.y_min),
        Eigen::Vector2d(shape.x_max, shape.y_max), Eigen::Vector2d(shape.x_min, shape.y_max)};
    for (const Eigen::Vector2d& c : local)
      corners[static_cast<std::size_t>(count++)] = p2.to_world(c);
  };
  if (obs.left_contact) add(dynamics::Side::left, obs.left_foot);
  if (obs.right_contact) add(dynamics::Side::right, obs.right_foot);
  if (count == 0)
    throw std::invalid_argument("contacts: expected at least one foot contact, got none");
  if (!out.set_hull(corners.data(), count)) {
    throw std::invalid_argument("contacts: expected a support polygon with positive area");
  }
}

}  // namespace fmpc::mpc
