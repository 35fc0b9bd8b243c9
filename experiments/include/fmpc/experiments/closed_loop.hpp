#pragma once
/// @file closed_loop.hpp
/// The closed-loop runner shared by every walking controller (the footstep MPC of chapter 2,
/// the ICP feedback controllers of chapter 3) and every simulator (reduced-order `sim::`, the
/// rigid-body one): the run configuration, the runner that ticks a dynamics::WalkingController
/// at its rate with a simulated solve latency, the summary and time series of
/// ARCHITECTURE.md "What a closed-loop run writes", and the push bisection of the sweeps.
/// docs/closed_loop.md describes the protocol.

#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/dynamics/walking_control.hpp"
#include "fmpc/dynamics/walking_controller.hpp"
#include "fmpc/experiments/rigid_body_options.hpp"
#include "fmpc/experiments/sim_inputs.hpp"
#include "fmpc/mpc/walking_controller.hpp"
#include "fmpc/reachability/terrain.hpp"
#include "fmpc/sim/reduced_sim.hpp"
#include "fmpc/wbc/icp_controller.hpp"

namespace fmpc::experiments {

/// The options of one of the walking controllers: the chapter 3 ICP feedback controller
/// (`controller: {type: icp}`) or the chapter 2 MPC (`controller: {type: mpc}`).
using ControllerOptions = std::variant<wbc::IcpControllerOptions, mpc::MpcControllerOptions>;

/// Everything one closed-loop run needs, in memory, as typed values: a YAML config file maps
/// onto it once (load_closed_loop_config) and nothing is parsed again when it runs.
struct ClosedLoopConfig {
  std::string scenario = "unnamed";  ///< written as "scenario" in summary.json
  ControllerOptions controller;      ///< the ICP controller with its defaults unless set
  SimulatorKind simulator = SimulatorKind::reduced;
  /// The rigid-body simulator's options; set exactly when simulator is rigid_body (the
  /// reduced-order `sim` then keeps its defaults and is not used).
  std::optional<RigidBodySimOptions> rigid_body;
  /// The reduced-order description the walking controllers plan with. On the rigid body it is
  /// `reduced_model:` (default atlas) with the mass and CoM height of the URDF's initial state.
  dynamics::RobotDescription robot;
  dynamics::FootstepPlan plan;
  std::optional<reachability::Terrain> terrain;
  std::vector<sim::Push> pushes;
  sim::ReducedSimSettings sim;
  /// The walking controller's period (250 Hz), a whole multiple of sim.dt (reduced) or of the
  /// whole-body control period (rigid body). A standalone rigid-body run ticks its joint
  /// controller at this period (default there 1 kHz).
  double control_dt = 0.004;
  double latency = 0.0;      ///< simulated solve latency, rounded to sim steps [s]
  double settle_time = 1.0;  ///< simulated time after the plan's end [s]
  /// Throws std::invalid_argument ("FIELD: expected ..., got ...").
  void validate() const;
  /// "icp" or "mpc"; on the rigid body without a walking plan "none" or "pd_posture".
  std::string controller_type() const;
  /// True for a rigid-body run without a walking controller (a drop or a posture hold).
  bool standalone_rigid_body() const {
    return rigid_body && rigid_body->joint_controller != JointController::whole_body;
  }
  /// The ICP controller's options, or null when the controller is the MPC.
  wbc::IcpControllerOptions* icp() { return std::get_if<wbc::IcpControllerOptions>(&controller); }
  const wbc::IcpControllerOptions* icp() const {
    return std::get_if<wbc::IcpControllerOptions>(&controller);
  }
  /// The MPC's options, or null when the controller is the ICP one.
  mpc::MpcControllerOptions* mpc() { return std::get_if<mpc::MpcControllerOptions>(&controller); }
  const mpc::MpcControllerOptions* mpc() const {
    return std::get_if<mpc::MpcControllerOptions>(&controller);
  }
};

/// Reads a `fmpc sim` config (docs/closed_loop.md); paths (robot, plan) are relative to the
/// config file's folder, or to the repository's data/ through "data/...". Errors: ConfigError.
ClosedLoopConfig load_closed_loop_config(const std::string& path);
/// The same from text; `file` names it in errors and `base_dir` resolves relative paths.
ClosedLoopConfig parse_closed_loop_config(const std::string& text, const std::string& file,
                                          const std::string& base_dir);
/// The same from a parsed document (a sweep case: the base scenario with its parameters set).
ClosedLoopConfig parse_closed_loop_config(const YAML::Node& document, const std::string& file,
                                          const std::string& base_dir);

/// One step of summary.json: plan pose, the controller's last target, where it landed (x, y, yaw).
struct StepRecord {
  std::size_t index = 0;
  dynamics::Side side = dynamics::Side::left;
  Eigen::Vector3d nominal = Eigen::Vector3d::Zero();
  Eigen::Vector3d planned = Eigen::Vector3d::Zero();
  Eigen::Vector3d achieved = Eigen::Vector3d::Zero();
  bool landed = false;  ///< false: not reached before the end or the fall (planned/achieved NaN)
  /// Rigid-body runs, landed steps: the commanded touchdown time when the swing started, the
  /// commanded one when touchdown was detected (a speed-up or re-planned timing moves it), and
  /// the detection time (the sensed normal force above the detector's threshold for its hold
  /// time) [s]. Not written when empty.
  std::optional<double> lift_off_touchdown_s, commanded_touchdown_s, touchdown_s;
  /// Rigid-body runs, landed steps: the other (stance) leg's sensed knee angle at the tick of
  /// the detection [rad].
  std::optional<double> stance_knee_at_touchdown_rad;
};

/// The `wbc` object of a rigid-body walk's summary.json. The fields marked measured come from
/// steady_clock and change from run to run; everything else is simulated and reproducible.
struct WbcRunSummary {
  double qp_median_s = 0.0;       ///< measured: the whole-body QP solve, median over ticks
  double qp_p99_s = 0.0;          ///< measured
  double tick_median_s = 0.0;     ///< measured: a whole 1 kHz tick (estimate, WBC, torques)
  double real_time_factor = 0.0;  ///< measured: simulated / wall time of the whole run
  long ticks = 0;
  long qp_failed = 0;    ///< ticks neither the active set nor the IPM solved (held, damped)
  long qp_fallback = 0;  ///< ticks solved by the IPM fallback
  long torque_clamped_ticks = 0;
  double mean_stance_knee_angle_rad = 0.0;  ///< over the flat stance feet's ticks
  /// Share of the transfers' ticks (double support with a step still to come) with the
  /// trailing foot, the one that steps next, in toe-off. The standing before the first step's
  /// swing counts as a transfer, the final transfer and the settling after the last touchdown
  /// do not (no foot trails them).
  double toe_off_fraction = 0.0;
  /// ‖ξ − ξ_r‖ (x-y) over the walking controller's ticks of the whole run: the sensed DCM
  /// against the controller's DCM reference (the timeseries' dcm and dcm_ref columns).
  double dcm_tracking_rms_m = 0.0;
  double dcm_tracking_max_m = 0.0;
  double max_stance_slip_m = 0.0;
  double max_foothold_error_m = 0.0;  ///< max over landed steps of |achieved − planned| (x-y)
  double standing_base_height_m = 0.0;
  double min_base_height_m = 0.0;
};

/// summary.json of one run.
struct ClosedLoopSummary {
  std::string controller;
  std::string scenario;
  std::string simulator;   ///< "reduced" (reduced-order model) or "rigid_body"
  std::string omega_mode;  ///< the MPC's ω: "time_varying" or "constant" ("" for other controllers)
  bool fell = false;
  std::optional<double> fall_time_s;
  std::string fall_reason = "none";
  std::vector<StepRecord> steps;
  double max_step_adjustment_m = 0.0;  ///< max over landed steps of |achieved − nominal| (x-y)
  long solves = 0;
  long failed_solves = 0;
  double max_cmp_outside_support_m = 0.0;
  double simulated_time_s = 0.0;
  std::optional<WbcRunSummary> wbc;  ///< rigid-body walks only
};

/// The fields of summary.json that are measured (wall clock), not simulated: the ones a
/// bit-identity check of two runs leaves out, as "object.key".
const std::vector<std::string>& measured_summary_fields();

/// timeseries.csv: the standard columns then the extras, one row per control tick.
struct TimeSeries {
  std::vector<std::string> columns;
  std::vector<double> values;  ///< row-major, columns.size() per row
  std::size_t rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
};

/// The standard first columns of timeseries.csv (ARCHITECTURE.md).
const std::vector<std::string>& standard_columns();
/// The columns every runner writes after the standard ones (CoM velocity, push, contacts, feet,
/// steps completed), before its own and the controller's.
const std::vector<std::string>& runner_columns();
/// Appends one row of standard_columns() then runner_columns() for a tick: the observation, the
/// command's references, the CoP and CMP and the push force (x, y) to record.
void append_runner_row(std::vector<double>& row, const dynamics::WalkingObservation& obs,
                       const dynamics::WalkingCommand& cmd, const Eigen::Vector2d& cop,
                       const Eigen::Vector2d& cmp, const Eigen::Vector2d& push);

/// Measured wall-clock time of each controller tick (timings.json; never compared for identity).
struct Timings {
  std::vector<double> tick_seconds;
  std::vector<double> wbc_tick_seconds;  ///< rigid-body walks: each whole-body tick
  std::vector<double> qp_seconds;        ///< rigid-body walks: each whole-body QP solve
  double wall_seconds = 0.0;             ///< rigid-body walks: the whole run
};

/// Everything a run produced.
struct ClosedLoopResult {
  ClosedLoopSummary summary;
  TimeSeries timeseries;
  Timings timings;
};

/// What a run records beyond the summary.
struct RunOptions {
  bool record_timeseries = true;
  bool measure_timings = true;  ///< steady_clock around each tick; results never depend on it
};

/// The controller of a config: wbc::IcpWalkingController or mpc::MpcWalkingController, given
/// the config's terrain. Throws std::invalid_argument on invalid options.
std::unique_ptr<dynamics::WalkingController> make_controller(const ClosedLoopConfig& config);

/// Runs one case with the config's own controller and simulator.
ClosedLoopResult run_closed_loop(const ClosedLoopConfig& config, const RunOptions& options = {});
/// Runs one case with a given controller (the config's controller field only names it); the
/// rigid-body simulator goes to run_rigid_body (rigid_sim_run.hpp, docs/closed_loop.md).
ClosedLoopResult run_closed_loop(const ClosedLoopConfig& config,
                                 dynamics::WalkingController& controller,
                                 const RunOptions& options = {});
/// The summary only (no time series, no timings): for the sweep engine.
ClosedLoopSummary run_closed_loop_summary(const ClosedLoopConfig& config);

/// summary.json as JSON.
nlohmann::json summary_to_json(const ClosedLoopSummary& summary);
/// Writes summary.json, timeseries.csv and timings.json into `dir` (created if needed);
/// throws std::runtime_error when a file cannot be written.
void write_closed_loop(const ClosedLoopResult& result, const std::string& dir);

/// Start time of a push on the plan's timeline: "mid_swing" (the middle of step `step`'s swing),
/// "swing_start" or "transfer_start" of that step. Throws std::invalid_argument.
double push_start_time(const dynamics::FootstepPlan& plan, std::size_t step, const std::string& at);

/// Maximum recoverable push by bisection on the force magnitude.
struct PushSearch {
  double direction = 0.0;      ///< yaw of the force [rad] (0: forward, pi/2: left)
  std::size_t step_index = 2;  ///< the push starts at the middle of this step's swing
  double duration = 0.1;       ///< [s]
  double max_force = 3000.0;   ///< upper end of the bracket [N]
  double tolerance = 2.0;      ///< bracket width at the end [N]
  /// Forces checked below the bisection's result (bisection.hpp, BisectionVerify): 0 for the
  /// plain bisection; `verify_spacing` apart, the tolerance when 0.
  int verify_count = 0;
  double verify_spacing = 0.0;
};

/// Result of the bisection: `max_force_n` is the largest force below which every evaluated
/// force was recovered (itself included).
struct PushSearchResult {
  double max_force_n = 0.0;
  double min_failing_force_n = 0.0;  ///< smallest force known to fail (max_force when none did)
  int runs = 0;
  /// No evaluated force that fell lies below one that was recovered (always true without
  /// verification, which is the only way a lower failure can be found).
  bool monotone = true;
  double largest_recovered_force_n = 0.0;  ///< above min_failing_force_n when not monotone
  int verify_runs = 0;                     ///< runs of the verification forces
  double verified_from_n = 0.0;            ///< lowest verification force (0 when none)
  bool recovered_at_max = false;           ///< even the bracket's upper end was recovered
  bool fell_unpushed = false;  ///< the run without a push already fell (max_force_n = 0)
  double push_start_s = 0.0;
};

/// Bisection on the magnitude of a push of `search.duration` starting at the middle of the swing
/// of step `search.step_index` (the config's own pushes are replaced), to `search.tolerance`,
/// then checked on `search.verify_count` lower forces.
/// On the rigid body the horizontal force acts on the base (as a rigid-body config's `pushes:`)
/// and a run fails by the criteria of `fmpc sim` (fell, base height, tilt, stance slip).
PushSearchResult max_recoverable_push(const ClosedLoopConfig& config, const PushSearch& search);

}  // namespace fmpc::experiments
