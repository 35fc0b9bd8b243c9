#include "fmpc/reachability/support.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::reachability {
namespace {

using miqp::refuse;

}  // namespace

void FootShape::validate() const {
  for (double v : {x_min, x_max, y_min, y_max})
    if (!std::isfinite(v)) refuse("foot shape", "finite extents", std::to_string(v));
  if (!(x_min < x_max))
    refuse("foot x_min, x_max", "x_min < x_max",
           std::to_string(x_min) + ", " + std::to_string(x_max));
  if (!(y_min < y_max))
    refuse("foot y_min, y_max", "y_min < y_max",
           std::to_string(y_min) + ", " + std::to_string(y_max));
}

FootShape FootShape::centred(double length, double width) {
  if (!(length > 0.0)) refuse("length", "a positive length", std::to_string(length));
  if (!(width > 0.0)) refuse("width", "a positive width", std::to_string(width));
  return {-0.5 * length, 0.5 * length, -0.5 * width, 0.5 * width};
}

std::vector<Eigen::Vector2d> FootShape::corners() const {
  return {{x_min, y_min}, {x_max, y_min}, {x_max, y_max}, {x_min, y_max}};
}

Eigen::Vector2d Pose2::to_world(const Eigen::Vector2d& local) const {
  return position + rotation(yaw) * local;
}

std::vector<Eigen::Vector2d> FootContact::points() const {
  shape.validate();
  if (!pose.position.allFinite() || !std::isfinite(pose.yaw))
    refuse("contact pose", "finite position and yaw", "NaN or infinity");
  std::vector<Eigen::Vector2d> local;
  switch (mode) {
    case ContactMode::flat:
      local = shape.corners();
      break;
    case ContactMode::toe_line:
      local = {{shape.x_max, shape.y_min}, {shape.x_max, shape.y_max}};
      break;
    case ContactMode::toe_point:
      local = {shape.toe_point()};
      break;
  }
  std::vector<Eigen::Vector2d> world;
  world.reserve(local.size());
  for (const Eigen::Vector2d& p : local) world.push_back(pose.to_world(p));
  return world;
}

ConvexPolygon support_polygon(const std::vector<FootContact>& contacts) {
  if (contacts.empty()) refuse("contacts", "at least one foot contact", "none");
  std::vector<Eigen::Vector2d> pts;
  for (const FootContact& c : contacts) {
    const std::vector<Eigen::Vector2d> p = c.points();
    pts.insert(pts.end(), p.begin(), p.end());
  }
  return ConvexPolygon::from_points(pts);
}

}  // namespace fmpc::reachability
