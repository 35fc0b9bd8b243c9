#include "fmpc/wbc/toe_off.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fmpc/reachability/polygon.hpp"

namespace fmpc::wbc {

namespace {
Eigen::Vector2d to_world(const dynamics::FootPose& pose, const Eigen::Vector2d& p) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  return pose.position.head<2>() + Eigen::Vector2d(c * p.x() - s * p.y(), s * p.x() + c * p.y());
}

// Distance from p to the segment [a, b].
double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}
}  // namespace

std::vector<Eigen::Vector2d> support_points(const dynamics::FootPose& pose,
                                            const FootGeometry& foot, ContactMode mode) {
  std::array<Eigen::Vector2d, kPointsPerFoot> offsets;
  std::array<bool, kPointsPerFoot> active;
  foot.points(mode, offsets, active);
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < kPointsPerFoot; ++i) {
    if (active[static_cast<std::size_t>(i)]) {
      out.push_back(to_world(pose, offsets[static_cast<std::size_t>(i)]));
    }
  }
  return out;
}

ToeOffCheck toe_off_check(const ToeOffInput& in, const FootGeometry& trailing_foot,
                          const FootGeometry& leading_foot, const ToeOffSettings& settings) {
  ToeOffCheck c;
  std::vector<Eigen::Vector2d> pts = support_points(in.leading, leading_foot, ContactMode::flat);
  const std::vector<Eigen::Vector2d> toe =
      support_points(in.trailing, trailing_foot, ContactMode::toe_off);
  pts.insert(pts.end(), toe.begin(), toe.end());
  const reachability::ConvexPolygon polygon = reachability::ConvexPolygon::from_points(pts);
  // 1: 1-step (swing) / 0-step (transfer) capturable after the support shrinks to the toe.
  c.icp_in_polygon = polygon.contains(in.desired_icp) && polygon.contains(in.icp);
  // 2: the ICP close to the leading foothold, where CMP errors push it toward that foot
  // (Figure 5.7).
  const Eigen::Vector2d foothold = in.leading.position.head<2>();
  c.icp_near_foothold = (in.desired_icp - foothold).norm() <= settings.icp_foothold_distance &&
                        (in.icp - foothold).norm() <= settings.icp_foothold_distance;
  // 3: the trailing CoP already near the toe line, so the constraint change is small.
  c.cop_near_toe = segment_distance(in.trailing_cop, toe[0], toe[1]) <= settings.cop_toe_distance;
  // 4: the desired CMP near the new support polygon (little angular momentum needed).
  c.cmp_near_polygon = polygon.signed_distance(in.desired_cmp) <= settings.cmp_polygon_distance;
  // 5: the trailing knee straight enough.
  c.knee_straight = in.trailing_knee <= settings.knee_max;
  return c;
}

}  // namespace fmpc::wbc
