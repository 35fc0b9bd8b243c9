// The whole-body controller on the rigid-body simulator (semi-implicit mode, 1 kHz control):
// standing balance with an ICP feedback CMP, a push recovered without falling. The controller
// reads only the sensors (joint encoders, base pose and twist, foot wrenches).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

#include <Eigen/Geometry>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/dynamics/walking_controller.hpp"
#include "fmpc/reachability/terrain.hpp"
#include "fmpc/sim/contact_terrain.hpp"
#include "fmpc/sim/rigid_sim.hpp"
#include "fmpc/sim/rigid_sim_humanoid.hpp"
#include "fmpc/wbc/icp_controller.hpp"
#include "fmpc/wbc/whole_body_controller.hpp"
#include "wbc/wbc_test_util.hpp"

// The sensor reading as the controller's input, the same conversion the full-stack run uses
// (internal to experiments/, header-only).
#include "../../experiments/src/runs/wbc_sensing.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fs = fmpc::sim;
namespace fw = fmpc::wbc;

struct StandResult {
  bool fell = false;
  double min_base_height = 1e9;
  double final_icp_error = 0.0;
  double max_icp_error = 0.0;
  int failed_ticks = 0;
  int clamped_ticks = 0;
};

// The simulator of every run here: semi-implicit, the URDF's torque limits, a fall below 0.5 m
// or past 1 rad of tilt.
fs::RigidSimSettings sim_settings(const fd::Model& m) {
  fs::RigidSimSettings ss;
  ss.integrator = fs::RigidIntegrator::semi_implicit;
  // At 2e-4 s the regularized friction chatters under the WBC's stance forces (the feet creep
  // 1.5-3 cm and yaw 0.1 rad over four steps); 5e-5 s keeps the stance drift below 2 mm.
  ss.fixed_step = 5.0e-5;
  ss.torque_limit = m.effort_limit;
  ss.fall_height = 0.5;
  ss.fall_tilt = 1.0;
  return ss;
}

// Runs `duration` seconds of standing with an optional push; the ICP feedback law
// r_cmp = ξ_d + (1 + k)(ξ − ξ_d) drives the WBC's momentum task.
StandResult stand(const fd::Model& m, double duration, const fs::WrenchPush* push,
                  bool straight_legs) {
  const Eigen::VectorXd q0 = fw::testing::standing_q(m, 0.6);
  fs::HumanoidSystem system(m, fs::default_foot_contacts());
  const fs::RigidSimSettings ss = sim_settings(m);
  fs::RigidSim sim(system, fs::ContactTerrain::flat(0.0), ss);
  sim.reset(q0, Eigen::VectorXd::Zero(m.nv));
  if (push) sim.add_push(*push);

  fw::WholeBodyControllerSettings cs;
  cs.straight_legs = straight_legs;
  fw::WholeBodyController wbc(m, q0, cs);
  fd::Data d(m);
  fd::forward_kinematics(m, d, q0);
  const Eigen::Vector2d xi_d = 0.5 * (fd::frame_placement(m, d, m.frame_id("l_sole")).p.head<2>() +
                                      fd::frame_placement(m, d, m.frame_id("r_sole")).p.head<2>());
  const double com_height = fd::center_of_mass(m, d).z();
  const double base_height0 = q0[2];
  const double omega = std::sqrt(9.81 / com_height);
  const double k = 1.5;

  StandResult out;
  const double dt = 0.001;
  fw::WbcSensed s;
  fw::WbcReference ref;
  ref.omega = omega;
  ref.com_height = com_height;
  const int ticks = static_cast<int>(std::lround(duration / dt));
  for (int t = 0; t < ticks; ++t) {
    const fs::SensorReading r = sim.sense();
    fmpc::experiments::wbc_sensed_from_reading(m, r, s);
    // The ICP from the controller's own estimate of the CoM (previous tick's kinematics).
    const fw::WbcTickInfo& info = wbc.info();
    const Eigen::Vector2d xi = t == 0 ? xi_d : info.icp;
    ref.cmp = xi_d + (1.0 + k) * (xi - xi_d);
    ref.desired_icp = xi_d;
    const Eigen::VectorXd& tau = wbc.tick(s, ref);
    if (wbc.solution().status != fw::WbcStatus::solved) ++out.failed_ticks;
    if (wbc.solution().clamped_joints > 0) ++out.clamped_ticks;
    const double err = (wbc.info().icp - xi_d).norm();
    out.max_icp_error = std::max(out.max_icp_error, err);
    out.final_icp_error = err;
    if (sim.step(tau, dt) != fs::RigidSimStatus::running) {
      out.fell = true;
      break;
    }
    out.min_base_height = std::min(out.min_base_height, sim.q()[2] / base_height0);
  }
  return out;
}

// A gait's swing, transfer and final transfer durations [s].
fd::GaitTiming gait_timing(double swing, double transfer, double final_transfer) {
  fd::GaitTiming timing;
  timing.swing_time = swing;
  timing.transfer_time = transfer;
  timing.final_transfer_time = final_transfer;
  return timing;
}

struct WalkResult {
  bool fell = false;
  double fall_time = -1.0;
  double min_base_height = 1e9;
  std::size_t steps_landed = 0;
  double max_foothold_error = 0.0;
  int failed_ticks = 0;
  int toe_off_ticks = 0;
  double final_icp_error = 0.0;
  double max_stance_slip = 0.0;   ///< xy drift of a flat stance foot since it came down
  double mean_stance_knee = 0.0;  ///< mean knee angle of the legs in flat contact [rad]
  /// Share of the double-support ticks between two steps (after the first touchdown, before
  /// the last lift-off) with the trailing foot in toe-off.
  double toe_off_fraction = 0.0;
  double rms_icp_error = 0.0;  ///< RMS of ‖ξ − ξ_r‖ over the walk
  double max_icp_error = 0.0;
  int clamped_ticks = 0;
  /// Largest change of a commanded touchdown target within one swing (step adjustment) [m].
  double max_retarget = 0.0;
  /// Largest jump of the swing reference (position, velocity) across one tick's re-plan.
  double max_swing_position_jump = 0.0;
  double max_swing_velocity_jump = 0.0;
  /// Largest distance of an achieved foothold from its nominal (unadjusted) step [m].
  double max_step_adjustment = 0.0;
  double max_foothold_yaw_error = 0.0;  ///< |achieved − planned| foot yaw at touchdown [rad]
  double final_base_yaw = 0.0;          ///< pelvis yaw at the end [rad]
  /// Largest height error of an achieved foothold against its planned one [m].
  double max_foothold_height_error = 0.0;
  /// Largest force on the swing foot between 5% and 85% of its swing (it hit the terrain) [N].
  double max_swing_force = 0.0;
  double final_com_rise = 0.0;  ///< CoM height at the end minus at the start [m]
};

std::ostream& operator<<(std::ostream& os, const WalkResult& r) {
  os << "fell " << r.fell << " at " << r.fall_time << ", landed " << r.steps_landed
     << ", max foothold error " << r.max_foothold_error << ", min base " << r.min_base_height
     << ", failed " << r.failed_ticks << ", clamped " << r.clamped_ticks << ", max stance slip "
     << r.max_stance_slip << ", mean stance knee " << r.mean_stance_knee << ", toe-off fraction "
     << r.toe_off_fraction << ", ICP error rms " << r.rms_icp_error << " max " << r.max_icp_error
     << " final " << r.final_icp_error << ", max retarget " << r.max_retarget << ", swing jump "
     << r.max_swing_position_jump << " m " << r.max_swing_velocity_jump
     << " m/s, max step adjustment " << r.max_step_adjustment << ", max foothold yaw error "
     << r.max_foothold_yaw_error << ", max foothold height error " << r.max_foothold_height_error
     << ", final base yaw " << r.final_base_yaw << ", max swing force " << r.max_swing_force
     << ", CoM rise " << r.final_com_rise;
  return os;
}

/// A walking scenario: the plan, the terrain the simulator stands on, the controller settings.
struct WalkSetup {
  fd::FootstepPlan plan;
  fs::ContactTerrain terrain = fs::ContactTerrain::flat(0.0);
  fw::WholeBodyControllerSettings controller;
  double icp_gain = 1.5;  ///< k/ω of the hand-written ICP feedback
  double settle = 1.0;    ///< simulated time after the plan's end [s]
  std::vector<fs::WrenchPush> pushes;
  /// The balance layer (footholds, CMP, swing commands) through the closed-loop interface;
  /// without it the ICP planner's reference and the hand-written ICP feedback drive the WBC.
  fd::WalkingController* balance = nullptr;
};

// Walks a footstep plan: the ICP planner's reference, the ICP feedback
// r_cmp = ξ − ξ̇_r/ω + (k/ω)(ξ − ξ_r) and the steps' swing commands; a step counts as landed
// when the controller detects its touchdown from the foot force.
WalkResult walk(const fd::Model& m, const WalkSetup& setup) {
  const fd::FootstepPlan& plan = setup.plan;
  const Eigen::VectorXd q0 = fw::testing::standing_q(m, 0.6);
  fs::HumanoidSystem system(m, fs::default_foot_contacts());
  const fs::RigidSimSettings ss = sim_settings(m);
  fs::RigidSim sim(system, setup.terrain, ss);
  sim.reset(q0, Eigen::VectorXd::Zero(m.nv));
  for (const fs::WrenchPush& p : setup.pushes) sim.add_push(p);

  fd::Data d(m);
  fd::forward_kinematics(m, d, q0);
  const double com_height = fd::center_of_mass(m, d).z();
  const int sole_frame[2] = {m.frame_id("l_sole"), m.frame_id("r_sole")};
  const int toe_frame[2] = {m.frame_id("l_toe"), m.frame_id("r_toe")};
  const double omega = std::sqrt(9.81 / com_height);
  fd::IcpPlannerSettings ps;
  ps.omega = omega;
  ps.sole_center_x = 0.0425;  // middle of the sole, [-0.088, 0.173] about the ankle
  const fd::IcpPlanner planner(plan, ps, fd::center_of_mass(m, d).head<2>());
  const std::vector<fd::Phase> phases = fd::timeline(plan);

  fw::WholeBodyController wbc(m, q0, setup.controller);
  const double k = setup.icp_gain * omega;
  WalkResult out;
  fw::WbcSensed s;
  fw::WbcReference ref;
  ref.omega = omega;
  ref.com_height = com_height;
  const double dt = 0.001;
  std::array<Eigen::Vector2d, 2> anchor{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  std::array<bool, 2> anchored{false, false};
  double knee_sum = 0.0;
  long knee_count = 0;
  long ds_ticks = 0, ds_toe_ticks = 0;
  double icp_sq = 0.0;
  long icp_count = 0;
  fd::Data dd(m);
  auto foot_pose = [&](int f) {
    const fd::Transform X = fd::frame_placement(m, dd, sole_frame[f]);
    fd::FootPose pose;
    pose.position = X.p;
    pose.yaw = std::atan2(X.R(1, 0), X.R(0, 0));
    return pose;
  };
  fd::WalkingObservation obs;
  if (setup.balance) {
    fd::ControllerContext ctx;
    ctx.robot = fd::atlas_like();
    ctx.robot.com_height = com_height;
    ctx.plan = plan;
    ctx.control_dt = 0.001;
    ctx.initial.com = fd::center_of_mass(m, d);
    ctx.initial.dcm = ctx.initial.com;
    ctx.initial.omega = omega;
    setup.balance->reset(ctx);
  }
  double phase_start = 0.0;
  bool was_swinging = false;
  Eigen::Vector3d swing_target_start = Eigen::Vector3d::Zero();
  fd::StepCommand last_step;
  const int ticks = static_cast<int>(std::lround((plan.duration() + setup.settle) / dt));
  for (int t = 0; t < ticks; ++t) {
    const fs::SensorReading r = sim.sense();
    fmpc::experiments::wbc_sensed_from_reading(m, r, s);
    const fd::IcpSample ir = planner.sample(s.time);
    const Eigen::Vector2d xi = t == 0 ? ir.dcm : wbc.info().icp;
    fd::forward_kinematics(m, dd, s.q);
    // The CoM height plan of the bent-leg mode follows the flat feet (stairs).
    {
      double z = 0.0;
      int n = 0;
      for (int f = 0; f < 2; ++f) {
        if (t > 0 && wbc.info().contact[static_cast<std::size_t>(f)] != fw::ContactMode::flat)
          continue;
        z += foot_pose(f).position.z();
        ++n;
      }
      ref.com_height = com_height + z / std::max(n, 1);
    }
    Eigen::Vector2d dcm_ref = ir.dcm;
    ref.cmp = xi - ir.dcm_velocity / omega + (k / omega) * (xi - ir.dcm);
    ref.desired_icp = ir.dcm;
    ref.step = fd::StepCommand{};
    if (setup.balance) {
      // What the robot senses, in the closed-loop protocol's terms (the CoM from the previous
      // tick's kinematics, as the ICP above).
      const fw::WbcTickInfo& prev = wbc.info();
      obs.time = s.time;
      obs.com = t == 0 ? fd::center_of_mass(m, dd) : prev.com;
      obs.com_velocity = t == 0 ? Eigen::Vector3d::Zero() : prev.com_velocity;
      obs.dcm = obs.com + obs.com_velocity / omega;
      obs.omega = omega;
      obs.left_foot = foot_pose(0);
      obs.right_foot = foot_pose(1);
      obs.left_contact = prev.contact[0] != fw::ContactMode::none;
      obs.right_contact = prev.contact[1] != fw::ContactMode::none;
      obs.steps_completed = out.steps_landed;
      obs.in_swing = !obs.left_contact || !obs.right_contact;
      obs.swing_side = obs.left_contact ? fd::Side::right : fd::Side::left;
      obs.phase_start_time = phase_start;
      obs.cop = r.cop;
      obs.cmp = r.cop;
      const fd::WalkingCommand cmd = setup.balance->tick(obs);
      ref.cmp = cmd.cmp;
      ref.desired_icp = cmd.dcm_ref;
      dcm_ref = cmd.dcm_ref;
      ref.step = cmd.step;
    } else if (out.steps_landed < plan.steps.size()) {
      const std::size_t i = out.steps_landed;
      for (const fd::Phase& ph : phases) {
        if (ph.kind == fd::PhaseKind::swing && ph.step_index == i) {
          ref.step.active = true;
          ref.step.index = i;
          ref.step.side = plan.steps[i].side;
          ref.step.target.position = plan.steps[i].position;
          ref.step.target.yaw = plan.steps[i].yaw;
          ref.step.lift_off_time = ph.t_begin;
          ref.step.touchdown_time = ph.t_end;
        }
      }
    }
    // The swing reference before this tick's re-plan, at this tick's time.
    const bool had_swing = wbc.swing() != nullptr;
    const fw::SwingSample before = had_swing ? wbc.swing()->sample(s.time) : fw::SwingSample{};
    const Eigen::VectorXd& tau = wbc.tick(s, ref);
    const fw::WbcTickInfo& info = wbc.info();
    if (had_swing && wbc.swing()) {
      const fw::SwingSample after = wbc.swing()->sample(s.time);
      out.max_swing_position_jump =
          std::max(out.max_swing_position_jump, (after.position - before.position).norm());
      out.max_swing_velocity_jump =
          std::max(out.max_swing_velocity_jump, (after.velocity - before.velocity).norm());
    }
    const bool swinging = wbc.swing() != nullptr;
    if (swinging) {
      const double frac = wbc.swing()->fraction(s.time);
      const int f = info.contact[0] == fw::ContactMode::none ? 0 : 1;
      if (frac > 0.05 && frac < 0.85) {
        out.max_swing_force =
            std::max(out.max_swing_force, r.group_wrench[static_cast<std::size_t>(f)].force.norm());
      }
    }
    if (swinging && !was_swinging) {
      phase_start = s.time;
      swing_target_start = ref.step.target.position;
    }
    if (!swinging && was_swinging) phase_start = s.time;
    if (swinging && ref.step.active) {
      out.max_retarget = std::max(out.max_retarget,
                                  (ref.step.target.position - swing_target_start).head<2>().norm());
      last_step = ref.step;
    }
    was_swinging = swinging;
    if (wbc.solution().status != fw::WbcStatus::solved) ++out.failed_ticks;
    if (wbc.solution().clamped_joints > 0) ++out.clamped_ticks;
    for (int f = 0; f < 2; ++f) {
      out.toe_off_ticks += info.contact[static_cast<std::size_t>(f)] == fw::ContactMode::toe_off;
    }
    const bool double_support =
        info.contact[0] != fw::ContactMode::none && info.contact[1] != fw::ContactMode::none;
    if (double_support && out.steps_landed > 0 && out.steps_landed < plan.steps.size()) {
      ++ds_ticks;
      const std::size_t trailing = plan.steps[out.steps_landed].side == fd::Side::left ? 0 : 1;
      ds_toe_ticks += info.contact[trailing] == fw::ContactMode::toe_off;
    }
    // Stance slip: a flat foot's sole origin against where it was when it became flat.
    for (int f = 0; f < 2; ++f) {
      const std::size_t fi = static_cast<std::size_t>(f);
      const Eigen::Vector2d p =
          fd::frame_placement(m, dd, m.frame_id(f == 0 ? "l_sole" : "r_sole")).p.head<2>();
      if (info.contact[fi] != fw::ContactMode::flat) {
        anchored[fi] = false;
        continue;
      }
      knee_sum += s.q[7 + m.joint_index(f == 0 ? "l_leg_kny" : "r_leg_kny")];
      ++knee_count;
      if (!anchored[fi]) {
        anchor[fi] = p;
        anchored[fi] = true;
      }
      out.max_stance_slip = std::max(out.max_stance_slip, (p - anchor[fi]).norm());
    }
    if (info.touchdown) {
      // The achieved foothold against the planned one: the step's target as last commanded
      // (the nominal step without a balance layer that adjusts it).
      const fd::Step& st = plan.steps[out.steps_landed];
      const Eigen::Vector3d p = foot_pose(st.side == fd::Side::left ? 0 : 1).position;
      const Eigen::Vector3d planned = setup.balance ? last_step.target.position : st.position;
      out.max_foothold_error =
          std::max(out.max_foothold_error, (p.head<2>() - planned.head<2>()).norm());
      out.max_step_adjustment =
          std::max(out.max_step_adjustment, (p.head<2>() - st.position.head<2>()).norm());
      out.max_foothold_height_error =
          std::max(out.max_foothold_height_error, std::abs(p.z() - planned.z()));
      const double yaw = foot_pose(st.side == fd::Side::left ? 0 : 1).yaw;
      out.max_foothold_yaw_error =
          std::max(out.max_foothold_yaw_error,
                   std::abs(std::remainder(yaw - st.yaw, 2.0 * std::numbers::pi)));
      ++out.steps_landed;
    }
    const double icp_error = (info.icp - dcm_ref).norm();
    out.final_icp_error = icp_error;
    if (s.time <= plan.duration()) {
      icp_sq += icp_error * icp_error;
      ++icp_count;
      out.max_icp_error = std::max(out.max_icp_error, icp_error);
    }
    if (sim.step(tau, dt) != fs::RigidSimStatus::running) {
      out.fell = true;
      out.fall_time = sim.time();
      break;
    }
    // Base height above the mean ground height under the feet in contact (a flat foot's sole
    // origin, a toe-off foot's toe line), against the standing height.
    double support_z = 0.0;
    int in_contact = 0;
    for (int f = 0; f < 2; ++f) {
      const fw::ContactMode mode = info.contact[static_cast<std::size_t>(f)];
      if (mode == fw::ContactMode::none) continue;
      support_z += mode == fw::ContactMode::flat ? foot_pose(f).position.z()
                                                 : fd::frame_placement(m, dd, toe_frame[f]).p.z();
      ++in_contact;
    }
    if (in_contact > 0) {
      out.min_base_height =
          std::min(out.min_base_height, (sim.q()[2] - support_z / in_contact) / q0[2]);
    }
    out.final_com_rise = info.com.z() - com_height;
  }
  {
    const Eigen::Quaterniond o(sim.q()[3], sim.q()[4], sim.q()[5], sim.q()[6]);
    const Eigen::Matrix3d R = o.toRotationMatrix();
    out.final_base_yaw = std::atan2(R(1, 0), R(0, 0));
  }
  out.mean_stance_knee = knee_count > 0 ? knee_sum / static_cast<double>(knee_count) : 0.0;
  out.toe_off_fraction =
      ds_ticks > 0 ? static_cast<double>(ds_toe_ticks) / static_cast<double>(ds_ticks) : 0.0;
  out.rms_icp_error = icp_count > 0 ? std::sqrt(icp_sq / static_cast<double>(icp_count)) : 0.0;
  return out;
}

WalkResult walk(const fd::Model& m, const fd::FootstepPlan& plan, bool straight_legs) {
  WalkSetup setup;
  setup.plan = plan;
  setup.controller.straight_legs = straight_legs;
  return walk(m, setup);
}

class WbcSimTest : public fw::testing::AtlasModelTest {};

TEST_F(WbcSimTest, StandsStill) {
  const StandResult r = stand(*model_, 1.5, nullptr, false);
  std::cout << "stand: min base height " << r.min_base_height << ", final ICP error "
            << r.final_icp_error << ", failed " << r.failed_ticks << ", clamped " << r.clamped_ticks
            << "\n";
  EXPECT_FALSE(r.fell);
  EXPECT_GT(r.min_base_height, 0.8);
  EXPECT_LT(r.final_icp_error, 0.02);
  EXPECT_EQ(r.failed_ticks, 0);
}

TEST_F(WbcSimTest, RecoversALateralPushWhileStanding) {
  const fs::WrenchPush push =
      fs::WrenchPush::force_push(0.5, 0.1, 300.0, Eigen::Vector3d(0.0, 1.0, 0.0));
  const StandResult r = stand(*model_, 2.5, &push, false);
  std::cout << "push: min base height " << r.min_base_height << ", max ICP error "
            << r.max_icp_error << ", final " << r.final_icp_error << ", failed " << r.failed_ticks
            << "\n";
  EXPECT_FALSE(r.fell);
  EXPECT_GT(r.min_base_height, 0.8);
  EXPECT_GT(r.max_icp_error, 0.02);  // the push did move the ICP
  EXPECT_LT(r.final_icp_error, 0.02);
}

// No fall, every one of `steps` landed within 3 cm of its plan, the base above 0.8 m and no
// flat stance foot slipping `max_slip`.
void expect_landed_every_step(const WalkResult& r, std::size_t steps, double max_slip) {
  EXPECT_FALSE(r.fell) << "fell at " << r.fall_time;
  EXPECT_EQ(r.steps_landed, steps);
  EXPECT_LT(r.max_foothold_error, 0.03);
  EXPECT_GT(r.min_base_height, 0.8);
  EXPECT_LT(r.max_stance_slip, max_slip);
}

TEST_F(WbcSimTest, WeightShiftAndStepsInPlace) {
  const fd::FootstepPlan plan = fd::stepping_in_place(4, 0.178, gait_timing(0.7, 0.4, 0.6));
  const WalkResult r = walk(*model_, plan, false);
  std::cout << "in place: " << r << "\n";
  expect_landed_every_step(r, plan.steps.size(), 0.005);
}

TEST_F(WbcSimTest, WalksAFewStepsForward) {
  const fd::FootstepPlan plan = fd::straight_walking(4, 0.15, 0.178, gait_timing(0.7, 0.4, 0.6));
  const WalkResult r = walk(*model_, plan, false);
  std::cout << "forward: " << r << "\n";
  expect_landed_every_step(r, plan.steps.size(), 0.005);
}

// Straight legs (5.8 and the privileged configuration of 5.9-5.10 with the Figure 5.5 leg
// states): the same steps, the CoM height left to the null-space term.
TEST_F(WbcSimTest, WalksWithStraightLegs) {
  const fd::FootstepPlan plan = fd::straight_walking(4, 0.15, 0.178, gait_timing(0.7, 0.4, 0.6));
  const WalkResult r = walk(*model_, plan, true);
  const WalkResult bent = walk(*model_, plan, false);
  std::cout << "straight: " << r << " (bent run: mean stance knee " << bent.mean_stance_knee
            << ")\n";
  expect_landed_every_step(r, plan.steps.size(), 0.005);
  EXPECT_LT(r.mean_stance_knee, 0.6 * bent.mean_stance_knee);
}

// Issue 18's walk: ten 0.4 m steps at a 0.8 s step time (0.6 s swing, 0.2 s transfer; the
// dissertation's Atlas walked steps of about this length at 0.6-0.8 s per step).
fd::FootstepPlan long_fast_steps() {
  const fd::GaitTiming timing = gait_timing(0.6, 0.2, 0.6);
  return fd::straight_walking(10, 0.4, 0.178, timing);
}

// The walking criteria shared by the scenarios: no fall (base above 80% of its standing
// height), every step landed within 3 cm of its plan, no flat stance foot slipping 2 cm.
void expect_walked(const WalkResult& r, std::size_t steps) {
  expect_landed_every_step(r, steps, 0.02);
  EXPECT_EQ(r.failed_ticks, 0);
}

TEST_F(WbcSimTest, WalksLongFastStepsWithBentLegs) {
  const fd::FootstepPlan plan = long_fast_steps();
  const WalkResult r = walk(*model_, plan, false);
  std::cout << "long steps, bent: " << r << "\n";
  expect_walked(r, plan.steps.size());
}

// Straight legs (5.8, the privileged configuration 5.9-5.10 and the Figure 5.5 leg states)
// against the bent-leg run of the same plan: the knees at most half as bent, toe-off (5.5)
// emerging in at least half of the double support, the ICP tracked no worse than 20% beyond
// the bent run.
TEST_F(WbcSimTest, WalksLongFastStepsWithStraightLegsAndToeOff) {
  const fd::FootstepPlan plan = long_fast_steps();
  const WalkResult r = walk(*model_, plan, true);
  const WalkResult bent = walk(*model_, plan, false);
  std::cout << "long steps, straight: " << r << "\nlong steps, bent: " << bent << "\n";
  expect_walked(r, plan.steps.size());
  EXPECT_LE(r.mean_stance_knee, 0.5 * bent.mean_stance_knee);
  EXPECT_GE(r.toe_off_fraction, 0.5);
  EXPECT_LE(r.rms_icp_error, 1.2 * bent.rms_icp_error);
}

// A balance layer whose touchdown target of one step moves mid-swing: the inner controller's
// command with `offset` added to step `index`'s target from time `at` on.
class MovedTargetController final : public fd::WalkingController {
 public:
  MovedTargetController(std::unique_ptr<fd::WalkingController> inner, std::size_t index, double at,
                        const Eigen::Vector2d& offset)
      : inner_(std::move(inner)), index_(index), at_(at), offset_(offset) {}
  std::string name() const override { return "moved_target"; }
  void reset(const fd::ControllerContext& context) override { inner_->reset(context); }
  fd::WalkingCommand tick(const fd::WalkingObservation& observation) override {
    fd::WalkingCommand cmd = inner_->tick(observation);
    if (cmd.step.active && cmd.step.index == index_ && observation.time >= at_)
      cmd.step.target.position.head<2>() += offset_;
    return cmd;
  }

 private:
  std::unique_ptr<fd::WalkingController> inner_;
  std::size_t index_;
  double at_;
  Eigen::Vector2d offset_;
};

// Six 0.2 m steps at 0.6 s swing and 0.2 s transfer, for the re-targeting scenarios (the third
// step, left, swings over [1.8, 2.4] s).
fd::FootstepPlan six_steps() {
  const fd::GaitTiming timing = gait_timing(0.6, 0.2, 0.6);
  return fd::straight_walking(6, 0.2, 0.178, timing);
}

// A touchdown target that moves 8 cm outward halfway through the swing (the chapter 3 ICP
// controller, without its own step adjustment, drives the WBC; it replans its reference from
// the achieved foothold): the swing re-plans from its current reference state, so the
// reference has no jump, and the foot lands at the new target.
TEST_F(WbcSimTest, SwingFollowsATargetMovedMidSwing) {
  fw::IcpControllerOptions o;
  MovedTargetController balance(fw::make_icp_controller(o), 2, 2.1, Eigen::Vector2d(0.0, 0.08));
  WalkSetup setup;
  setup.plan = six_steps();
  setup.controller.straight_legs = true;
  setup.balance = &balance;
  const WalkResult r = walk(*model_, setup);
  std::cout << "moved target: " << r << "\n";
  expect_walked(r, setup.plan.steps.size());
  EXPECT_NEAR(r.max_retarget, 0.08, 1e-9);
  EXPECT_GT(r.max_step_adjustment, 0.06);  // the foot went to the moved target
  EXPECT_LT(r.max_swing_position_jump, 1e-4);
  EXPECT_LT(r.max_swing_velocity_jump, 1e-3);
}

// A 300 N lateral push for 0.1 s in the middle of a swing, toward the swing foot: the ICP
// feedback QP's step adjustment (3.14-3.29, simple model) moves the touchdown target during
// the swing and the WBC follows it; the robot recovers and walks on.
TEST_F(WbcSimTest, RecoversAMidSwingLateralPushByStepping) {
  fw::IcpControllerOptions o;
  o.step_adjustment = fw::StepAdjustmentMode::simple;
  const std::unique_ptr<fd::WalkingController> balance = fw::make_icp_controller(o);
  WalkSetup setup;
  setup.plan = six_steps();
  setup.controller.straight_legs = true;
  setup.balance = balance.get();
  setup.pushes.push_back(fs::WrenchPush::force_push(2.0, 0.1, 300.0, Eigen::Vector3d::UnitY()));
  const WalkResult r = walk(*model_, setup);
  std::cout << "mid-swing push: " << r << "\n";
  expect_walked(r, setup.plan.steps.size());
  EXPECT_GT(r.max_step_adjustment, 0.05);  // recovered by stepping out
  EXPECT_LT(r.max_swing_position_jump, 1e-4);
  EXPECT_LT(r.max_swing_velocity_jump, 1e-3);
}

// Turning 90 degrees in place over six steps (each foot turns 30 degrees per step; 0.6 s swing,
// 0.3 s transfer), straight legs, the pelvis yaw following the feet.
TEST_F(WbcSimTest, TurnsNinetyDegreesInPlaceOverSixSteps) {
  const fd::GaitTiming timing = gait_timing(0.6, 0.3, 0.6);
  WalkSetup setup;
  // The feet turn in pairs about the stance midpoint, the left (inner to a left turn) first:
  // both at 30, then 60, then 90 degrees, so the robot ends squared up at 90 degrees.
  setup.plan = fd::standing_stance(0.178);
  for (int k = 0; k < 6; ++k) {
    const double yaw = (k / 2 + 1) * std::numbers::pi / 6.0;
    const fd::Side side = k % 2 == 0 ? fd::Side::left : fd::Side::right;
    const double y = side == fd::Side::left ? 0.089 : -0.089;
    fd::Step st;
    st.side = side;
    st.position = Eigen::Vector3d(-std::sin(yaw) * y, std::cos(yaw) * y, 0.0);
    st.yaw = yaw;
    st.swing_time = timing.swing_time;
    st.transfer_time = timing.transfer_time;
    setup.plan.steps.push_back(st);
  }
  setup.plan.final_transfer_time = timing.final_transfer_time;
  setup.controller.straight_legs = true;
  setup.controller.pelvis_yaw_from_feet = true;
  const WalkResult r = walk(*model_, setup);
  std::cout << "turn: " << r << "\n";
  expect_walked(r, setup.plan.steps.size());
  EXPECT_LT(r.max_foothold_yaw_error, 0.05);
  EXPECT_NEAR(r.final_base_yaw, 0.5 * std::numbers::pi, 0.05);
}

// Up five 0.19685 m stairs (Figure 5.12) with straight legs, one stair per step pair (the
// leading foot up, the trailing one joining it), 0.8 s swing and 0.4 s transfer. Treads of
// 0.36 m, each foothold 2 cm behind the tread's middle, so that the toe has room to the next
// riser after the toe-off has rolled the ankle forward. The step-up swing lifts before it
// moves horizontally (the swing foot must not touch the terrain in flight), the CoM height
// follows the stairs through the privileged knees, and the trailing foot's toe-off may start
// wherever its CoP is (criterion 3 of 5.5.1 off: the trailing foot below carries little load).
TEST_F(WbcSimTest, ClimbsFiveStairs) {
  constexpr double kTread = 0.36;
  constexpr int kStairs = 5;
  fmpc::reachability::StairsSpec spec;
  spec.tread = kTread;
  spec.steps_up = kStairs;
  spec.steps_down = 0;
  spec.x_start = 0.0425 + 0.5 * kTread;  // the first foothold's sole centre mid-tread
  WalkSetup setup;
  setup.terrain = fs::ContactTerrain::stairs(spec);
  setup.plan = fd::standing_stance(0.178);
  for (int k = 1; k <= kStairs; ++k) {
    for (const fd::Side side : {fd::Side::left, fd::Side::right}) {
      fd::Step st;
      st.side = side;
      st.position = Eigen::Vector3d(k * kTread - 0.02, side == fd::Side::left ? 0.089 : -0.089,
                                    k * spec.rise);
      st.swing_time = 0.8;
      st.transfer_time = 0.4;
      setup.plan.steps.push_back(st);
    }
  }
  setup.plan.final_transfer_time = 0.6;
  setup.controller.straight_legs = true;
  setup.controller.toe_off.cop_toe_distance = 1.0;
  const WalkResult r = walk(*model_, setup);
  std::cout << "stairs: " << r << "\n";
  expect_walked(r, setup.plan.steps.size());
  EXPECT_LT(r.max_foothold_height_error, 0.01);
  EXPECT_LT(r.max_swing_force, 1.0);  // no swing foot touched a riser or an edge
  EXPECT_NEAR(r.final_com_rise, kStairs * spec.rise, 0.03);
}

// The cinder-block course of Figures 2.15-2.16 (tiers 0.4 m long: 0.075 m up, 0.075 m up,
// 0.15 m up, then 0.075, 0.075 and 0.15 m down to the ground), one tier per step pair, 0.8 s
// swing and 0.4 s transfer, straight legs. The footholds sit 3 cm behind the tier's middle on
// the way up (room to the next riser) and 3 cm ahead of it on the way down (room behind the
// heel to the edge left behind); a step down moves out over the edge before it descends.
TEST_F(WbcSimTest, WalksOverCinderBlocks) {
  fmpc::reachability::CinderBlockSpec spec;
  const double length = spec.block_length;
  spec.x_start = 0.0425 + 0.5 * length;  // the first foothold's sole centre mid-tier
  WalkSetup setup;
  setup.terrain = fs::ContactTerrain::cinder_blocks(spec);
  setup.plan = fd::standing_stance(0.178);
  double z = 0.0;
  for (std::size_t k = 1; k <= spec.height_changes.size(); ++k) {
    const double change = spec.height_changes[k - 1];
    z += change;
    for (const fd::Side side : {fd::Side::left, fd::Side::right}) {
      fd::Step st;
      st.side = side;
      st.position = Eigen::Vector3d(static_cast<double>(k) * length + (change > 0 ? -0.03 : 0.03),
                                    side == fd::Side::left ? 0.089 : -0.089, z);
      st.swing_time = 0.8;
      st.transfer_time = 0.4;
      setup.plan.steps.push_back(st);
    }
  }
  setup.plan.final_transfer_time = 0.6;
  setup.controller.straight_legs = true;
  setup.controller.toe_off.cop_toe_distance = 1.0;  // as on the stairs
  const WalkResult r = walk(*model_, setup);
  std::cout << "cinder blocks: " << r << "\n";
  expect_walked(r, setup.plan.steps.size());
  EXPECT_LT(r.max_foothold_height_error, 0.01);
  EXPECT_LT(r.max_swing_force, 1.0);  // no swing foot touched a riser or an edge
}

}  // namespace
