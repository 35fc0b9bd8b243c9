#pragma once
/// @file receding_horizon.hpp
/// The receding-horizon DCM MPC controller of dissertation 2.4-2.5: an MPC solve every
/// `solve_period` seconds whose solution takes effect `solve_latency` seconds later (a simulated
/// solve time, never the wall clock), the DCM prediction 2.39 over that latency (switchable), the
/// DCM tracking law 2.14 and the momentum rate 2.15 between solves, no replanning in the last
/// `freeze_before_touchdown` seconds of a swing, and the swing foot re-planned (minimum jerk) to
/// the adjusted step. A failed solve (any status but optimal, e.g. the node budget exceeded or an
/// exception while building) keeps the previous solution and is recorded. See docs/mpc.md.

#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/dynamics/time_varying_dcm.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/mpc/mpc_problem.hpp"

namespace fmpc::mpc {

/// Settings of the receding-horizon loop.
struct RecedingHorizonSettings {
  MpcWeights weights = table_2_2();
  MpcOptions options;
  /// B&B settings; node_limit is the per-solve node budget. time_limit_s must stay 0 (the loop
  /// never reads the wall clock).
  miqp::BnbSettings bnb = default_bnb_settings();
  double solve_period = 0.05;   ///< a solve is requested every this many seconds
  double solve_latency = 0.05;  ///< Δt_s: a solution requested at t takes effect at t + Δt_s
  bool dcm_prediction = true;   ///< 2.39: start the MPC from the DCM predicted at t + Δt_s
  double freeze_before_touchdown = 0.1;  ///< no solve requested this close to a touchdown
  dynamics::DcmTrackingGains gains;      ///< 2.14 between solves
  bool warm_start = true;                ///< previous solution as the B&B's first incumbent
  double swing_height = 0.05;            ///< apex of the swing foot above the higher end [m]
  /// Plan-step terrain regions handed to every MPC problem (MpcInput::step_regions).
  std::vector<StepRegion> step_regions;
  /// Throws std::invalid_argument ("FIELD: expected ..., got ...") for bad values.
  void validate() const;
};

/// One MPC solve of the loop.
struct SolveRecord {
  double request_time = 0.0;                               ///< t: when the state was read
  double apply_time = 0.0;                                 ///< t + Δt_s (= the problem's t_0)
  Eigen::Vector2d dcm_measured = Eigen::Vector2d::Zero();  ///< ξ(t)
  Eigen::Vector2d dcm_initial = Eigen::Vector2d::Zero();   ///< ξ_0 of the problem (2.39 or ξ(t))
  miqp::MipStatus status = miqp::MipStatus::numerical_error;
  bool accepted = false;               ///< false: the previous solution was kept
  std::string failure;                 ///< why it was not accepted (empty when accepted)
  std::size_t first_step = 0;          ///< plan index of the first window step
  std::vector<Eigen::Vector2d> steps;  ///< optimized steps (empty when not accepted)
  std::vector<double> yaws;
  double objective = 0.0;
  double gap = 0.0;
  long nodes = 0;
  double solve_time_s = 0.0;  ///< measured B&B time (reported only; the loop does not use it)
  int variables = 0;
};

/// What the controller commands at one control tick.
struct ControllerCommand {
  Eigen::Vector2d vrp = Eigen::Vector2d::Zero();            ///< commanded VRP (= CMP in x-y), 2.14
  Eigen::Vector3d momentum_rate = Eigen::Vector3d::Zero();  ///< desired linear momentum rate 2.15
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();            ///< measured ξ
  Eigen::Vector2d dcm_reference = Eigen::Vector2d::Zero();  ///< ξ_r of the active solution
  Eigen::Vector2d dcm_reference_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector2d vrp_reference = Eigen::Vector2d::Zero();  ///< VRP of the active solution
  double omega = 0.0;
  double omega_dot = 0.0;
  bool new_solution = false;  ///< a solution took effect at this tick
};

/// Swing foot state (world frame).
struct SwingFoot {
  bool swinging = false;
  std::size_t step = 0;  ///< plan index of the step in swing
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};

/// The stages of a tick that solves, in order; a stage probe is called at the end of each
/// (tests count the allocations of each stage between two calls).
enum class SolveStage {
  input,       ///< the solve's input (plan with landed steps, DCM, previous steps) filled
  build,       ///< the problem built or updated in place (build_problem_in_place)
  bnb_setup,   ///< miqp::BranchAndBound::setup on the problem
  candidate,   ///< the incumbent candidate handed to the B&B
  bnb_search,  ///< the B&B search
  decode,      ///< the solution decoded into a recycled buffer
  record,      ///< the solve record written and the solution queued or installed
};

constexpr std::string_view to_string(SolveStage s) {
  switch (s) {
    case SolveStage::input:
      return "input";
    case SolveStage::build:
      return "build";
    case SolveStage::bnb_setup:
      return "bnb_setup";
    case SolveStage::candidate:
      return "candidate";
    case SolveStage::bnb_search:
      return "bnb_search";
    case SolveStage::decode:
      return "decode";
    case SolveStage::record:
      return "record";
  }
  return "unknown";
}

/// The receding-horizon controller. Feed it the measured CoM state every control tick with
/// update(); it keeps the adjusted plan (nominal steps replaced by the optimized ones).
class RecedingHorizonController {
 public:
  /// Called with every built problem and its solution (e.g. CBF export, benchmark collection).
  using SolveObserver =
      std::function<void(const MpcProblem&, const MpcSolution&, const SolveRecord&)>;

  /// `omega` (optional, not owned, must outlive the controller) covers the plan; else
  /// ω = sqrt(g / com_height). Throws std::invalid_argument for invalid input.
  RecedingHorizonController(dynamics::FootstepPlan nominal, dynamics::RobotDescription robot,
                            RecedingHorizonSettings settings,
                            const dynamics::OmegaTrajectory* omega = nullptr);

  void set_observer(SolveObserver observer) { observer_ = std::move(observer); }
  /// A plain function called at the end of every stage of a solving tick with `context`
  /// (null: none). It must not throw.
  using StageProbe = void (*)(SolveStage, void* context);
  void set_stage_probe(StageProbe probe, void* context) {
    probe_ = probe;
    probe_context_ = context;
  }

  /// One control tick at time t (non-decreasing) with the measured CoM position and velocity
  /// (x, y, z). Requests/installs MPC solutions as due and returns the tracking command. The
  /// first call solves once and installs that solution immediately (the start-up plan).
  /// The command is always finite: non-finite input throws std::invalid_argument.
  ControllerCommand update(double t, const Eigen::Vector3d& com,
                           const Eigen::Vector3d& com_velocity);

  /// The plan with every accepted step adjustment applied.
  const dynamics::FootstepPlan& plan() const { return plan_; }
  const dynamics::FootstepPlan& nominal_plan() const { return nominal_; }
  const std::vector<SolveRecord>& records() const { return records_; }
  /// The problem builder's cache (its hit and miss counts, for benchmarks).
  const MpcBuildCache& build_cache() const { return build_cache_; }
  /// The solution now in effect (empty before the first update).
  const std::optional<MpcSolution>& active_solution() const { return active_; }
  /// Swing foot at time t (minimum-jerk from lift-off, re-planned from its current state
  /// whenever the target step moves). Call with the same t as update().
  SwingFoot swing_foot(double t);
  const RecedingHorizonSettings& settings() const { return settings_; }

 private:
  struct Pending {
    MpcSolution solution;
    std::size_t record = 0;
  };
  void request_solve(double t, const Eigen::Vector2d& dcm, double omega_now);
  /// Puts `solution` in effect; the solution it replaces goes back to the spare buffers.
  void install(MpcSolution&& solution);
  /// A solution buffer to decode into: a spare one (its storage reused) or a new one.
  MpcSolution take_spare();
  /// At construction: builds the problem of every window layout of the plan (one per first
  /// window step) at the start of its first step's transfer, sets up and runs its
  /// branch-and-bound once, and sizes the solution buffers and decision vectors for the
  /// largest of them, so that the solving ticks allocate nothing on the MPC's side
  /// (docs/mpc.md).
  void prepare_layouts();
  /// Gives `x` a vector of n entries from x_pool_ (swapped, not allocated) when it has another
  /// size and the pool holds one.
  void take_x(Eigen::VectorXd& x, Eigen::Index n);
  bool replanning_allowed(double t) const;
  void reference_at(double t, Eigen::Vector2d& dcm, Eigen::Vector2d& dcm_velocity,
                    Eigen::Vector2d& vrp) const;

  dynamics::FootstepPlan nominal_;
  dynamics::FootstepPlan plan_;
  dynamics::RobotDescription robot_;
  RecedingHorizonSettings settings_;
  const dynamics::OmegaTrajectory* omega_ = nullptr;
  std::vector<dynamics::Phase> phases_;
  std::optional<MpcSolution> active_;
  /// Solutions in flight, in request order (front first; a vector whose capacity is kept).
  std::vector<Pending> pending_;
  /// Solution buffers no longer in effect nor in flight, decoded into by the next solves (a
  /// solution moves from a spare to the in-flight queue, to the active slot and back here).
  std::vector<MpcSolution> spare_solutions_;
  /// Step and yaw vectors of the records to come, reserved at construction for the solves a
  /// plan of this duration requests (a record takes one pair and copies the steps into it).
  std::vector<std::vector<Eigen::Vector2d>> record_steps_pool_;
  std::vector<std::vector<double>> record_yaws_pool_;
  std::size_t last_first_ = 0;  ///< window layout of the last accepted solution
  std::size_t last_m_ = 0;      ///< (0: none), whose x is its layout's last_x
  std::vector<SolveRecord> records_;
  SolveObserver observer_;
  StageProbe probe_ = nullptr;
  void* probe_context_ = nullptr;
  void probe(SolveStage s) {
    if (probe_ != nullptr) probe_(s, probe_context_);
  }
  /// What one window layout (its first window step) keeps across ticks: its problem, updated
  /// in place by build_problem_in_place; its branch-and-bound, whose setup on the same pattern
  /// reuses its buffers and symbolic analysis; the nominal point (the candidate of the layout's
  /// first solve) and the last accepted decision vector (the next incumbent).
  struct LayoutWorkspace {
    MpcProblem problem;
    miqp::BranchAndBound bnb;
    Eigen::VectorXd candidate, last_x;
  };
  std::vector<LayoutWorkspace> layouts_;  ///< by first window step (plan index)
  /// Decision vectors handed to the solution buffers by size (a decode into a buffer of
  /// another layout swaps its x for one of the right size here instead of resizing it).
  std::vector<Eigen::VectorXd> x_pool_;
  MpcBuildCache build_cache_;  ///< the plan's timeline and VRP table, ξ_f, sweep workspaces
  /// The solve's input, kept across ticks so that refilling it reuses the plan's and the
  /// window's storage instead of allocating them anew at every solve.
  MpcInput input_;
  double next_request_ = 0.0;
  double last_time_ = -1.0;
  bool started_ = false;
  Eigen::Vector3d error_integral_ = Eigen::Vector3d::Zero();
  // Swing re-planning: quintic per axis from (p0, v0, a0) at t0 to the target at t1.
  struct Quintic {
    Eigen::Matrix<double, 3, 6> coeff = Eigen::Matrix<double, 3, 6>::Zero();
    double t0 = 0.0, t1 = 0.0;
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
  };
  std::optional<Quintic> swing_;
  std::size_t swing_step_ = 0;
  double swing_last_t_ = 0.0;
};

/// Writes the MIQCP exactly as the branch-and-bound receives it, as CBF (quadratic objective
/// moved into a cone by miqp::epigraph_form), to `path`.
void export_cbf(const MpcProblem& mpc, const std::string& path);

}  // namespace fmpc::mpc
