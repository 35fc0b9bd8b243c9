#pragma once
// Reduced-order robot descriptions: what the MPC, the ICP planner and the feedback QPs need to
// know about a biped (mass, CoM height, sole, reach, leg geometry, CMP margins).

#include <string>

namespace fmpc::dynamics {

/// Standard gravity used throughout the toolkit [m/s^2].
inline constexpr double kGravity = 9.81;

/// A biped reduced to what the walking models use. Sole extents are in the foot frame about the
/// ankle (x forward, y toward the foot's left); reach limits are for the swing foot's ankle in the
/// stance foot's frame with the lateral limits given as the distance toward the swing side.
struct RobotDescription {
  std::string name;
  double mass = 0.0;        ///< [kg]
  double com_height = 0.0;  ///< nominal CoM height above the sole [m]
  double foot_length = 0.0;
  double foot_width = 0.0;
  double sole_x_min = 0.0;  ///< heel edge relative to the ankle (negative) [m]
  double sole_x_max = 0.0;  ///< toe edge relative to the ankle [m]
  double sole_y_min = 0.0;
  double sole_y_max = 0.0;
  double reach_x_min = 0.0;  ///< most backward step [m] (negative)
  double reach_x_max = 0.0;  ///< most forward step [m]
  double reach_y_min = 0.0;  ///< narrowest step width [m]
  double reach_y_max = 0.0;  ///< widest step width [m]
  // Leg geometry; zero when the description does not model it (has_leg_geometry() is false).
  double thigh_length = 0.0;
  double shank_length = 0.0;
  double ankle_height = 0.0;
  double hip_half_width = 0.0;
  double cmp_margin = 0.0;                 ///< CMP allowed outside the support polygon [m]
  double cmp_margin_plan_inversion = 0.0;  ///< same, for the plan-inversion ICP variant [m]

  /// Throws std::invalid_argument ("expected ..., got ...") naming the first bad field.
  void validate() const;
  /// True when thigh, shank and ankle height are all given (positive).
  bool has_leg_geometry() const;
  /// x of the sole centre relative to the ankle.
  double sole_center_x() const { return 0.5 * (sole_x_min + sole_x_max); }
  /// y of the sole centre relative to the ankle.
  double sole_center_y() const { return 0.5 * (sole_y_min + sole_y_max); }
};

/// ESCHER-like robot of chapter 2: 77.5 kg, CoM 0.925 m, 0.22 x 0.12 m foot centred on the ankle,
/// reach x in [-0.25, 0.65], y in [0.15, 0.45], CMP at most 0.10 m outside the support polygon.
RobotDescription escher_like();

/// Atlas-like robot of chapters 3-5: 156 kg, CoM 0.95 m, 0.26 x 0.13 m foot (sole x from -0.088
/// to 0.173 about the ankle), thigh 0.374, shank 0.422, ankle 0.0765, hip half-width 0.089, reach
/// width [0.15, 0.55], forward 0.7, backward 0.3, CMP margin 0.06 (0.15 for plan inversion).
RobotDescription atlas_like();

}  // namespace fmpc::dynamics
