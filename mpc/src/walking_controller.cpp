/// @file walking_controller.cpp
/// The chapter 2 DCM MPC as a closed-loop WalkingController (docs/closed_loop.md, docs/mpc.md).
#include "fmpc/mpc/walking_controller.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "fmpc/dynamics/com_height.hpp"
#include "fmpc/mpc/angular_momentum.hpp"

namespace fmpc::mpc {

std::string to_string(OmegaMode mode) {
  return mode == OmegaMode::constant ? "constant" : "time_varying";
}

void MpcControllerOptions::validate() const {
  settings.validate();
  if (!std::isfinite(cmp_margin))
    throw std::invalid_argument(
        "cmp_margin: expected a finite distance (negative: the robot's), "
        "got " +
        std::to_string(cmp_margin));
  if (!(region_margin >= 0.0) || !std::isfinite(region_margin))
    throw std::invalid_argument("region_margin: expected a finite distance >= 0, got " +
                                std::to_string(region_margin));
}

MpcWalkingController::MpcWalkingController(MpcControllerOptions options,
                                           std::optional<reachability::Terrain> terrain)
    : options_(std::move(options)), terrain_(std::move(terrain)) {
  options_.validate();
}

void MpcWalkingController::set_observer(RecedingHorizonController::SolveObserver observer) {
  observer_ = std::move(observer);
}

std::vector<std::string> MpcWalkingController::extra_columns() const {
  return {"mpc_dcm_initial_x", "mpc_dcm_initial_y", "mpc_nodes",
          "mpc_failed",        "mpc_vrp_x",         "mpc_vrp_y"};
}

void MpcWalkingController::reset(const dynamics::ControllerContext& context) {
  RecedingHorizonSettings s = options_.settings;
  if (options_.terrain_regions && terrain_) {
    // Each step stays on the region under its nominal position (free to move on it).
    for (std::size_t i = 0; i < context.plan.steps.size(); ++i) {
      const Eigen::Vector2d p = context.plan.steps[i].position.head<2>();
      const std::optional<int> r = terrain_->region_at(p);
      if (!r) continue;
      s.step_regions.push_back(
          {i, terrain_->regions()[static_cast<std::size_t>(*r)].footprint, options_.region_margin});
    }
  }
  controller_.reset();
  omega_.reset();
  if (options_.omega_mode == OmegaMode::time_varying) {
    // The same ω(t) as the reduced-order simulator integrates: the nominal plan's CoM height
    // plan over the terrain (2.11 backward from rest at the end, ERRATA 2.11).
    omega_ = std::make_unique<dynamics::OmegaTrajectory>(dynamics::plan_omega_trajectory(
        dynamics::ComHeightPlan::from_plan(context.plan, context.robot.com_height),
        context.plan.duration()));
  }
  robot_ = context.robot;
  cmp_margin_ = options_.cmp_margin >= 0.0 ? options_.cmp_margin : robot_.cmp_margin;
  controller_ =
      std::make_unique<RecedingHorizonController>(context.plan, context.robot, s, omega_.get());
  phases_ = dynamics::timeline(context.plan);
  cbf_count_ = 0;
  if (!options_.export_cbf_dir.empty())
    std::filesystem::create_directories(options_.export_cbf_dir);
  controller_->set_observer(
      [this](const MpcProblem& p, const MpcSolution& sol, const SolveRecord& rec) {
        if (!options_.export_cbf_dir.empty()) {
          char name[64];
          std::snprintf(name, sizeof(name), "mpc_%05ld.cbf", cbf_count_);
          export_cbf(p, (std::filesystem::path(options_.export_cbf_dir) / name).string());
        }
        ++cbf_count_;
        if (observer_) observer_(p, sol, rec);
      });
}

dynamics::WalkingCommand MpcWalkingController::tick(const dynamics::WalkingObservation& obs) {
  if (!controller_) throw std::invalid_argument("controller: expected reset() before tick()");
  const std::size_t before = controller_->records().size();
  const ControllerCommand c = controller_->update(obs.time, obs.com, obs.com_velocity);
  dynamics::WalkingCommand cmd;
  if (cmp_margin_ > 0.0) {
    // The CoP on the support, the CMP toward the VRP up to the margin (Figure 2.23, 2.15).
    // The support is a fixed-capacity hull of the sole corners in contact (no allocation).
    observed_support(robot_, obs, support_);
    const CopCmpSplit split = split_vrp(c.vrp, support_, cmp_margin_);
    cmd.cop = split.cop;
    cmd.cmp = split.cmp;
  } else {
    cmd.cop = c.vrp;  // the simulator clips the CoP to the support, and the CMP with it
    cmd.cmp = c.vrp;
  }
  cmd.dcm_ref = c.dcm_reference;
  cmd.vrp_ref = c.vrp_reference;
  const auto& recs = controller_->records();
  cmd.solved = recs.size() > before;
  cmd.solve_failed = cmd.solved && !recs.back().accepted;
  const dynamics::FootstepPlan& plan = controller_->plan();
  const std::size_t i = obs.steps_completed;
  if (i < plan.steps.size()) {
    cmd.step.active = true;
    cmd.step.index = i;
    cmd.step.side = plan.steps[i].side;
    cmd.step.target.position = plan.steps[i].position;
    cmd.step.target.yaw = plan.steps[i].yaw;
    for (const dynamics::Phase& ph : phases_) {
      if (ph.kind == dynamics::PhaseKind::swing && ph.step_index == i) {
        cmd.step.lift_off_time = ph.t_begin;
        cmd.step.touchdown_time = ph.t_end;
      }
    }
  }
  if (recs.empty()) {
    cmd.extras = {obs.dcm.x(), obs.dcm.y(), 0.0, 0.0, c.vrp.x(), c.vrp.y()};
  } else {
    const SolveRecord& r = recs.back();
    cmd.extras = {r.dcm_initial.x(),      r.dcm_initial.y(), static_cast<double>(r.nodes),
                  r.accepted ? 0.0 : 1.0, c.vrp.x(),         c.vrp.y()};
  }
  return cmd;
}

}  // namespace fmpc::mpc
