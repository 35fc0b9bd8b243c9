#pragma once
/// @file rigid_body_options.hpp
/// The rigid-body simulator's part of a closed-loop config (`simulator: {type: rigid_body}`), as
/// typed values: the URDF robot, the integrator, the contacts, the initial state, the standalone
/// joint controllers (a passive drop, a PD posture hold) and, for a walking controller, the
/// whole-body controller's settings. load_closed_loop_config reads it once, with line numbers;
/// docs/rigid_sim.md and docs/closed_loop.md give the schema.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "fmpc/experiments/sim_inputs.hpp"
#include "fmpc/sim/contact_terrain.hpp"
#include "fmpc/sim/rigid_sim.hpp"
#include "fmpc/wbc/whole_body_controller.hpp"

namespace fmpc::experiments {

/// What drives the joints of a rigid-body run.
enum class JointController {
  none,        ///< zero torques (a passive drop)
  pd_posture,  ///< τ = kp (q_ref − q) − kd q̇ about the initial posture, from the sensed joints
  whole_body,  ///< a walking controller (`controller: icp | mpc`) through the whole-body QP
};
/// "none", "pd_posture" or "whole_body".
std::string to_string(JointController controller);

/// The rigid-body simulator and what runs on it.
struct RigidBodySimOptions {
  std::string robot_urdf;  ///< resolved path of the URDF
  /// Simulated time of a standalone run (none, pd_posture) [s]; a walking run lasts the plan's
  /// duration plus the settle time.
  double duration = 2.0;
  sim::RigidSimSettings sim;
  bool toe_contacts = false;     ///< add the toe points to the four sole corners of each foot
  TerrainConfig terrain_config;  ///< the `terrain:` block as read (sim_inputs.hpp)
  sim::ContactTerrain terrain = sim::ContactTerrain::flat();  ///< its solids
  /// Initial state: joint angles by name (others 0), base upright at base_xy_yaw, the lowest
  /// contact point `sole_clearance` above the ground (0: at the static penetration of its share
  /// of the weight), base linear velocity (world).
  std::map<std::string, double> posture;
  double sole_clearance = 0.0;
  /// Shift the posture so the CoM is over the centre of the sole corners (x): δ is added to
  /// every `*_leg_hpy` and subtracted from every `*_leg_aky`, δ found by bisection.
  bool center_com = false;
  Eigen::Vector3d base_xy_yaw = Eigen::Vector3d::Zero();  ///< x, y, yaw of the base
  Eigen::Vector3d base_velocity = Eigen::Vector3d::Zero();
  JointController joint_controller = JointController::none;
  /// pd_posture: default gains and gains by joint-name substring (the longest match wins).
  double kp = 0.0, kd = 0.0;
  std::map<std::string, std::pair<double, double>> gains;
  std::vector<sim::WrenchPush> pushes;

  // Walking (joint_controller == whole_body).
  wbc::WholeBodyControllerSettings wbc;
  double wbc_dt = 0.001;       ///< whole-body control period (1 kHz) [s]
  double swing_height = -1.0;  ///< swing apex above the start [m]; < 0: the WBC's
  /// The swing target the WBC is given stops following the walking controller's re-planned
  /// foothold this long before the touchdown time [s] (0: it follows to the end). A step
  /// adjustment's gain grows as the touchdown nears, and the rigid foot has to reach the target.
  double swing_target_freeze = 0.0;
  double fall_height_fraction = 0.8;  ///< fell: base below this share of its standing height
  bool fall_height_given = false;     ///< `fall.base_height` set an absolute height instead
  double max_stance_slip = 0.02;      ///< fell: a flat stance foot moved this far [m]
  /// Standing CoM height above the ground of the initial state [m] (set by the reader).
  double standing_com_height = 0.0;
};

}  // namespace fmpc::experiments
