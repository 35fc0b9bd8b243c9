#include "fmpc/sim/contact_terrain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fmpc::sim {

void ContactTerrain::add(const HalfSpace& plane) {
  const double norm = plane.normal.norm();
  if (!(norm > 0.0) || !std::isfinite(norm) || !plane.point.allFinite())
    throw std::invalid_argument("plane: expected a finite point and a non-zero normal, got |n| = " +
                                std::to_string(norm));
  planes_.push_back({plane.point, plane.normal / norm});
}

void ContactTerrain::add(const Box& box) {
  if (!(box.half_extents.minCoeff() > 0.0) || !box.half_extents.allFinite() ||
      !box.center.allFinite() || !std::isfinite(box.yaw))
    throw std::invalid_argument("box.half_extents: expected finite values > 0, got min " +
                                std::to_string(box.half_extents.minCoeff()));
  boxes_.push_back(box);
  frames_.push_back({box.center, box.half_extents, std::cos(box.yaw), std::sin(box.yaw)});
}

bool ContactTerrain::query(const Eigen::Vector3d& p, TerrainContact& out) const {
  bool inside = false;
  double best = 0.0;
  for (const HalfSpace& h : planes_) {
    const double depth = -h.normal.dot(p - h.point);
    if (depth > best) {
      best = depth;
      out.depth = depth;
      out.normal = h.normal;
      inside = true;
    }
  }
  for (const BoxFrame& b : frames_) {
    const Eigen::Vector3d d = p - b.center;
    // Box coordinates: rotate by −yaw.
    const Eigen::Vector3d local(b.c * d.x() + b.s * d.y(), -b.s * d.x() + b.c * d.y(), d.z());
    int axis = -1;
    double depth = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      const double di = b.half[i] - std::abs(local[i]);
      if (di <= 0.0) {
        axis = -1;
        break;
      }
      if (di < depth) {
        depth = di;
        axis = i;
      }
    }
    if (axis < 0 || depth <= best) continue;
    Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
    n_local[axis] = local[axis] >= 0.0 ? 1.0 : -1.0;
    best = depth;
    out.depth = depth;
    out.normal = Eigen::Vector3d(b.c * n_local.x() - b.s * n_local.y(),
                                 b.s * n_local.x() + b.c * n_local.y(), n_local.z());
    inside = true;
  }
  return inside;
}

ContactTerrain ContactTerrain::flat(double height) {
  ContactTerrain t;
  t.add(HalfSpace{Eigen::Vector3d(0.0, 0.0, height), Eigen::Vector3d::UnitZ()});
  return t;
}

ContactTerrain ContactTerrain::from_regions(const reachability::Terrain& terrain, double depth) {
  if (!(depth > 0.0))
    throw std::invalid_argument("depth: expected > 0, got " + std::to_string(depth));
  const auto& regions = terrain.regions();
  if (regions.empty()) throw std::invalid_argument("terrain: expected regions, got none");
  double ground = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const auto& r = regions[i];
    if (r.gx != 0.0 || r.gy != 0.0)
      throw std::invalid_argument("terrain.regions[" + std::to_string(i) +
                                  "]: expected a flat region, got a slope");
    ground = std::min(ground, r.z0);
  }
  ContactTerrain t = flat(ground);
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const auto& r = regions[i];
    if (r.z0 <= ground) continue;
    const auto& v = r.footprint.vertices();
    Eigen::Vector2d lo = v.front(), hi = v.front();
    for (const auto& p : v) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    bool rectangle = v.size() == 4;
    for (const auto& p : v)
      rectangle =
          rectangle && (p.x() == lo.x() || p.x() == hi.x()) && (p.y() == lo.y() || p.y() == hi.y());
    if (!rectangle)
      throw std::invalid_argument("terrain.regions[" + std::to_string(i) +
                                  "]: expected an axis-aligned rectangle, got " +
                                  std::to_string(v.size()) + " vertices");
    const double bottom = ground - depth;
    Box b;
    b.center =
        Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), 0.5 * (r.z0 + bottom));
    b.half_extents =
        Eigen::Vector3d(0.5 * (hi.x() - lo.x()), 0.5 * (hi.y() - lo.y()), 0.5 * (r.z0 - bottom));
    t.add(b);
  }
  return t;
}

ContactTerrain ContactTerrain::stairs(const reachability::StairsSpec& spec) {
  return from_regions(reachability::stairs(spec));
}

ContactTerrain ContactTerrain::cinder_blocks(const reachability::CinderBlockSpec& spec) {
  return from_regions(reachability::cinder_blocks(spec));
}

}  // namespace fmpc::sim
