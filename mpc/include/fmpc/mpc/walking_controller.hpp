#pragma once
/// @file walking_controller.hpp
/// The chapter 2 DCM MPC (RecedingHorizonController) as a dynamics::WalkingController for the
/// closed-loop runner (docs/closed_loop.md). Its options are read from a `fmpc sim` config by
/// experiments (docs/mpc.md lists the keys).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fmpc/dynamics/walking_controller.hpp"
#include "fmpc/mpc/receding_horizon.hpp"
#include "fmpc/mpc/support_hull.hpp"
#include "fmpc/reachability/terrain.hpp"

namespace fmpc::mpc {

/// Which ω the MPC uses: ω(t) of the plan's CoM height plan (2.11, the simulator's), or the
/// constant √(g / com_height) of the robot (the time-invariant DCM).
enum class OmegaMode { time_varying, constant };

/// "time_varying" or "constant".
std::string to_string(OmegaMode mode);

/// Options of the MPC controller beyond mpc::RecedingHorizonSettings.
struct MpcControllerOptions {
  RecedingHorizonSettings settings;
  /// Constrain each step to the terrain region under its nominal position (cinder blocks).
  bool terrain_regions = false;
  double region_margin = 0.0;  ///< ankle kept this far inside a region's edges [m]
  std::string export_cbf_dir;  ///< write every MIQCP as CBF into this folder ("" = off)
  OmegaMode omega_mode = OmegaMode::time_varying;
  /// CMP allowed outside the support polygon when the MPC's VRP leaves it (angular momentum,
  /// Figure 2.23) [m]; negative: the robot's `cmp_margin` (the ICP controllers' bound); 0: the
  /// CMP stays on the CoP.
  double cmp_margin = -1.0;

  /// Throws std::invalid_argument ("FIELD: expected ..., got ...").
  void validate() const;
};

/// The WalkingController around RecedingHorizonController.
class MpcWalkingController : public dynamics::WalkingController {
 public:
  /// `terrain` is needed only with `terrain_regions` (each step kept on the region under its
  /// nominal position); without it the option has no effect. Throws std::invalid_argument on
  /// invalid settings.
  explicit MpcWalkingController(MpcControllerOptions options,
                                std::optional<reachability::Terrain> terrain = std::nullopt);
  std::string name() const override { return "mpc"; }
  void reset(const dynamics::ControllerContext& context) override;
  dynamics::WalkingCommand tick(const dynamics::WalkingObservation& observation) override;
  /// Initial DCM of the last request (x, y), nodes of the last solve, its failed flag, and the
  /// VRP the tracking law asks for this tick (x, y), before it is split into CoP and CMP.
  std::vector<std::string> extra_columns() const override;
  /// Called with every problem solved (set before reset; kept across resets).
  void set_observer(RecedingHorizonController::SolveObserver observer);
  /// ω(t) of the current run (null before reset and with OmegaMode::constant).
  const dynamics::OmegaTrajectory* omega() const { return omega_.get(); }
  /// The CMP margin of the current run (the option resolved against the robot).
  double cmp_margin() const { return cmp_margin_; }
  /// The controller of the current run (null before reset).
  const RecedingHorizonController* controller() const { return controller_.get(); }
  const MpcControllerOptions& options() const { return options_; }

 private:
  MpcControllerOptions options_;
  std::optional<reachability::Terrain> terrain_;
  RecedingHorizonController::SolveObserver observer_;
  std::unique_ptr<dynamics::OmegaTrajectory> omega_;  // outlives controller_ (declared first)
  std::unique_ptr<RecedingHorizonController> controller_;
  dynamics::RobotDescription robot_;
  double cmp_margin_ = 0.0;
  FixedPolygon support_;  ///< the feet in contact this tick (rebuilt in place every tick)
  std::vector<dynamics::Phase> phases_;
  long cbf_count_ = 0;
};

}  // namespace fmpc::mpc
