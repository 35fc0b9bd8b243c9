#pragma once
/// @file contact_terrain.hpp
/// Solid terrain for the compliant contact model: half-spaces (planes) and oriented boxes.
/// A point query returns the deepest penetration over all solids and the outward normal of
/// the face it is closest to. Flat ground, stairs and cinder blocks are built from the same
/// specifications as the footstep planner's terrain (`reachability/terrain.hpp`).

#include <vector>

#include <Eigen/Core>

#include "fmpc/reachability/terrain.hpp"

namespace fmpc::sim {

/// The penetration of a point into the terrain.
struct TerrainContact {
  double depth = 0.0;                                 ///< > 0 inside a solid
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, out of the solid
};

/// The solid below the plane through `point` with outward unit normal `normal`.
struct HalfSpace {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

/// A box with centre `center`, half extents `half_extents`, turned by `yaw` about +z.
struct Box {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Ones();
  double yaw = 0.0;
};

class ContactTerrain {
 public:
  ContactTerrain() = default;
  /// Adds a half-space; the normal is normalized (throws on a zero or non-finite normal).
  void add(const HalfSpace& plane);
  /// Adds a box (throws unless every half extent is > 0).
  void add(const Box& box);
  const std::vector<HalfSpace>& planes() const { return planes_; }
  const std::vector<Box>& boxes() const { return boxes_; }

  /// True when p is inside a solid; `out` then holds the deepest penetration.
  bool query(const Eigen::Vector3d& p, TerrainContact& out) const;

  /// Flat ground: the half-space z <= height.
  static ContactTerrain flat(double height = 0.0);
  /// Ground at z = 0 plus one box per raised tier of a flight of stairs (0.19685 m rise by
  /// default), matching `reachability::stairs(spec)`.
  static ContactTerrain stairs(const reachability::StairsSpec& spec);
  /// Ground at z = 0 plus one box per raised cinder-block tier, matching
  /// `reachability::cinder_blocks(spec)`.
  static ContactTerrain cinder_blocks(const reachability::CinderBlockSpec& spec);
  /// Ground at the lowest tier's height plus one box (`depth` deep) per higher flat
  /// axis-aligned rectangular region. Throws on tilted or non-rectangular regions.
  static ContactTerrain from_regions(const reachability::Terrain& terrain, double depth = 1.0);

 private:
  struct BoxFrame {
    Eigen::Vector3d center;
    Eigen::Vector3d half;
    double c, s;  // cos and sin of the yaw
  };
  std::vector<HalfSpace> planes_;
  std::vector<Box> boxes_;
  std::vector<BoxFrame> frames_;
};

}  // namespace fmpc::sim
