#pragma once
/// @file terrain.hpp
/// Terrain as a set of convex planar regions (the footholds of dissertation 2.6 and 3.4.5): each
/// region is a convex footprint in the ground plane and a plane z = z0 + gx x + gy y over it.
/// Flat ground, cinder blocks (Figures 2.15-2.16) and stairs (Figure 5.12) are built here.

#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "fmpc/reachability/polygon.hpp"

namespace fmpc::reachability {

struct PlanarRegion {
  ConvexPolygon footprint;  ///< projection on the ground plane
  double z0 = 0.0;          ///< height at the origin of the plane z = z0 + gx x + gy y
  double gx = 0.0;          ///< slope along x
  double gy = 0.0;          ///< slope along y

  static PlanarRegion flat(const ConvexPolygon& footprint, double height);
  /// The plane through `point` with upward normal `normal` (normal.z() > 0).
  static PlanarRegion tilted(const ConvexPolygon& footprint, const Eigen::Vector3d& point,
                             const Eigen::Vector3d& normal);
  double height_at(const Eigen::Vector2d& p) const { return z0 + gx * p.x() + gy * p.y(); }
  /// Unit upward normal.
  Eigen::Vector3d normal() const;
};

class Terrain {
 public:
  Terrain() = default;
  explicit Terrain(std::vector<PlanarRegion> regions);
  void add(const PlanarRegion& region);
  const std::vector<PlanarRegion>& regions() const { return regions_; }

  /// Index of the highest region whose footprint contains p (within tol), if any.
  std::optional<int> region_at(const Eigen::Vector2d& p, double tol = 1e-9) const;
  /// Height of the surface under p: the highest region containing p, or none off the terrain.
  std::optional<double> height_at(const Eigen::Vector2d& p, double tol = 1e-9) const;

 private:
  std::vector<PlanarRegion> regions_;
};

/// Flat ground over [x_min, x_max] x [y_min, y_max] at height z.
Terrain flat_ground(double x_min, double x_max, double y_min, double y_max, double z = 0.0);

/// A straight flight of stairs along +x. Ground (z = 0) from x = x_start − approach to x_start,
/// then steps_up treads rising by `rise`, a landing, steps_down treads descending by `rise`, and
/// ground again for `approach`. The default rise is the 0.19685 m (7.75 in) of Figure 5.12.
struct StairsSpec {
  double x_start = 0.5;
  double approach = 1.0;
  double tread = 0.28;
  double rise = 0.19685;
  int steps_up = 4;
  double landing = 0.6;
  int steps_down = 4;
  double y_min = -0.75;
  double y_max = 0.75;
};
Terrain stairs(const StairsSpec& spec);

/// A row of flat cinder-block tiers along +x, each `block_length` long. `height_changes` are the
/// successive changes of height from the ground; the default is the course of Figures 2.15-2.16:
/// two 0.075 m steps up, one 0.15 m up, two 0.075 m down and one 0.15 m down (back to the ground).
struct CinderBlockSpec {
  double x_start = 0.5;
  double approach = 1.0;
  double block_length = 0.4;
  std::vector<double> height_changes = {0.075, 0.075, 0.15, -0.075, -0.075, -0.15};
  double y_min = -0.5;
  double y_max = 0.5;
};
Terrain cinder_blocks(const CinderBlockSpec& spec);

}  // namespace fmpc::reachability
