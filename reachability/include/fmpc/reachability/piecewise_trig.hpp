#pragma once
/// @file piecewise_trig.hpp
/// Piecewise-linear sin and cos of a step yaw on L equal segments of a yaw range (dissertation
/// 2.32-2.34): on segment l, [φ_l, φ_{l+1}], s = g_l θ + h_l and c = g'_l θ + h'_l are the chords
/// of sin and cos through the breakpoints. Exact approximation errors and the tightest big-M of
/// every row of the disjunctive (big-M) formulation are computed in closed form.

#include <string_view>
#include <vector>

namespace fmpc::reachability {

/// Which binaries select the segment (ERRATA decision: separate S and C as printed).
enum class SinCosBinaries {
  separate,  ///< S_l for sin and C_l for cos, each with Σ = 1 (2.32, 2.34): 2L binaries
  shared,    ///< one z_l for both: L binaries, same feasible (θ, c, s) set
};

constexpr std::string_view to_string(SinCosBinaries b) {
  switch (b) {
    case SinCosBinaries::separate:
      return "separate";
    case SinCosBinaries::shared:
      return "shared";
  }
  return "unknown";
}

/// The tightest valid big-M of each row of segment l's implication. The rows, for the
/// segment's binary z, are (θ, s, c are the yaw and its sin/cos variables)
///   φ_l − θ           ≤ theta_lower (1 − z)
///   θ − φ_{l+1}       ≤ theta_upper (1 − z)
///   s − (g θ + h)     ≤ sin_above (1 − z),    (g θ + h) − s   ≤ sin_below (1 − z)
///   c − (g' θ + h')   ≤ cos_above (1 − z),    (g' θ + h') − c ≤ cos_below (1 − z)
/// and each M is the largest value its left-hand side takes at a point the exact disjunction
/// admits with z = 0 (another segment selected): smaller cuts off a feasible point, larger is
/// valid but looser. theta_lower of the first and theta_upper of the last segment are negative
/// (−segment width): with z = 0 the yaw is in another segment, so the row even says more.
struct SegmentBigM {
  double theta_lower = 0.0;
  double theta_upper = 0.0;
  double sin_above = 0.0;
  double sin_below = 0.0;
  double cos_above = 0.0;
  double cos_below = 0.0;
  double max() const;
};

/// The chords of sin and cos on L equal segments of [theta_min, theta_max].
class PiecewiseSinCos {
 public:
  /// Throws std::invalid_argument unless theta_min < theta_max (finite) and segments ≥ 1.
  PiecewiseSinCos(double theta_min, double theta_max, int segments);
  /// The ERRATA default: L = 5 segments over nominal_yaw ± half_width (0.6 rad).
  static PiecewiseSinCos around(double nominal_yaw, double half_width = 0.6, int segments = 5);

  int segments() const { return static_cast<int>(sin_slope_.size()); }
  double theta_min() const { return breakpoints_.front(); }
  double theta_max() const { return breakpoints_.back(); }
  /// φ_0 < φ_1 < ... < φ_L.
  const std::vector<double>& breakpoints() const { return breakpoints_; }
  double sin_slope(int l) const { return sin_slope_.at(l); }
  double sin_intercept(int l) const { return sin_intercept_.at(l); }
  double cos_slope(int l) const { return cos_slope_.at(l); }
  double cos_intercept(int l) const { return cos_intercept_.at(l); }

  /// Segment containing θ (the lower one at a breakpoint); throws outside the range.
  int segment_of(double theta) const;
  /// The piecewise-linear values (continuous in θ): chords of the segment containing θ.
  double sin(double theta) const;
  double cos(double theta) const;

  /// max over segment l of |sin θ − (g_l θ + h_l)|, at the interior point where cos θ = g_l.
  double sin_error(int l) const { return sin_error_.at(l); }
  double cos_error(int l) const { return cos_error_.at(l); }
  /// Largest errors over the whole range.
  double max_sin_error() const;
  double max_cos_error() const;
  /// Bound on ‖(c, s) − (cos θ, sin θ)‖ over the range: sqrt(max_sin² + max_cos²). A constant
  /// vector p rotated by [c −s; s c] moves at most this times ‖p‖ from its exact rotation.
  double rotation_error_bound() const;

  /// Tightest big-M of every row of segment l (see SegmentBigM).
  const SegmentBigM& big_m(int l) const { return big_m_.at(l); }
  /// The single M of 2.33: the largest of all rows, valid for every row.
  double max_big_m() const;

 private:
  std::vector<double> breakpoints_;
  std::vector<double> sin_slope_, sin_intercept_, cos_slope_, cos_intercept_;
  std::vector<double> sin_error_, cos_error_;
  std::vector<SegmentBigM> big_m_;
};

}  // namespace fmpc::reachability
