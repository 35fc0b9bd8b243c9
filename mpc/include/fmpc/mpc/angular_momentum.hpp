#pragma once
/// @file angular_momentum.hpp
/// The MPC's VRP realised with angular momentum (dissertation 2.6.3, Figure 2.23): the CoP stays
/// in the support polygon, and when the VRP the MPC asks for lies outside it the CMP (= VRP in
/// x-y, 2.9) may leave the CoP by up to a margin, the difference being a centroidal moment that
/// the momentum rate 2.15 carries.

#include <Eigen/Core>

#include "fmpc/dynamics/robot.hpp"
#include "fmpc/dynamics/walking_control.hpp"
#include "fmpc/mpc/support_hull.hpp"
#include "fmpc/reachability/polygon.hpp"

namespace fmpc::mpc {

/// Where the CoP and the CMP go for one requested VRP.
struct CopCmpSplit {
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();  ///< nearest point of the support to the VRP
  Eigen::Vector2d cmp = Eigen::Vector2d::Zero();  ///< nearest point of the expanded support
  double cmp_outside_support = 0.0;               ///< distance of the CMP outside the support [m]
};

/// Splits the requested VRP into a CoP inside `support` and a CMP inside `support` expanded by
/// `cmp_margin` (>= 0): both equal the VRP when it is inside the support; with a margin of 0 the
/// CMP equals the CoP (no angular momentum). Throws std::invalid_argument for a negative or
/// non-finite margin or a non-finite VRP.
CopCmpSplit split_vrp(const Eigen::Vector2d& vrp, const reachability::ConvexPolygon& support,
                      double cmp_margin);

/// The same split on a fixed-capacity support polygon (the adapter's every tick): no
/// allocation, and the same CoP and CMP as the ConvexPolygon overload for the same polygon.
/// Throws std::invalid_argument as above, or when the expanded polygon exceeds its capacity.
CopCmpSplit split_vrp(const Eigen::Vector2d& vrp, const FixedPolygon& support, double cmp_margin);

/// The support polygon of the feet in contact in an observation (both soles or the stance sole).
reachability::ConvexPolygon observed_support(const dynamics::RobotDescription& robot,
                                             const dynamics::WalkingObservation& observation);

}  // namespace fmpc::mpc
