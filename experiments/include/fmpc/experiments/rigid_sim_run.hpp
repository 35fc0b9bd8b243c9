#pragma once
/// @file rigid_sim_run.hpp
/// Runs of the rigid-body simulator (`sim/rigid_sim.hpp`) on a URDF humanoid from a config file:
/// a passive drop, or standing under a joint PD posture hold (docs/rigid_sim.md). `fmpc sim
/// CONFIG.yaml --out DIR` comes here when the config's `simulator.type` is `rigid_body` and it
/// has no walking plan. Examples: data/sims/drop_atlas.yaml, data/sims/stand_atlas.yaml.

#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/sim_inputs.hpp"
#include "fmpc/sim/contact_terrain.hpp"
#include "fmpc/sim/rigid_sim.hpp"

namespace fmpc::experiments {

/// A rigid-body run read from YAML (every field has a default but the robot).
struct RigidSimRunConfig {
  std::string file;                ///< the config file (for messages)
  std::string scenario = "stand";  ///< written as "scenario" in summary.json
  std::string robot_urdf;          ///< resolved path of the URDF
  double duration = 2.0;           ///< simulated time [s]
  double control_dt = 0.001;       ///< control tick (1 kHz): PD update and CVODE restart [s]
  sim::RigidSimSettings sim;
  bool toe_contacts = false;     ///< add the toe points to the four sole corners of each foot
  TerrainConfig terrain_config;  ///< the `terrain:` block as read (sim_inputs.hpp)
  sim::ContactTerrain terrain = sim::ContactTerrain::flat();  ///< its solids
  /// Initial state: joint angles by name (others 0), base yaw-pitch-roll free (identity),
  /// lowest contact point `sole_clearance` above the ground (0: placed at the static
  /// penetration of its share of the weight), base linear velocity (world).
  std::map<std::string, double> posture;
  double sole_clearance = 0.0;
  /// Shift the posture so the CoM is over the centre of the sole corners (x): δ is added to
  /// every `*_leg_hpy` and subtracted from every `*_leg_aky` (feet stay parallel to the pelvis),
  /// δ found by bisection. A PD hold without a balance controller stands only so.
  bool center_com = false;
  Eigen::Vector3d base_xy_yaw = Eigen::Vector3d::Zero();  ///< x, y, yaw of the base
  Eigen::Vector3d base_velocity = Eigen::Vector3d::Zero();
  /// Controller: "none" (zero torques, a passive drop) or "pd_posture" (hold the initial
  /// posture: τ = kp (q_ref − q) − kd q̇ from the sensed joint states).
  std::string controller = "none";
  double kp = 0.0, kd = 0.0;
  /// Gains by joint-name substring (the longest match wins), e.g. {"_leg_": {3000, 60}}.
  std::map<std::string, std::pair<double, double>> gains;
  std::vector<sim::WrenchPush> pushes;
};

/// Reads a rigid-body run config; errors are ConfigError (file, line, key).
RigidSimRunConfig load_rigid_sim_config(const std::string& path);
RigidSimRunConfig parse_rigid_sim_config(const std::string& text, const std::string& file,
                                         const std::string& base_dir);
/// True when the YAML file is a standalone rigid-body run (simulator.type: rigid_body and no
/// walking plan); false for anything else, including unreadable files.
bool is_rigid_sim_config(const std::string& path);

/// What a run produced.
struct RigidSimRunResult {
  nlohmann::json summary;   ///< summary.json
  TimeSeries timeseries;    ///< standard columns (ARCHITECTURE.md) then rigid-body extras
  double wall_seconds = 0;  ///< measured (timings.json only; nothing simulated depends on it)
  double simulated_seconds = 0;
  sim::RigidSimCounters counters;
  sim::RigidSimStatus status = sim::RigidSimStatus::running;
};

/// Runs a config; `measure` times the run with steady_clock (for the real-time factor).
RigidSimRunResult run_rigid_sim(const RigidSimRunConfig& config, bool record = true);
/// Writes summary.json, timeseries.csv and timings.json into dir.
void write_rigid_sim(const RigidSimRunResult& result, const std::string& dir);
/// `fmpc sim CONFIG --out DIR` for rigid-body configs: runs, writes, prints the real-time
/// factor. Returns the exit code (0 ran, 2 bad config).
int run_rigid_sim_command(const std::string& config_path, const std::string& out_dir,
                          std::ostream& out, std::ostream& err);

/// The closed-loop hook (docs/closed_loop.md): walking controllers command CoP/CMP and steps,
/// which the rigid-body humanoid can only follow through a whole-body controller that does not
/// exist yet; this refuses the config with that reason (std::invalid_argument).
ClosedLoopResult run_rigid_body(const ClosedLoopConfig& config,
                                dynamics::WalkingController& controller, const RunOptions& options);

}  // namespace fmpc::experiments
