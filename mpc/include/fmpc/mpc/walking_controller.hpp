#pragma once
/// @file mpc_controller.hpp
/// The chapter 2 DCM MPC (mpc::RecedingHorizonController) as an experiments::WalkingController
/// for the closed-loop runner (docs/closed_loop.md), and the reading of its options from the
/// `controller:` mapping of a `fmpc sim` config (docs/mpc.md lists the keys).

#include <memory>
#include <string>

#include <yaml-cpp/yaml.h>

#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/mpc/receding_horizon.hpp"

namespace fmpc::experiments {

/// Options of the MPC controller beyond mpc::RecedingHorizonSettings.
struct MpcControllerOptions {
  mpc::RecedingHorizonSettings settings;
  /// Constrain each step to the terrain region under its nominal position (cinder blocks).
  bool terrain_regions = false;
  double region_margin = 0.0;  ///< ankle kept this far inside a region's edges [m]
  std::string export_cbf_dir;  ///< write every MIQCP as CBF into this folder ("" = off)
};

/// Reads the `controller:` mapping (keys: type, weights (table_2_1:N | table_2_2), q_xi, q_f,
/// q_v, q_fp, r_xi, r_f, r_theta, steps, dt, cop_inward_offset, yaw_segments, yaw_half_range,
/// solve_period, solve_latency, dcm_prediction, freeze_before_touchdown, kp, ki, node_limit,
/// warm_start, terrain_regions, region_margin, export_cbf). A null node gives the defaults
/// (Table 2.2). Errors: ConfigError naming file, line and key.
MpcControllerOptions parse_mpc_controller_options(const YAML::Node& node, const std::string& file);

/// The WalkingController around mpc::RecedingHorizonController.
class MpcWalkingController : public WalkingController {
 public:
  explicit MpcWalkingController(MpcControllerOptions options);
  std::string name() const override { return "mpc"; }
  void reset(const ControllerContext& context) override;
  dynamics::WalkingCommand tick(const dynamics::WalkingObservation& observation) override;
  /// predicted DCM of the last request (x, y), nodes of the last solve, step adjustment.
  std::vector<std::string> extra_columns() const override;
  /// Called with every problem solved (set before reset; kept across resets).
  void set_observer(mpc::RecedingHorizonController::SolveObserver observer);
  /// The controller of the current run (null before reset).
  const mpc::RecedingHorizonController* controller() const { return controller_.get(); }
  const MpcControllerOptions& options() const { return options_; }

 private:
  MpcControllerOptions options_;
  mpc::RecedingHorizonController::SolveObserver observer_;
  std::unique_ptr<mpc::RecedingHorizonController> controller_;
  std::vector<dynamics::Phase> phases_;
  long cbf_count_ = 0;
};

/// The factory make_controller (closed_loop.cpp) calls for `controller: mpc`.
std::unique_ptr<WalkingController> make_mpc_controller(const ClosedLoopConfig& config);

}  // namespace fmpc::experiments
