#pragma once
// CoM height plan over terrain: the CoM stays a constant height above the support and moves
// between support heights along minimum-jerk (quintic) transitions, which is what the stair and
// cinder-block scenarios need (dissertation 2.3.1).

#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"

namespace fmpc::dynamics {

/// Height, vertical velocity and acceleration at one instant.
struct HeightSample {
  double z = 0.0;
  double zd = 0.0;
  double zdd = 0.0;
};

/// Minimum-jerk blend s(u) = 10u^3 - 15u^4 + 6u^5 on [0, 1] with its first two derivatives in u.
HeightSample minimum_jerk(double u);

/// A height that is `heights[i]` at `times[i]`, moves along a minimum-jerk ramp between
/// consecutive knots (rest to rest), and holds outside [times.front(), times.back()].
class MinimumJerkProfile {
 public:
  MinimumJerkProfile(std::vector<double> times, std::vector<double> heights);
  /// Height and derivatives at t.
  HeightSample operator()(double t) const;
  const std::vector<double>& times() const { return times_; }
  const std::vector<double>& heights() const { return heights_; }

 private:
  std::vector<double> times_;
  std::vector<double> heights_;
};

/// CoM and eCMP (support) heights. The eCMP follows the support: the stance foot during a swing,
/// a ramp between the feet during each transfer. The CoM rises or falls by the same amount but
/// spread over the transfer and the following swing, so that stair-sized height changes need
/// accelerations well below g; at rest it is `com_height` above the support.
class ComHeightPlan {
 public:
  ComHeightPlan(MinimumJerkProfile support, MinimumJerkProfile com);

  /// The plan-based profile described above (start and end at the mean height of the two feet).
  static ComHeightPlan from_plan(const FootstepPlan& plan, double com_height);

  /// Support (eCMP) height and its derivatives at t.
  HeightSample support(double t) const { return support_(t); }
  /// CoM height and its derivatives at t.
  HeightSample com(double t) const { return com_(t); }
  /// Times where a third derivative jumps (ramp ends), useful as integrator breakpoints.
  std::vector<double> knot_times() const;

 private:
  MinimumJerkProfile support_;
  MinimumJerkProfile com_;
};

}  // namespace fmpc::dynamics
