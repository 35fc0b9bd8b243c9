/// @file angular_momentum.cpp
/// CoP/CMP split of the MPC's VRP (docs/mpc.md, "Angular momentum in the loop").
#include "fmpc/mpc/angular_momentum.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "fmpc/reachability/support.hpp"

namespace fmpc::mpc {

CopCmpSplit split_vrp(const Eigen::Vector2d& vrp, const reachability::ConvexPolygon& support,
                      double cmp_margin) {
  if (!(cmp_margin >= 0.0) || !std::isfinite(cmp_margin)) {
    throw std::invalid_argument("cmp_margin: expected a finite distance >= 0, got " +
                                std::to_string(cmp_margin));
  }
  if (!vrp.allFinite()) throw std::invalid_argument("vrp: expected a finite point, got NaN/Inf");
  CopCmpSplit s;
  s.cop = support.nearest_point(vrp);
  // The CMP follows the VRP as far as the margin allows (2.9: in x-y the VRP is the CMP); the
  // offset cmp - cop is the centroidal moment of 2.15's angular part.
  s.cmp = cmp_margin > 0.0 ? support.expand(cmp_margin).nearest_point(vrp) : s.cop;
  s.cmp_outside_support = std::max(0.0, support.signed_distance(s.cmp));
  return s;
}

CopCmpSplit split_vrp(const Eigen::Vector2d& vrp, const FixedPolygon& support, double cmp_margin) {
  if (!(cmp_margin >= 0.0) || !std::isfinite(cmp_margin)) {
    throw std::invalid_argument("cmp_margin: expected a finite distance >= 0, got " +
                                std::to_string(cmp_margin));
  }
  if (!vrp.allFinite()) throw std::invalid_argument("vrp: expected a finite point, got NaN/Inf");
  CopCmpSplit s;
  s.cop = support.nearest_point(vrp);
  if (cmp_margin > 0.0) {
    FixedPolygon expanded;
    if (!support.expand(cmp_margin, expanded)) {
      throw std::invalid_argument("support: expected at most " +
                                  std::to_string(FixedPolygon::kCapacity) +
                                  " vertices after the CMP margin");
    }
    s.cmp = expanded.nearest_point(vrp);
  } else {
    s.cmp = s.cop;
  }
  s.cmp_outside_support = std::max(0.0, support.signed_distance(s.cmp));
  return s;
}

reachability::ConvexPolygon observed_support(const dynamics::RobotDescription& r,
                                             const dynamics::WalkingObservation& obs) {
  std::vector<reachability::FootContact> contacts;
  auto add = [&](dynamics::Side side, const dynamics::FootPose& pose) {
    reachability::FootContact c;
    c.pose.position = pose.position.head<2>();
    c.pose.yaw = pose.yaw;
    c.shape =
        side == dynamics::Side::left
            ? reachability::FootShape{r.sole_x_min, r.sole_x_max, r.sole_y_min, r.sole_y_max}
            : reachability::FootShape{r.sole_x_min, r.sole_x_max, -r.sole_y_max, -r.sole_y_min};
    contacts.push_back(c);
  };
  if (obs.left_contact) add(dynamics::Side::left, obs.left_foot);
  if (obs.right_contact) add(dynamics::Side::right, obs.right_foot);
  return reachability::support_polygon(contacts);
}

}  // namespace fmpc::mpc
