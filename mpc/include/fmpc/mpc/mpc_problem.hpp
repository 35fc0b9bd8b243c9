#pragma once
/// @file mpc_problem.hpp
/// The time-varying DCM MPC of dissertation chapter 2 (2.16-2.38, Appendix A and B as corrected in
/// ERRATA.md) as one MIQCP for the branch-and-bound: the problem data (window, operators, VRP
/// reference from the steps, cost, reachability and piecewise sin/cos constraints), the map from
/// the solution vector back to steps, yaws and DCM/VRP trajectories, and the solve. See
/// docs/mpc.md for the formulation.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/dynamics/time_varying_dcm.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/problem.hpp"
#include "fmpc/reachability/piecewise_trig.hpp"
#include "fmpc/reachability/polygon.hpp"
#include "fmpc/reachability/two_circle.hpp"

namespace fmpc::mpc {

/// Weights of the cost 2.35 (same for the x and y axes). Q_xi weighs the DCM velocity and R_xi
/// the DCM acceleration (Appendix B's reading, ERRATA 2.25 vs 2.50).
struct MpcWeights {
  double q_xi = 1e-2;    ///< Q_ξ: DCM velocity, every sample
  double q_f = 1e6;      ///< Q_f: terminal DCM against the reverse-time reference
  double q_v = 100.0;    ///< Q_v: VRP deviation from the step-defined reference, every sample
  double q_fp = 5e-4;    ///< Q_f,p: steps toward the previous solution
  double r_xi = 5e-2;    ///< R_ξ: DCM acceleration, every sample
  double r_f = 10.0;     ///< R_f: steps toward the nominal steps
  double r_theta = 2.5;  ///< R_θ: yaws toward the nominal yaws
  int steps = 2;         ///< m: adjustable steps in the window (shrinks near the end of the plan)

  /// Throws std::invalid_argument unless every weight is finite and >= 0 and steps >= 1.
  void validate() const;
};

/// Dissertation Table 2.1, plan row 1, 2 or 3 (throws std::invalid_argument otherwise).
MpcWeights table_2_1(int plan_row);
/// Dissertation Table 2.2 (the controller weights of the walking and push runs).
MpcWeights table_2_2();

/// A convex terrain region a plan step must land in (e.g. the top of a cinder block): the
/// step stays on it but is free to move on it (dissertation 2.6.2 discussion).
struct StepRegion {
  std::size_t step = 0;  ///< index in plan.steps
  reachability::ConvexPolygon region;
  double margin = 0.0;  ///< the ankle kept this far inside the edges [m] (e.g. half a sole)
};

/// Where the preview window ends (dissertation 2.4.7, Figure 2.7).
enum class PreviewWindow {
  /// At the end of the double support that follows step m + 1 (the dissertation's choice, the
  /// default): the VRP after the window end lies on steps that are not adjusted, so the
  /// terminal DCM ξ_f does not move with the adjustment.
  fixed_end,
  /// A fixed duration from t0 (MpcOptions::sliding_window_s, cut at the plan's end) that
  /// slides with time. ξ_f is the DCM the rest of the plan leads to, reverse-integrated through
  /// the VRP of the optimized steps, so it moves with every adjusted step whose VRP lies after
  /// the window end (the sliding window of Figure 2.7, kept to show why 2.4.7 avoids it).
  sliding,
};

constexpr std::string_view to_string(PreviewWindow w) {
  switch (w) {
    case PreviewWindow::fixed_end:
      return "fixed_end";
    case PreviewWindow::sliding:
      return "sliding";
  }
  return "unknown";
}

/// Discretization and constraint options.
struct MpcOptions {
  double dt = 0.05;                 ///< Δt of the DCM acceleration samples
  double cop_inward_offset = 0.02;  ///< CoP line inside the feet (toward the other foot) [m]
  double yaw_half_range = 0.6;      ///< piecewise sin/cos over nominal yaw ± this
  int yaw_segments = 5;             ///< L
  reachability::SinCosBinaries binaries = reachability::SinCosBinaries::separate;
  bool reachability = true;  ///< two-circle reach rows (2.38)
  /// Minimize over the DCM accelerations in closed form (Schur complement; they carry no
  /// constraints), so the MIQCP holds only the step variables; decode() recovers them.
  bool eliminate_accelerations = true;
  /// With the accelerations eliminated: the cost in residual form. The accelerations are
  /// minimized out by a square-root Riccati sweep (orthogonal transformations, no normal
  /// equations), and the MIQCP's objective is ½‖w‖² + ½ρ² over residual variables w = R v + g
  /// (zero-cone rows; one block per axis and one for the yaws), ρ the part no step can remove.
  /// The objective then carries no large constant that cancels against large linear and
  /// quadratic parts, so it and every node bound are accurate relative to the optimum itself.
  /// false: the expanded Schur complement ½vᵀPv + qᵀv + r (the earlier form, kept as a second
  /// method for the tests).
  bool residual_cost = true;
  /// Read the sample sums of Q_v, Q_ξ and R_ξ as integrals over the window: those weights are
  /// multiplied by Δt (Q_f, Q_f,p, R_f, R_θ are not sums and stay). The dissertation does not say
  /// which reading its Table 2.1/2.2 numbers assume; with this one (the default) the undisturbed
  /// plans move slightly inward and the 270 N push gives the dissertation's adjustment, with
  /// the per-sample reading (false) steps move several times more (docs/mpc.md).
  bool integral_weights = true;
  PreviewWindow preview_window = PreviewWindow::fixed_end;
  double sliding_window_s = 1.5;  ///< window duration with PreviewWindow::sliding [s]
  /// Throws std::invalid_argument for a non-positive dt, negative offset, or bad segment data.
  void validate() const;
};

/// What one MPC tick starts from.
struct MpcInput {
  dynamics::FootstepPlan plan;       ///< nominal plan (steps, yaws, timing)
  dynamics::RobotDescription robot;  ///< reach limits, CoM height (constant ω when no omega)
  double time = 0.0;                 ///< current time in the plan's timeline [s]
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();           ///< ξ_0 (x, y)
  Eigen::Vector2d dcm_velocity = Eigen::Vector2d::Zero();  ///< ξ'_0 (x, y)
  /// ω(t) covering [0, plan duration]; when empty ω = sqrt(g / com_height) (time-invariant).
  const dynamics::OmegaTrajectory* omega = nullptr;
  /// Previous solution's step positions (x, y per window step, same steps); empty: nominal.
  std::vector<Eigen::Vector2d> previous_steps;
  /// Terrain regions of plan steps (only those inside the window are used): the step's ankle
  /// point A p <= b - margin (reachability::add_region_membership).
  std::vector<StepRegion> step_regions;
};

/// Indices of one window step's variables in the decision vector.
struct StepVars {
  std::size_t plan_index = 0;  ///< index of the step in plan.steps
  int px = -1, py = -1, theta = -1;
  int c = -1, s = -1;     ///< -1 for the last window step (its rotation constrains no step)
  int first_binary = -1;  ///< -1 when c, s are absent
  int num_binaries = 0;
};

/// The built problem plus everything needed to read its solution.
struct MpcProblem {
  miqp::Problem problem;
  // Window.
  double t0 = 0.0;
  double dt = 0.0;
  int samples = 0;  ///< N: accelerations u_0..u_{N-1}; states and VRP at k = 1..N
  std::vector<StepVars> steps;
  std::vector<reachability::PiecewiseSinCos> sin_cos;  ///< per window step with c, s
  int ux = 0, uy = 0;           ///< first index of the x and y accelerations (-1 when eliminated)
  bool eliminated = false;      ///< accelerations eliminated: u = u_const + u_from_vars x
  Eigen::MatrixXd u_from_vars;  ///< 2N x n (u_x then u_y), eliminated in expanded form
  Eigen::VectorXd u_const;      ///< 2N, eliminated in expanded form
  /// Residual form: u_k = −(r_k · [s_k; p_axis; e_axis]) / r_k0 per axis with r_k row k of
  /// feedback() (columns [r_uu, ξ, ξ', p_1..p_m, c_x, c_y]; detail::square_root_sweep). The
  /// storage keeps the rows of the largest window it held (N shrinks by one per tick within a
  /// window layout and a resized Eigen matrix reallocates); feedback() is its live part.
  Eigen::MatrixXd feedback_storage;
  auto feedback() const { return feedback_storage.topRows(samples); }
  bool residual_form = false;
  int first_residual = -1;  ///< index of the first residual variable w (residual form)
  int residuals = 0;        ///< number of residual variables
  /// w = residual_map * x + residual_offset (residual_map is zero on the w columns).
  Eigen::MatrixXd residual_map;
  Eigen::VectorXd residual_offset;
  // Data of the cost (per axis column 0 = x, 1 = y).
  Eigen::Matrix2d initial_state;                        ///< columns x, y: [ξ_0, ξ'_0]
  Eigen::Vector2d dcm_final = Eigen::Vector2d::Zero();  ///< ξ_f (x, y) of the window end
  /// Sliding window only (m entries, the same for both axes; empty otherwise): ξ_f of an axis
  /// is dcm_final + dcm_final_steps · (that axis' coordinates of the window steps).
  Eigen::VectorXd dcm_final_steps;
  /// ω, ω' and D = ω − ω'/ω at k = 0..N: the storage may hold more samples (kept from a larger
  /// window, as feedback_storage); omega(), omega_dot() and dcm_rate_gain() are the live N + 1.
  dynamics::OmegaSamples omega_storage;
  auto omega() const { return omega_storage.omega.head(samples + 1); }
  auto omega_dot() const { return omega_storage.omega_dot.head(samples + 1); }
  auto dcm_rate_gain() const { return omega_storage.dcm_rate_gain.head(samples + 1); }
  /// The live samples as an OmegaSamples of exactly N + 1 entries (a copy, for the dense
  /// operators of the expanded forms).
  dynamics::OmegaSamples omega_samples() const;
  /// Dense operators, built only for the expanded forms (decode integrates step by step).
  dynamics::ForwardDcmOperators forward;
  dynamics::ReverseDcmOperators reverse;
  /// VRP reference y_s = vrp_const() + vrp_steps() * [p_x or p_y of the window steps],
  /// k = 0..N (2.16); the same matrix for both axes, one constant column per axis. The storage
  /// may have more rows (kept from a larger window); the accessors give the live N + 1.
  Eigen::MatrixXd vrp_steps_storage;  ///< >= N+1 rows, m columns
  Eigen::MatrixXd vrp_const_storage;  ///< >= N+1 rows, 2 columns
  auto vrp_steps() const { return vrp_steps_storage.topRows(samples + 1); }  ///< (N+1) x m
  auto vrp_const() const { return vrp_const_storage.topRows(samples + 1); }  ///< (N+1) x 2
  std::vector<Eigen::Vector2d> nominal_steps, previous_steps;
  std::vector<double> nominal_yaws;
  MpcWeights weights;
  /// What build_problem_in_place built the rows from (the window layout), so that a later
  /// build of the same layout writes only the values that move into this problem's storage.
  struct Layout {
    /// A window step as the rows read it: its side (reach lens), nominal position and yaw
    /// (piecewise sin/cos, nominal point) and the foot id of its stance (2.38).
    struct WindowStep {
      dynamics::Side side = dynamics::Side::left;
      Eigen::Vector3d position = Eigen::Vector3d::Zero();
      double yaw = 0.0;
      int stance = 0;
    };
    /// A window step whose stance is a fixed foot (landed or initial): its reach rows (six,
    /// from `row`) hold the foot's pose in their right-hand side only
    /// (reachability::two_circle_reach_rhs), rewritten when the foot moved.
    struct FixedStance {
      std::size_t window_step = 0;
      Eigen::Vector2d ankle = Eigen::Vector2d::Zero();
      double yaw = 0.0;
      int row = 0;
    };
    /// Entry (row, col) of residual_map and its position in A's value array.
    struct ResidualSlot {
      int row = 0, col = 0;
      int index = 0;
    };
    bool valid = false;
    std::size_t first = 0, m = 0;
    MpcOptions options;
    Eigen::Vector4d reach = Eigen::Vector4d::Zero();
    std::vector<StepRegion> regions;
    std::vector<WindowStep> window;
    std::vector<FixedStance> fixed_stances;
    std::vector<ResidualSlot> residual_slots;
  };
  Layout layout;
  /// Decision vector of the nominal steps and yaws with zero accelerations (for tests and as a
  /// feasible starting point: binaries on the nominal yaw's segment).
  Eigen::VectorXd nominal_point() const;
  /// The same written into x (resized to the problem's variables; no allocation when it has
  /// that size already).
  void nominal_point(Eigen::VectorXd& x) const;
  /// Sets the residual variables of x (residual form) from its step variables, so that
  /// problem.objective(x) is the cost of those steps; no-op in the expanded forms.
  void fill_residuals(Eigen::Ref<Eigen::VectorXd> x) const;
};

/// The CoP/VRP reference at time t as weights over "feet" (2.16): the returned pairs (foot id,
/// weight) sum to 1; foot id k >= 0 is plan.steps[k], -1 the initial left, -2 the initial right
/// foot. Transfers blend with the minimum-jerk (quintic) profile from the previous stance point to
/// the new one; swings hold the stance point; start and end blend from/to the feet midpoint.
std::vector<std::pair<int, double>> vrp_reference_weights(const dynamics::FootstepPlan& plan,
                                                          double t);

/// The CoP point of a foot: ankle + R(yaw) (sole centre + inward offset toward the other foot).
Eigen::Vector2d cop_point(const Eigen::Vector2d& ankle, double yaw, dynamics::Side side,
                          const dynamics::RobotDescription& robot, double inward_offset);

/// Reach limits of a `swing` step in the stance foot's frame from the robot description.
reachability::ReachLimits reach_limits(const dynamics::RobotDescription& robot,
                                       dynamics::Side swing);

/// Refuses a nominal plan whose steps the reach constraint (2.38) cannot hold: throws
/// std::invalid_argument naming the first step whose nominal position lies farther than
/// `tolerance` [m] outside the two-circle lens of its nominal stance foot (e.g. a 5 m step,
/// which the MPC would otherwise "solve" by pulling every step back by metres).
void check_nominal_reach(const dynamics::FootstepPlan& plan,
                         const dynamics::RobotDescription& robot, double tolerance = 0.1);

/// The plan-level data the VRP reference (2.16) reads at every sample, computed once per plan
/// (in a receding horizon: once per touchdown, when a landed step takes its adjusted position):
/// the phase boundaries, each summed in the order vrp_reference_weights() sums them, the stance
/// foot of every swing and every foot's ankle and CoP point (cop_point), by foot id + 2.
struct PlanVrpTable {
  std::vector<double> transfer_begin, swing_begin, touchdown;  ///< per plan step
  std::vector<int> stance;                                     ///< stance foot id per step
  double final_begin = 0.0, final_end = 0.0;                   ///< the final transfer
  int final_left = -1, final_right = -2;                       ///< feet at the end of the plan
  std::vector<Eigen::Vector2d> ankle, cop;                     ///< by foot id + 2
};

/// What build_problem may carry from one tick to the next (owned by the caller, e.g. the
/// receding-horizon controller). Per plan (the nominal plan with its landed steps, the CoP
/// geometry; compared exactly): the plan's timeline and its PlanVrpTable, recomputed into the
/// same storage when the plan changes. Per window end (the same plan, window end, Δt and ω(t)):
/// the window-end DCM ξ_f, a backward integration over the rest of the plan. Everything is
/// reused only while its inputs are exactly unchanged, so the result is the same as without the
/// cache, bit for bit; in a receding horizon the plan part is recomputed once per touchdown and
/// ξ_f once per window end. The window layout is recorded in each kept problem
/// (MpcProblem::layout), so a caller may keep one problem per layout with one cache.
struct MpcBuildCache {
  // Per plan.
  bool valid = false;
  double offset = 0.0, sole_x = 0.0, sole_y = 0.0;
  dynamics::FootstepPlan plan;
  std::vector<dynamics::Phase> phases;
  PlanVrpTable vrp;
  // Per window end (valid only with the plan part).
  bool final_valid = false;
  double t_window = 0.0, dt = 0.0, omega0 = 0.0;
  const dynamics::OmegaTrajectory* omega = nullptr;
  Eigen::Vector2d dcm_final = Eigen::Vector2d::Zero();
  long hits = 0, misses = 0;            ///< ξ_f reused / recomputed (for tests and benchmarks)
  long plan_hits = 0, plan_misses = 0;  ///< the plan part reused / recomputed
  /// build_problem_in_place: the kept problem's layout reused (values written in place) /
  /// the problem built anew.
  long layout_hits = 0, layout_misses = 0;
  /// Workspaces of the square-root sweep and of the residual rows, one set per window step
  /// count m (entry m − 1), so that windows of different m never resize each other's.
  struct SweepWorkspace {
    Eigen::MatrixXd stage, value0, residual_block;
  };
  std::vector<SweepWorkspace> sweep;
};

/// Builds the MIQCP of one tick. Throws std::invalid_argument for invalid input or when no step
/// remains to adjust (time past the last touchdown). `cache` (optional) is read and updated
/// (MpcBuildCache).
MpcProblem build_problem(const MpcInput& input, const MpcWeights& weights,
                         const MpcOptions& options = {}, MpcBuildCache* cache = nullptr);

/// The same problem as build_problem() written into `out`, a problem kept by the caller with
/// `cache` across ticks. Within one window layout (`out.layout`: the same first window step,
/// m, options, reach limits and terrain regions, the same sides, nominal positions and yaws of
/// the window steps and the same stance feet, and the same nonzero pattern of the residual
/// rows; residual form with the fixed window end only) the miqp::Problem's shapes and sparsity
/// are unchanged: only the values that move are written (the residual rows' entries and
/// right-hand side, the constant ½ρ², the reach rows' right-hand side of a fixed stance foot
/// that moved, the window's ω samples, VRP maps, initial state, ξ_f and the sweep's feedback
/// rows), without allocating once `out` has held a window at least as long. The plan itself
/// may differ (a landed step's adjusted pose, the timing): only those values depend on it.
/// Any other change rebuilds `out` from scratch. Bit-identical to build_problem(). On an
/// exception `out` is unspecified and its layout is rebuilt next time.
void build_problem_in_place(const MpcInput& input, const MpcWeights& weights,
                            const MpcOptions& options, MpcBuildCache& cache, MpcProblem& out);

/// The solution mapped back to the walking quantities.
struct MpcSolution {
  miqp::MipStatus status = miqp::MipStatus::numerical_error;
  std::vector<Eigen::Vector2d> steps;  ///< optimized step positions of the window
  std::vector<double> yaws;
  std::vector<int> yaw_segments;  ///< chosen sin segment per step (-1 without c, s)
  std::vector<double> times;      ///< t_k, k = 0..N
  /// N of the decoded window (-1 before any decode). The trajectories below are read through
  /// the accessors, which give the live N + 1 columns (N rows for the accelerations); the
  /// storage keeps the size of the largest window decoded into it, so that decoding a shorter
  /// window (N shrinks by one per tick in a receding horizon) reuses it without reallocating.
  int samples = -1;
  Eigen::Matrix2Xd dcm_storage, dcm_velocity_storage, vrp_storage, vrp_reference_storage,
      dcm_reference_storage;
  Eigen::MatrixX2d accelerations_storage;
  /// k = 0..N (k = 0 is the initial state).
  auto dcm() const { return dcm_storage.leftCols(samples + 1); }
  auto dcm_velocity() const { return dcm_velocity_storage.leftCols(samples + 1); }
  /// k = 1..N at columns 1..N; column 0 = C_0 s_0.
  auto vrp() const { return vrp_storage.leftCols(samples + 1); }
  /// k = 0..N from the optimized steps (2.16).
  auto vrp_reference() const { return vrp_reference_storage.leftCols(samples + 1); }
  /// k = 0..N reverse-time (2.22) from vrp_reference().
  auto dcm_reference() const { return dcm_reference_storage.leftCols(samples + 1); }
  /// N x 2.
  auto accelerations() const { return accelerations_storage.topRows(samples < 0 ? 0 : samples); }
  double objective = 0.0;
  double best_bound = 0.0;
  double gap = 0.0;
  long nodes = 0;
  double solve_time_s = 0.0;
  Eigen::VectorXd x;  ///< the raw decision vector
  /// Grows the storage to hold a decoded window of up to `samples` samples and `steps` window
  /// steps (the trajectories' columns, the times and the per-step vectors), keeping what is
  /// decoded, so that a later decode() of such a window allocates nothing for them (x is sized
  /// by the problem's variables and is not reserved here).
  void reserve(int samples, std::size_t steps);
};

/// Reads the decision vector x back into steps, yaws and trajectories.
MpcSolution decode(const MpcProblem& mpc, const Eigen::Ref<const Eigen::VectorXd>& x);
/// The same written into `out`, reusing its storage (no allocation when its vectors and
/// matrices already have this problem's sizes). The solver fields of `out` are left as they
/// are.
void decode(const MpcProblem& mpc, const Eigen::Ref<const Eigen::VectorXd>& x, MpcSolution& out);

/// B&B settings for this MIQCP: most-fractional branching without SOS1 branching (measured on
/// a 4-step window, docs/mpc.md: SOS1 branching on the separate S and C groups needed ~2600
/// nodes against ~50 for this choice; m = 1, 2 are unaffected), and a purely relative gap
/// (gap_floor 0, gap_includes_constant: rel_gap against |objective| however small, abs_gap
/// 1e-9 the floor).
miqp::BnbSettings default_bnb_settings();

/// Solves with miqp::BranchAndBound; `previous` (a decision vector of the same layout, e.g. the
/// last tick's x) is tried as the first incumbent when given, else the nominal point.
MpcSolution solve(const MpcProblem& mpc, const miqp::BnbSettings& settings = default_bnb_settings(),
                  const Eigen::VectorXd* previous = nullptr);
/// The same with a branch-and-bound workspace kept by the caller across ticks: its setup
/// keeps the relaxation's sparse symbolic analysis when the new problem's KKT pattern is the
/// same (miqp::BranchAndBound::setup). Same result as solve() above.
MpcSolution solve(const MpcProblem& mpc, miqp::BranchAndBound& workspace,
                  const miqp::BnbSettings& settings, const Eigen::VectorXd* previous);
/// The same decoded into `out` (decode(mpc, x, out): its storage reused); when the B&B returns
/// no point, `out` keeps its trajectories and only its status and solver fields are set.
void solve(const MpcProblem& mpc, miqp::BranchAndBound& workspace,
           const miqp::BnbSettings& settings, const Eigen::VectorXd* previous, MpcSolution& out);

}  // namespace fmpc::mpc
