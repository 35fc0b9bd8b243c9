#pragma once
/// @file sim_inputs.hpp
/// What a run gives its simulator besides the robot, as a config file states it: the terrain and
/// the pushes. One schema and one reader serve both simulators (the reduced-order one of
/// `sim/reduced_sim.hpp` and the rigid-body one of `sim/rigid_sim.hpp`), so that a `terrain:` or
/// `pushes:` block means the same in every `fmpc sim` config (docs/closed_loop.md,
/// docs/rigid_sim.md). Each simulator then takes its own form of the same values.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "fmpc/reachability/terrain.hpp"
#include "fmpc/sim/contact_terrain.hpp"
#include "fmpc/sim/reduced_sim.hpp"
#include "fmpc/sim/rigid_sim.hpp"

namespace fmpc::experiments {

/// Which simulator a run uses: the reduced-order model (horizontal forces on the CoM, footholds
/// as regions) or the rigid body (forces and torques on the base, contact with solids).
enum class SimulatorKind { reduced, rigid_body };
/// "reduced" or "rigid_body".
std::string to_string(SimulatorKind kind);

/// `terrain: {type: flat | stairs | cinder_blocks, ...}`.
struct TerrainConfig {
  std::string type = "flat";
  /// Flat ground: its height, and the rectangle a footstep planner may use.
  double z = 0.0;
  double x_min = -2.0, x_max = 10.0, y_min = -2.0, y_max = 2.0;
  reachability::StairsSpec stairs;
  reachability::CinderBlockSpec blocks;
  /// The footholds of a footstep planner (the regions of reachability/terrain.hpp).
  reachability::Terrain footholds() const;
  /// The solids the rigid-body contacts touch (flat ground is a half-space without bounds).
  sim::ContactTerrain solids() const;
};

/// Reads the `terrain` mapping of `root` (which must have it) and checks that the form the
/// simulator takes (footholds for the reduced-order one, solids for the rigid body) can be
/// built; errors are ConfigError.
TerrainConfig read_terrain(YamlMap& root, SimulatorKind simulator);

/// One element of `pushes:`: a force (and on the rigid body a torque) over
/// [start, start + duration). The start is a time, or `{step: i, at: mid_swing | swing_start |
/// transfer_start, offset: dt}` on the plan's timeline; the force is `force: [fx, fy]` or
/// `[fx, fy, fz]`, or `magnitude` along `direction_deg` (a yaw, horizontal) or `direction` (a
/// 3-vector).
struct PushConfig {
  double start = 0.0;
  double duration = 0.1;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  /// The reduced-order simulator's form (the horizontal force).
  sim::Push reduced() const;
  /// The rigid-body simulator's form.
  sim::WrenchPush wrench() const;
};

/// Reads the `pushes` sequence of `root` (none when absent). `plan` resolves step-relative
/// starts (nullptr: a run without a plan, where only `start:` times are accepted). For the
/// reduced-order simulator, torques and vertical forces are refused at their line.
std::vector<PushConfig> read_pushes(YamlMap& root, const dynamics::FootstepPlan* plan,
                                    SimulatorKind simulator);

}  // namespace fmpc::experiments
