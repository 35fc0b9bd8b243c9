#pragma once
/// @file rigid_sim_run.hpp
/// Runs of the rigid-body simulator (`sim/rigid_sim.hpp`) on a URDF humanoid: a passive drop or
/// a joint PD posture hold (docs/rigid_sim.md; data/sims/drop_atlas.yaml, stand_atlas.yaml),
/// and the full stack, a walking controller driving the whole-body controller
/// (docs/closed_loop.md; data/sims/atlas_wbc_walk.yaml). The config is the one closed-loop
/// config (closed_loop.hpp) with its rigid_body options.

#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/sim_inputs.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "fmpc/sim/contact_terrain.hpp"
#include "fmpc/sim/rigid_sim.hpp"
#include "fmpc/sim/rigid_sim_humanoid.hpp"

namespace fmpc::experiments {

/// The initial state of a rigid-body run (RigidBodySimOptions: posture, centred CoM, base
/// pose and velocity, the feet on the ground).
struct RigidInitialState {
  Eigen::VectorXd q, v;
  double ground = 0.0;  ///< height of the surface under the base [m]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
};
/// Builds it with `robot`'s kinematics (whose state it changes). Throws std::invalid_argument
/// when center_com cannot centre the CoM.
RigidInitialState rigid_initial_state(const dynamics::Model& model, sim::HumanoidSystem& robot,
                                      const RigidBodySimOptions& options);

/// The config reader's rigid-body part (docs/rigid_sim.md): everything of `root` but `scenario`
/// into `config` (its rigid_body set), checked before any simulation; errors are ConfigError.
void read_rigid_body_config(YamlMap& root, const std::string& base_dir, ClosedLoopConfig& config);
/// `controller: {type: icp | mpc, ...}` of `root` into config.controller (ConfigError).
void read_walking_controller(YamlMap& root, ClosedLoopConfig& config);

/// What a run produced.
struct RigidSimRunResult {
  nlohmann::json summary;   ///< summary.json
  TimeSeries timeseries;    ///< standard columns (ARCHITECTURE.md) then rigid-body extras
  double wall_seconds = 0;  ///< measured (timings.json only; nothing simulated depends on it)
  double simulated_seconds = 0;
  sim::RigidSimCounters counters;
  sim::RigidSimStatus status = sim::RigidSimStatus::running;
};

/// Runs a standalone rigid-body config (config.standalone_rigid_body()); the run is timed with
/// steady_clock for the real-time factor. Throws std::invalid_argument for other configs.
RigidSimRunResult run_rigid_sim(const ClosedLoopConfig& config, bool record = true);
/// Writes summary.json, timeseries.csv and timings.json into dir.
void write_rigid_sim(const RigidSimRunResult& result, const std::string& dir);
/// `fmpc sim CONFIG --out DIR` for rigid-body configs: runs, writes, prints the real-time
/// factor. Returns the exit code (0 ran, 2 bad config).
int run_rigid_sim_command(const ClosedLoopConfig& config, const std::string& out_dir,
                          std::ostream& out, std::ostream& err);

/// The full stack on the rigid body (docs/closed_loop.md): the walking controller at its period
/// with the simulated latency, its command mapped to the whole-body controller's reference, the
/// WholeBodyController at wbc_dt, sim::RigidSim integrating the torques. The controller's
/// observation is estimated from the sensors only. Falls (base low or tilted, a stance foot
/// slipping) end the run with fell and a reason.
ClosedLoopResult run_rigid_body(const ClosedLoopConfig& config,
                                dynamics::WalkingController& controller, const RunOptions& options);

}  // namespace fmpc::experiments
