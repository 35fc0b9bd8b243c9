#pragma once
/// @file step_timing.hpp
/// Step-timing optimization for a maximum knee bend (dissertation chapter 4, eqs. 4.8-4.24).
///
/// At the touchdown of a step both feet are on the ground and the CoM is farthest from them. The
/// hips must lie inside the sphere of the longest allowed leg (least knee bend) and outside the
/// sphere of the shortest allowed leg (most knee bend) about each ankle (4.8). With the CoM-to-hip
/// offset held constant the spheres move to the CoM (centres s_l, s_r), and with the CoM height
/// free and both ankles at one height the x-y region is a band between two lines perpendicular to
/// s_l → s_r (4.9): a height h exists with l_min² ≤ d_j² + h² ≤ l_max² for both legs j exactly
/// when d_lead² − d_trail² and its opposite are ≤ l_max² − l_min², and d_l² − d_r² is linear
/// along the axis. With the ankles at different heights (stairs) the edges bend into the arcs of
/// 4.10, computed here from the circles about each ankle at its own height. The required
/// adjustment Δx∥ is the distance along the axis to the region (4.11, 4.12). The durations (4.14)
/// of the step's transfer, swing and the following transfer are then moved by a QP on the
/// finite-difference gradient of the touchdown CoM (4.16-4.23) inside a feedback loop on the
/// adjustment target (4.24); the same nonlinear problem is also solved directly by NLopt for
/// comparison. See docs/step_timing.md.

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/dynamics/robot.hpp"

namespace fmpc::wbc {

/// Leg geometry used by the feasibility region (data/robots/atlas.yaml `leg`).
struct LegGeometry {
  double thigh = 0.374;           ///< hip to knee [m]
  double shank = 0.422;           ///< knee to ankle [m]
  double ankle_height = 0.0765;   ///< ankle above the sole [m]
  double hip_half_width = 0.089;  ///< lateral offset of each hip from the CoM [m]
  /// Throws std::invalid_argument ("LegGeometry: expected ..., got ...").
  void validate() const;
  /// From a robot description; throws std::invalid_argument when it has no leg geometry.
  static LegGeometry from_robot(const dynamics::RobotDescription& robot);
};

/// Hip-to-ankle distance with the knee bent by `knee_bend` [rad] from straight (law of cosines
/// with the knee's interior angle π − θ): l² = a² + b² + 2ab cos θ.
double leg_length(const LegGeometry& leg, double knee_bend);
/// Inverse of leg_length on [|a − b|, a + b] (clamped).
double knee_bend_from_length(const LegGeometry& leg, double length);

/// Allowed knee bend at touchdown [rad]: min_bend gives l_max, max_bend gives l_min.
struct KneeBounds {
  double max_bend = 0.4;
  double min_bend = 0.0;
  /// Throws std::invalid_argument unless 0 <= min_bend < max_bend < π.
  void validate() const;
};

/// A closed interval [lower, upper] of the coordinate along a region's axis.
struct AxisInterval {
  double lower = 0.0;
  double upper = 0.0;
};

/// The x-y CoM feasibility region at one touchdown (4.8-4.10). With both ankles at one height it
/// is the band of 4.9 cut by the circles of radius l_max; with the ankles at different heights
/// (stairs) the straight edges become the curves where the hip meets the inner sphere of one leg
/// and the outer sphere of the other (docs/step_timing.md, "Feet at different heights").
struct FeasibilityRegion {
  Eigen::Vector2d trail_center = Eigen::Vector2d::Zero();  ///< sphere centre of the trailing foot
  Eigen::Vector2d lead_center = Eigen::Vector2d::Zero();   ///< ... of the leading (landing) foot
  double trail_height = 0.0;                          ///< ankle height of the trailing foot [m]
  double lead_height = 0.0;                           ///< ankle height of the leading foot [m]
  Eigen::Vector2d axis = Eigen::Vector2d::UnitX();    ///< unit vector trail → lead
  Eigen::Vector2d normal = Eigen::Vector2d::UnitY();  ///< axis turned by +90°
  double distance = 0.0;                              ///< D = |lead − trail| (horizontal)
  double min_length = 0.0;                            ///< l_min (max_bend)
  double max_length = 0.0;                            ///< l_max (min_bend)
  /// F_min, F_max at ±(l_max² − l_min²)/(2D) about the midpoint: the band of 4.9, exact only for
  /// ankles at one height (on uneven ground use `intervals`).
  double half_width = 0.0;

  Eigen::Vector2d midpoint() const { return 0.5 * (trail_center + lead_center); }
  /// Coordinate of `com` along the axis, from the midpoint.
  double along(const Eigen::Vector2d& com) const { return axis.dot(com - midpoint()); }
  /// Coordinate of `com` along the normal, from the midpoint.
  double across(const Eigen::Vector2d& com) const { return normal.dot(com - midpoint()); }
  /// Highest hip height (world z) with both legs at most l_max long and the hips above both
  /// ankles, for the CoM at `com`; NaN when no such height exists (a foot out of reach).
  double best_hip_height(const Eigen::Vector2d& com) const;
  /// Feasible parts of the line at `across` = v, as intervals of `along`, in increasing order
  /// (closed-form edges: intersections of the circles of radius l_min and l_max about each
  /// ankle, at its own height, with the vertical plane through the line). Empty when none.
  std::vector<AxisInterval> intervals(double across) const;
  /// The edge on the line at `across` that a CoM at `along` moving forward (`lower` = true: the
  /// nearest lower end of an interval) or back (the nearest upper end) meets; NaN when the line
  /// misses the region.
  double edge(double across, double along, bool lower) const;
  /// Δx∥ of 4.12, signed along `axis`: zero inside the region, else the move along the axis to
  /// the nearest edge on the line through `com` (on the axis itself when that line misses the
  /// region).
  double required_adjustment(const Eigen::Vector2d& com) const;
  /// Some hip height keeps both legs between l_min and l_max (tol in metres of leg length).
  bool contains(const Eigen::Vector2d& com, double tol = 0.0) const;
  /// Smallest achievable largest knee bend over CoM heights with the CoM at `com` and the other
  /// leg at min_bend or straighter; +inf when a foot is out of reach (farther than l_max).
  double required_knee_bend(const LegGeometry& leg, const Eigen::Vector2d& com) const;
};

/// Region at a touchdown: `trail` and `lead` are the ankle poses of the two feet, the hips sit
/// ±hip_half_width across the mean yaw. The ankles may be at different heights (stairs up or
/// down). Throws std::invalid_argument for a degenerate horizontal distance or a height
/// difference of l_max or more (no hip reaches both feet).
FeasibilityRegion feasibility_region(const LegGeometry& leg, const KneeBounds& bounds,
                                     const dynamics::FootPose& trail, dynamics::Side trail_side,
                                     const dynamics::FootPose& lead);

/// The touchdown of `step` in `plan`: trailing foot (the stance foot of the swing) and landing
/// foot.
FeasibilityRegion touchdown_region(const LegGeometry& leg, const KneeBounds& bounds,
                                   const dynamics::FootstepPlan& plan, std::size_t step);

/// Weights of 4.18-4.21.
struct TimingWeights {
  double parallel = 1e4;      ///< Q∥ [1/m²] (4.18)
  double perpendicular = 10;  ///< Q⊥ [1/m²] (4.19)
  double timing = 1.0;        ///< R_T [1/s²] (4.20)
  double symmetry = 0.1;      ///< R_α [1/s²] (4.21)
};

/// Which convex solver the QP loop uses.
enum class TimingQpSolver { active_set, ipm };

/// Settings of the timing optimization.
struct TimingSettings {
  KneeBounds knee;
  TimingWeights weights;
  double min_transfer_segment = 0.05;   ///< lower bound of T_iniDS, T_endDS [s]
  double min_swing_segment = 0.1;       ///< lower bound of T_iniSS, T_endSS [s]
  double max_segment = 3.0;             ///< upper bound of every segment [s]
  bool adjust_current_transfer = true;  ///< include the step's own T_iniDS, T_endDS
  double feedback_gain = 1.0;           ///< k_p of 4.24
  double tolerance = 1e-6;              ///< ε on |e∥| [m]
  double timing_tolerance = 1e-7;       ///< and on the largest change of ΔT per iteration [s]
  int max_iterations = 60;
  double gradient_step = 1e-6;  ///< central-difference step of 4.16 [s]
  /// true: the gradient is re-evaluated at every iterate (Gauss-Newton), so the loop's fixed
  /// point is a KKT point of the nonlinear problem; false: the gradient at the original timing
  /// is kept, as in the dissertation's loop (Figure 4.6).
  bool relinearize = true;
  double trust_region = 0.5;  ///< |ΔT − ΔT_k| per iteration when relinearizing [s]
  TimingQpSolver solver = TimingQpSolver::active_set;
  /// Throws std::invalid_argument ("TimingSettings: expected ..., got ...").
  void validate() const;
};

/// How a timing optimization ended.
enum class TimingStatus {
  unchanged,       ///< the bound already held: nothing moved
  converged,       ///< |e∥| < tolerance and ΔT settled
  max_iterations,  ///< the loop (or NLopt) stopped before that, e.g. the bound is out of reach
  qp_failed,       ///< a QP (or NLopt) reported a failure
};

/// "unchanged", "converged", "max_iterations" or "qp_failed".
std::string to_string(TimingStatus status);

/// One pass of the feedback loop.
struct TimingIteration {
  double target = 0.0;    ///< Δx∥^i given to the QP
  double achieved = 0.0;  ///< ŝᵀ(f(T + ΔT*) − f(T))
  double error = 0.0;     ///< e∥ = Δx∥,r − achieved
};

/// Result of one touchdown's timing optimization.
struct TimingResult {
  TimingStatus status = TimingStatus::qp_failed;
  std::size_t step = 0;
  FeasibilityRegion region;
  /// Indices into the extended timing vector (4.14 followed by the final transfer's two).
  std::vector<int> variables;
  Eigen::VectorXd initial_timing;                         ///< extended timing vector before
  Eigen::VectorXd timing;                                 ///< and after
  Eigen::Vector2d initial_com = Eigen::Vector2d::Zero();  ///< CoM at touchdown before
  Eigen::Vector2d com = Eigen::Vector2d::Zero();          ///< and after
  double required = 0.0;                                  ///< Δx∥,r
  double achieved = 0.0;
  double initial_knee_bend = 0.0;  ///< FeasibilityRegion::required_knee_bend before
  double knee_bend = 0.0;          ///< and after
  int iterations = 0;              ///< QP solves (NLopt: objective evaluations)
  int evaluations = 0;             ///< evaluations of f (4.15), gradients included
  double objective = 0.0;          ///< J_T + J_α + J⊥ of the final timing
  std::vector<TimingIteration> history;
  std::string message;  ///< solver detail when not converged
};

/// Extended timing vector of a planner: timing_vector() then the final transfer's two entries.
Eigen::VectorXd extended_timing(const dynamics::IcpPlanner& planner);
/// Sets it (4n + 2 entries) and replans.
void set_extended_timing(dynamics::IcpPlanner& planner, const Eigen::VectorXd& timing);
/// The plan with its durations replaced by an extended timing vector (4n + 2 entries): each
/// step's transfer_time and swing_time are the sums of its 4.14 pairs and its transfer_split and
/// swing_split the shares of the first of each pair (unset for a zero transfer), the final
/// transfer likewise. An IcpPlanner built on it reproduces the timing; controllers that only use
/// the phase durations (the MPC) see the adjusted transfers and swings. Throws
/// std::invalid_argument for a wrong size or a non-positive swing.
dynamics::FootstepPlan plan_with_timing(const dynamics::FootstepPlan& plan,
                                        const Eigen::VectorXd& timing);
/// CoM of the plan at the touchdown of `step` (the function f of 4.15, analytic 4.5 and 4.7).
Eigen::Vector2d touchdown_com(const dynamics::IcpPlanner& planner, std::size_t step);

/// The CoM reference whose touchdown CoM the timing shapes (f of 4.15) as a function of the
/// extended timing vector (4.14 followed by the final transfer's two entries). The chapter's
/// reference is the heel/toe ICP planner (`IcpPlannerReference`); 4.4 notes that the touchdown
/// CoM "can be found using numerical integration for any ICP plan", so another planner's
/// reference (e.g. the chapter 2 MPC's, in experiments) plugs in here.
class TouchdownReference {
 public:
  virtual ~TouchdownReference() = default;
  /// Number of plan steps.
  virtual std::size_t step_count() const = 0;
  /// The current extended timing vector (4n + 2 entries).
  virtual Eigen::VectorXd timing() const = 0;
  /// Replaces it (4n + 2 entries) and replans.
  virtual void set_timing(const Eigen::VectorXd& timing) = 0;
  /// The reference CoM at the touchdown of `step`, for the current timing.
  virtual Eigen::Vector2d touchdown_com(std::size_t step) const = 0;
};

/// The heel/toe ICP planner as a TouchdownReference (it must outlive this object).
class IcpPlannerReference final : public TouchdownReference {
 public:
  explicit IcpPlannerReference(dynamics::IcpPlanner& planner) : planner_(&planner) {}
  std::size_t step_count() const override { return planner_->step_count(); }
  Eigen::VectorXd timing() const override { return extended_timing(*planner_); }
  void set_timing(const Eigen::VectorXd& timing) override {
    set_extended_timing(*planner_, timing);
  }
  Eigen::Vector2d touchdown_com(std::size_t step) const override {
    return wbc::touchdown_com(*planner_, step);
  }

 private:
  dynamics::IcpPlanner* planner_;
};

/// The QP loop (4.16-4.24) for the touchdown of `step`, starting from the planner's current
/// timing; the planner is left with the result's timing. Throws std::invalid_argument for a bad
/// step index or settings.
TimingResult optimize_step_timing(dynamics::IcpPlanner& planner, const dynamics::FootstepPlan& plan,
                                  const LegGeometry& leg, std::size_t step,
                                  const TimingSettings& settings);
/// The same loop on any touchdown reference (left with the result's timing).
TimingResult optimize_step_timing(TouchdownReference& reference, const dynamics::FootstepPlan& plan,
                                  const LegGeometry& leg, std::size_t step,
                                  const TimingSettings& settings);

/// The same nonlinear problem solved directly by NLopt (SLSQP, central-difference gradients):
///   minimize ‖ΔT‖²_R_T + ‖ΔT_ini − ΔT_end‖²_R_α + Q⊥ (n̂ᵀ(f(T + ΔT) − f(T)))²
///   subject to ŝᵀ(f(T + ΔT) − f(T)) = Δx∥,r and the segment bounds
/// (on uneven ground: the touchdown CoM on the targeted edge of its own line, which on flat
/// ground is the same equality),
/// whose KKT points are the fixed points of the relinearized loop. Leaves the planner with the
/// result's timing. `iterations` counts objective evaluations.
TimingResult solve_step_timing_nlopt(dynamics::IcpPlanner& planner,
                                     const dynamics::FootstepPlan& plan, const LegGeometry& leg,
                                     std::size_t step, const TimingSettings& settings);
/// The same NLopt solve on any touchdown reference (left with the result's timing).
TimingResult solve_step_timing_nlopt(TouchdownReference& reference,
                                     const dynamics::FootstepPlan& plan, const LegGeometry& leg,
                                     std::size_t step, const TimingSettings& settings);

}  // namespace fmpc::wbc
