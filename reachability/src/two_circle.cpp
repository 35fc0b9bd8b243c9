#include "fmpc/reachability/two_circle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::reachability {
namespace {

using miqp::refuse;

}  // namespace

void ReachLimits::validate() const {
  const double v[4] = {x_min, x_max, y_min, y_max};
  for (double x : v)
    if (!std::isfinite(x)) refuse("reach limits", "finite values", std::to_string(x));
  if (!(x_min < x_max))
    refuse("x_min, x_max", "x_min < x_max", std::to_string(x_min) + ", " + std::to_string(x_max));
  if (!(y_min < y_max))
    refuse("y_min, y_max", "y_min < y_max", std::to_string(y_min) + ", " + std::to_string(y_max));
}

bool TwoCircleReach::contains(const Eigen::Vector2d& p, double tol) const {
  return disc_violation(p) <= tol;
}

double TwoCircleReach::disc_violation(const Eigen::Vector2d& p) const {
  return std::max((p - centres[0]).norm(), (p - centres[1]).norm()) - radius;
}

TwoCircleReach TwoCircleReach::mirrored() const {
  // Rebuilt rather than reflected, so that centres[0] again carries the (new) y_min side.
  return two_circle_reach(limits.mirrored());
}

TwoCircleReach two_circle_reach(const ReachLimits& limits) {
  limits.validate();
  const double x_mid = 0.5 * (limits.x_min + limits.x_max);
  const double y_mid = 0.5 * (limits.y_min + limits.y_max);
  const double a = y_mid - limits.y_min;  // half the lateral range, > 0
  const double b = limits.x_max - x_mid;  // half the forward range, > 0
  // The circle through (x_mid, y_min) centred on x = x_mid that also passes through
  // (x_max, y_mid): r² = b² + (r − a)² gives r = (a² + b²)/(2a) (2.26). Its centre sits at
  // y_min + r ≥ y_mid exactly when r ≥ a, i.e. b ≥ a; only then is the lower arc between the two
  // crossings monotone in x, so that the lens is no wider than [x_min, x_max].
  if (b < a)
    refuse("reach limits",
           "x_max - x_min >= y_max - y_min for a two-circle lens spanning the limits",
           std::to_string(2.0 * b) + " < " + std::to_string(2.0 * a));
  TwoCircleReach reach;
  reach.limits = limits;
  reach.radius = (a * a + b * b) / (2.0 * a);
  reach.centres[0] = Eigen::Vector2d(x_mid, limits.y_min + reach.radius);
  reach.centres[1] = Eigen::Vector2d(x_mid, limits.y_max - reach.radius);
  return reach;
}

ConvexPolygon reach_rectangle(const ReachLimits& limits) {
  limits.validate();
  return ConvexPolygon::rectangle(limits.x_min, limits.x_max, limits.y_min, limits.y_max);
}

}  // namespace fmpc::reachability
