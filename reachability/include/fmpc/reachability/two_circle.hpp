#pragma once
/// @file two_circle.hpp
/// The two-circle reach set of dissertation 2.26-2.27 (after Deits and Tedrake): the lens where
/// two equal discs overlap, sized so that it touches exactly the reach limits x_min, x_max,
/// y_min, y_max of a step measured in the frame of the previous (stance) foot.

#include <array>

#include <Eigen/Dense>

#include "fmpc/reachability/polygon.hpp"

namespace fmpc::reachability {

/// Reach limits of the next step relative to, and in the frame of, the stance foot.
struct ReachLimits {
  double x_min = 0.0;  ///< backward limit (negative for a step back)
  double x_max = 0.0;  ///< forward limit
  double y_min = 0.0;  ///< smallest lateral offset (the step width limit for a left step)
  double y_max = 0.0;  ///< largest lateral offset
  /// Throws std::invalid_argument unless every field is finite and min < max.
  void validate() const;
  /// The same limits for the other side: y ↦ −y.
  ReachLimits mirrored() const { return {x_min, x_max, -y_max, -y_min}; }
};

/// The lens {p : ‖p − centres[i]‖ ≤ radius, i = 0, 1}, in the stance-foot frame.
struct TwoCircleReach {
  ReachLimits limits;
  double radius = 0.0;
  /// centres[0] = [x̃, y_min + r] carries the y_min side of the lens, centres[1] = [x̃, y_max − r]
  /// the y_max side.
  std::array<Eigen::Vector2d, 2> centres;

  /// Point (stance-foot frame) inside both discs, up to tol.
  bool contains(const Eigen::Vector2d& p, double tol = 0.0) const;
  /// Signed distance to the lens boundary is hard to state in closed form; this is
  /// max_i (‖p − c_i‖ − r), which is ≤ 0 exactly inside the lens.
  double disc_violation(const Eigen::Vector2d& p) const;
  /// The lens for the other side (y ↦ −y).
  TwoCircleReach mirrored() const;
};

/// Builds the lens of dissertation 2.26 and 2.27 as corrected in ERRATA.md:
/// x̃ = (x_min + x_max)/2, ỹ = (y_min + y_max)/2, a = ỹ − y_min, b = x_max − x̃,
/// r = (a² + b²)/(2a), centres [x̃, y_min + r] and [x̃, y_max − r]. The two circles then meet at
/// (x_min, ỹ) and (x_max, ỹ) and their extreme points in y are y_min and y_max. Only when b ≥ a
/// (x_max − x_min ≥ y_max − y_min) is that the whole story; for b < a the lens would stick out
/// beyond x_min and x_max, so it is refused with std::invalid_argument.
TwoCircleReach two_circle_reach(const ReachLimits& limits);

/// The reach rectangle [x_min, x_max] x [y_min, y_max] of chapter 3 (3.46).
ConvexPolygon reach_rectangle(const ReachLimits& limits);

}  // namespace fmpc::reachability
