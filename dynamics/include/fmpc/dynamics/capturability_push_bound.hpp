#pragma once
// Largest push that leaves the LIPM N-step capturable (the per-row capturability bound of the push
// sweeps): an LP in the push force, the phase-mean CoPs and the footholds, solved by the project's
// interior point (miqp::Ipm). Derivation: docs/capturability_push_bound.md.
//
// Frames: every box and offset is in one common, axis-aligned frame (the stance foot's, when
// all feet share one yaw). Time 0 is the start of the push.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "fmpc/miqp/status.hpp"

namespace fmpc::dynamics {

/// Axis-aligned rectangle {p : lo <= p <= hi}.
struct Box2 {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero();
  Eigen::Vector2d hi = Eigen::Vector2d::Zero();
  /// Every side moved outward by d (a rectangle stays a rectangle: mitred corners).
  Box2 grown(double d) const;
  bool contains(const Eigen::Vector2d& p, double tol = 0.0) const;
};

/// One step of the chain. Step 0 is the pushed step: its swing is in progress at the push; its
/// `transfer_time` and `swing_time` are unused (its touchdown is the problem's touchdown window).
/// Step j >= 1: double support `transfer_time` on the previous two feet after step j-1 lands,
/// then single support `swing_time` on the foot step j-1 landed, then step j lands.
struct PushBoundStep {
  double transfer_time = 0.0;
  double swing_time = 0.0;
  /// Where the landing ankle may go relative to the ankle it steps from (the reach box).
  Box2 reach;
  /// Step adjustment off: the landing ankle's offset is fixed (must lie in `reach`).
  std::optional<Eigen::Vector2d> fixed_offset;
  /// CoP/CMP region of the landing foot about its own ankle.
  Box2 cop;
};

/// The capture problem of one push.
struct PushBoundProblem {
  double omega = 3.2;                                    ///< LIPM natural frequency sqrt(g / z)
  double mass = 1.0;                                     ///< [kg]
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  ///< push direction (normalized inside)
  double duration = 0.1;                                 ///< push duration D [s]
  Eigen::Vector2d icp = Eigen::Vector2d::Zero();  ///< ICP at the push start, about the stance ankle
  Box2 stance_cop;                                ///< CoP/CMP region of the stance foot
  /// Touchdown of the pushed step, in seconds after the push start: any time in
  /// [touchdown_min, touchdown_max] on a grid of `touchdown_grid` (from touchdown_max down;
  /// touchdown_min itself is included). Equal ends: a fixed touchdown.
  double touchdown_min = 0.0;
  double touchdown_max = 0.0;
  double touchdown_grid = 1e-3;
  std::vector<PushBoundStep> steps;  ///< steps[0] is the pushed step

  /// Throws std::invalid_argument ("FIELD: expected ..., got ...").
  void validate() const;
};

/// The bound for one number of steps.
struct PushBound {
  bool capturable = false;  ///< some touchdown admits a capture (else force is 0)
  double force = 0.0;       ///< largest push force [N]
  double touchdown = 0.0;   ///< touchdown time (after the push start) attaining it
  int lp_solves = 0;
  /// Worst solver status over the grid (solved unless something went wrong; infeasible LPs of
  /// single touchdown times are expected and not counted here).
  miqp::Status worst_status = miqp::Status::solved;
};

/// Largest force F (of the problem's duration and direction, at the CoM) such that the state is
/// still captured after `n_steps` steps (0 <= n_steps <= steps.size()): the ICP lies in the
/// CoP/CMP hull of the last two feet at the last touchdown (for n_steps = 0: in the stance
/// region at the end of the push). LIPM, xi' = omega (xi - p) + F / (m omega).
PushBound max_capturable_push(const PushBoundProblem& problem, int n_steps);

/// The same for one fixed touchdown time (no grid). nullopt when no force (not even 0) is
/// capturable; `status` receives the LP's status.
std::optional<double> max_capturable_push_at(const PushBoundProblem& problem, int n_steps,
                                             double touchdown, miqp::Status* status = nullptr);

}  // namespace fmpc::dynamics
