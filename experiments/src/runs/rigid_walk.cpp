// The full stack in closed loop (docs/closed_loop.md, "The rigid body"): a walking controller
// (the chapter 2 MPC or the chapter 3 ICP feedback) at its period, its command mapped to the
// chapter 5 whole-body controller's reference, the WholeBodyController at 1 kHz, and
// sim::RigidSim integrating the joint torques. Everything the controllers see is estimated
// from sim.sense() (joint encoders, base pose and twist, foot wrenches) with the model's
// kinematics; nothing is read from the simulator's state.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/experiments/rigid_sim_run.hpp"
#include "fmpc/sim/rigid_sim_humanoid.hpp"
#include "fmpc/wbc/whole_body_controller.hpp"
#include "runs/walking_loop.hpp"
#include "runs/wbc_sensing.hpp"

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;
using Clock = std::chrono::steady_clock;
using dynamics::Side;

constexpr std::array<Side, 2> kSides{Side::left, Side::right};
constexpr std::array<const char*, 2> kSoles{"l_sole", "r_sole"};
constexpr std::array<const char*, 2> kKnees{"l_leg_kny", "r_leg_kny"};

double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double quantile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return order_statistic(v, p);
}

// The whole body's columns after the runner's (runner_columns()). Leg states and contact modes
// are the enums' indices (docs/closed_loop.md).
const std::vector<std::string> kRigidExtras = {"cmp_force_x",
                                               "cmp_force_y",
                                               "base_x",
                                               "base_y",
                                               "base_z",
                                               "base_tilt",
                                               "left_knee",
                                               "right_knee",
                                               "left_fx",
                                               "left_fy",
                                               "left_fz",
                                               "left_tx",
                                               "left_ty",
                                               "left_tz",
                                               "right_fx",
                                               "right_fy",
                                               "right_fz",
                                               "right_tx",
                                               "right_ty",
                                               "right_tz",
                                               "left_leg_state",
                                               "right_leg_state",
                                               "left_contact_mode",
                                               "right_contact_mode",
                                               "qp_status",
                                               "clamped_joints"};

// What the walking controller knows of the gait: the steps landed and the swing in progress,
// from the whole-body controller's contact modes (its touchdown detector reads the foot force).
struct GaitState {
  std::size_t steps_completed = 0;
  bool in_swing = false;
  Side swing_side = Side::left;
  std::size_t swing_step = 0;
  double phase_start_time = 0.0;
  std::array<wbc::ContactMode, 2> contact{wbc::ContactMode::flat, wbc::ContactMode::flat};
};

// The observation of 2.2 from the sensed state: CoM and its velocity from the model, the DCM
// with the reduced model's ω, the soles' poses, the sensed CoP.
fd::WalkingObservation observe(const fd::Model& m, fd::Data& d, const wbc::WbcSensed& s,
                               const sim::SensorReading& r, const GaitState& g, double omega,
                               const Eigen::Vector2d& applied_cmp,
                               const std::array<int, 2>& soles) {
  fd::centroidal_momentum(m, d, s.q, s.v);
  fd::WalkingObservation o;
  o.time = s.time;
  o.com = d.com;
  o.com_velocity = d.vcom;
  o.omega = omega;
  o.dcm = d.com + d.vcom / omega;
  for (std::size_t f = 0; f < 2; ++f) {
    const fd::Transform X = fd::frame_placement(m, d, soles[f]);
    fd::FootPose& p = f == 0 ? o.left_foot : o.right_foot;
    p.position = X.p;
    p.yaw = yaw_of(X.R);
  }
  o.left_contact = g.contact[0] != wbc::ContactMode::none;
  o.right_contact = g.contact[1] != wbc::ContactMode::none;
  o.steps_completed = g.steps_completed;
  o.in_swing = g.in_swing;
  o.swing_side = g.swing_side;
  o.phase_start_time = g.phase_start_time;
  o.cop = r.cop;
  o.cmp = applied_cmp;  // the CMP the whole-body controller was given over the last tick
  return o;
}

// The CMP of the sensed ground force: where its line through the CoM meets the ground. The
// regularized friction chatters at the integrator's step, so sampled at a tick its horizontal
// part is noisy (the normal forces, and so the CoP, are not).
Eigen::Vector2d force_cmp(const sim::SensorReading& r, const Eigen::Vector3d& com, double ground) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const sim::Wrench& w : r.group_wrench) f += w.force;
  if (!(f.z() > 1e-6)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return com.head<2>() - (com.z() - ground) / f.z() * f.head<2>();
}

// The base's tilt: the angle between its z axis and the world's.
double tilt(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d z = q.normalized().toRotationMatrix().col(2);
  return std::acos(std::clamp(z.z(), -1.0, 1.0));
}

Eigen::Vector3d push_force(const std::vector<sim::WrenchPush>& pushes, double t) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const sim::WrenchPush& p : pushes)
    if (t >= p.start && t < p.start + p.duration) f += p.force;
  return f;
}

}  // namespace

ClosedLoopResult run_rigid_body(const ClosedLoopConfig& config,
                                dynamics::WalkingController& controller,
                                const RunOptions& options) {
  if (!config.rigid_body || config.standalone_rigid_body())
    throw std::invalid_argument(
        "controller: expected a walking controller (icp or mpc) with a plan for the full stack, "
        "got " +
        config.controller_type());
  config.validate();
  const RigidBodySimOptions& o = *config.rigid_body;
  const fd::Model model = fd::load_urdf(o.robot_urdf);
  sim::HumanoidSystem robot(model, sim::default_foot_contacts(o.toe_contacts));
  const RigidInitialState init = rigid_initial_state(model, robot, o);
  const double standing = init.q[2] - init.ground;  // base height above the ground
  sim::RigidSimSettings ss = o.sim;
  if (!o.fall_height_given) ss.fall_height = init.ground + o.fall_height_fraction * standing;
  sim::RigidSim simulator(robot, o.terrain, ss);
  for (const sim::WrenchPush& p : o.pushes) simulator.add_push(p);
  simulator.reset(init.q, init.v);

  wbc::WholeBodyController wbc(model, init.q, o.wbc);
  const std::array<int, 2> soles = {model.frame_id(kSoles[0]), model.frame_id(kSoles[1])};
  const std::array<int, 2> knees = {model.joint_index(kKnees[0]), model.joint_index(kKnees[1])};
  const double omega = std::sqrt(fd::kGravity / config.robot.com_height);
  fd::Data est(model);
  wbc::WbcSensed sensed;
  GaitState gait;

  sim::SensorReading reading = simulator.sense();
  wbc_sensed_from_reading(model, reading, sensed);
  const dynamics::ControllerContext ctx = reset_walking_controller(
      config, controller,
      observe(model, est, sensed, reading, gait, omega, init.com.head<2>(), soles));
  wbc.reset(reading.t);
  const double sole_z0 =
      0.5 * (ctx.initial.left_foot.position.z() + ctx.initial.right_foot.position.z());

  const double dt = o.wbc_dt;
  const long per_tick = std::lround(config.control_dt / dt);
  const long delay = std::lround(config.latency / dt);
  const long total = std::lround((config.plan.duration() + config.settle_time) / dt);

  ClosedLoopResult res =
      start_walking_result(config, controller, options, "rigid_body", kRigidExtras);
  ClosedLoopSummary& s = res.summary;
  s.max_cmp_outside_support_m = std::numeric_limits<double>::quiet_NaN();  // not measured here
  WbcRunSummary w;
  w.standing_base_height_m = standing;
  w.min_base_height_m = standing;
  const std::size_t extras = controller.extra_columns().size();
  const std::size_t wbc_col = standard_columns().size() + runner_columns().size();

  const std::size_t n = config.plan.steps.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> planned(n, Eigen::Vector3d::Constant(nan));
  std::vector<Eigen::Vector3d> achieved(n, Eigen::Vector3d::Constant(nan));
  std::vector<bool> landed(n, false);
  // Per step: commanded touchdown at lift-off and at detection, detection time and the stance knee
  // there (summary.json).
  std::vector<double> lift_off_touchdown(n, nan), commanded_touchdown(n, nan), touchdown(n, nan),
      stance_knee_at_touchdown(n, nan);

  DelayedCommands commands(ctx.initial);
  wbc::WbcReference ref;
  ref.omega = omega;
  ref.swing_height = o.swing_height;
  double com_z_ref = init.com.z();
  double pelvis_yaw = 0.5 * (ctx.initial.left_foot.yaw + ctx.initial.right_foot.yaw);

  std::array<Eigen::Vector2d, 2> anchor{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  std::array<bool, 2> anchored{false, false};
  double knee_sum = 0.0;
  long knee_count = 0, double_support = 0, toe_off = 0;
  double dcm_sq = 0.0;
  long dcm_count = 0;
  std::string fall_reason;
  const auto run_start = Clock::now();

  for (long k = 0; k <= total; ++k) {
    const auto tick_start = Clock::now();
    if (k > 0) {
      reading = simulator.sense();
      wbc_sensed_from_reading(model, reading, sensed);
    }
    std::size_t row = 0;
    bool recorded = false;
    if (k % per_tick == 0) {
      const fd::WalkingObservation obs =
          observe(model, est, sensed, reading, gait, omega, commands.current().cmp, soles);
      dynamics::WalkingCommand cmd = tick_walking_controller(controller, obs, options, extras, res);
      // The references that follow the feet: the CoM height over the stance soles (bent legs)
      // and the pelvis yaw between the feet.
      double z_sum = 0.0;
      int z_count = 0;
      for (std::size_t f = 0; f < 2; ++f) {
        if (gait.contact[f] != wbc::ContactMode::flat) continue;
        z_sum += (f == 0 ? obs.left_foot : obs.right_foot).position.z();
        ++z_count;
      }
      if (z_count > 0) com_z_ref = init.com.z() + z_sum / z_count - sole_z0;
      const double dyaw =
          std::remainder(obs.right_foot.yaw - obs.left_foot.yaw, 2.0 * std::numbers::pi);
      pelvis_yaw = obs.left_foot.yaw + 0.5 * dyaw;
      // The DCM tracking error of the run (what the timeseries' dcm and dcm_ref columns give).
      const double dcm_err = (obs.dcm.head<2>() - cmd.dcm_ref).norm();
      if (std::isfinite(dcm_err)) {
        dcm_sq += dcm_err * dcm_err;
        ++dcm_count;
        w.dcm_tracking_max_m = std::max(w.dcm_tracking_max_m, dcm_err);
      }
      if (options.record_timeseries) {
        recorded = true;
        // The whole body's columns are filled in after its tick.
        row = append_walking_row(res.timeseries, obs, cmd, obs.cop, obs.cmp,
                                 push_force(o.pushes, obs.time).head<2>(), kRigidExtras.size(),
                                 extras);
      }
      commands.send(k, delay, std::move(cmd));
    }
    const dynamics::WalkingCommand& current = commands.at(k);

    // WalkingCommand -> WbcReference: the CMP of the ICP dynamics, the swing, the references.
    ref.cmp = current.cmp;
    ref.com_height = com_z_ref;
    ref.pelvis_yaw = pelvis_yaw;
    // The swing target, held over the last swing_target_freeze before its touchdown time.
    const bool frozen = gait.in_swing && current.step.active &&
                        current.step.index == ref.step.index && ref.step.active &&
                        sensed.time >= current.step.touchdown_time - o.swing_target_freeze &&
                        o.swing_target_freeze > 0.0;
    const dynamics::FootPose held = ref.step.target;
    ref.step = current.step;
    if (frozen) ref.step.target = held;
    ref.desired_icp = current.dcm_ref;
    const Eigen::VectorXd& tau = wbc.tick(sensed, ref);
    const wbc::WbcSolution& sol = wbc.solution();
    const wbc::WbcTickInfo& info = wbc.info();
    if (options.measure_timings) {
      res.timings.qp_seconds.push_back(wbc.last_qp_seconds());
      res.timings.wbc_tick_seconds.push_back(seconds_since(tick_start));
    }
    ++w.ticks;
    if (sol.status == wbc::WbcStatus::held || sol.status == wbc::WbcStatus::damped) ++w.qp_failed;
    if (sol.status == wbc::WbcStatus::solved_fallback) ++w.qp_fallback;
    if (sol.clamped_joints > 0) ++w.torque_clamped_ticks;

    // Gait events from the whole-body controller's contact modes.
    const fd::Data& wd = wbc.qp().data();
    for (std::size_t f = 0; f < 2; ++f) {
      const wbc::ContactMode before = gait.contact[f];
      const wbc::ContactMode now = info.contact[f];
      if (before != wbc::ContactMode::none && now == wbc::ContactMode::none) {
        gait.in_swing = true;
        gait.swing_side = kSides[f];
        gait.swing_step = ref.step.index;
        gait.phase_start_time = sensed.time;
        if (ref.step.index < n) lift_off_touchdown[ref.step.index] = ref.step.touchdown_time;
      }
      gait.contact[f] = now;
    }
    if (info.touchdown && gait.in_swing) {
      const std::size_t f = gait.swing_side == Side::left ? 0 : 1;
      const std::size_t i = gait.swing_step;
      if (i < n) {
        const fd::Transform X = fd::frame_placement(model, wd, soles[f]);
        landed[i] = true;
        touchdown[i] = sensed.time;
        if (ref.step.active && ref.step.index == i)
          commanded_touchdown[i] = ref.step.touchdown_time;
        achieved[i] = Eigen::Vector3d(X.p.x(), X.p.y(), yaw_of(X.R));
        stance_knee_at_touchdown[i] = sensed.q[7 + knees[1 - f]];
        planned[i] = Eigen::Vector3d(ref.step.target.position.x(), ref.step.target.position.y(),
                                     ref.step.target.yaw);
        w.max_foothold_error_m =
            std::max(w.max_foothold_error_m, (achieved[i] - planned[i]).head<2>().norm());
      }
      gait.in_swing = false;
      gait.steps_completed = std::max(gait.steps_completed, i + 1);
      gait.phase_start_time = sensed.time;
    }
    // Stance feet: slip against where they came down, knee angles. Toe-off in the transfers:
    // double support while a step is still to come, its foot the trailing one (the final
    // transfer and the settling have no trailing foot and are not counted).
    const bool both_down =
        gait.contact[0] != wbc::ContactMode::none && gait.contact[1] != wbc::ContactMode::none;
    if (both_down && gait.steps_completed < n) {
      ++double_support;
      const Side trailing = config.plan.steps[gait.steps_completed].side;
      if (gait.contact[trailing == Side::left ? 0 : 1] == wbc::ContactMode::toe_off) ++toe_off;
    }
    for (std::size_t f = 0; f < 2; ++f) {
      if (gait.contact[f] != wbc::ContactMode::flat) {
        anchored[f] = false;
        continue;
      }
      knee_sum += sensed.q[7 + knees[f]];
      ++knee_count;
      const Eigen::Vector2d p = fd::frame_placement(model, wd, soles[f]).p.head<2>();
      if (!anchored[f]) {
        anchor[f] = p;
        anchored[f] = true;
      }
      w.max_stance_slip_m = std::max(w.max_stance_slip_m, (p - anchor[f]).norm());
    }
    if (recorded) {
      // The CMP the whole-body controller is given from this tick on (as the reduced-order
      // runner writes the applied one).
      res.timeseries.values[row + 12] = current.cmp.x();
      res.timeseries.values[row + 13] = current.cmp.y();
      double* v = &res.timeseries.values[row + wbc_col];
      const Eigen::Quaterniond& qb = reading.base_orientation;
      const Eigen::Vector2d fc = force_cmp(reading, est.com, init.ground);
      const double vals[] = {fc.x(),
                             fc.y(),
                             reading.base_position.x(),
                             reading.base_position.y(),
                             reading.base_position.z(),
                             tilt(qb),
                             sensed.q[7 + knees[0]],
                             sensed.q[7 + knees[1]],
                             reading.group_wrench[0].force.x(),
                             reading.group_wrench[0].force.y(),
                             reading.group_wrench[0].force.z(),
                             reading.group_wrench[0].torque.x(),
                             reading.group_wrench[0].torque.y(),
                             reading.group_wrench[0].torque.z(),
                             reading.group_wrench[1].force.x(),
                             reading.group_wrench[1].force.y(),
                             reading.group_wrench[1].force.z(),
                             reading.group_wrench[1].torque.x(),
                             reading.group_wrench[1].torque.y(),
                             reading.group_wrench[1].torque.z(),
                             static_cast<double>(info.leg[0]),
                             static_cast<double>(info.leg[1]),
                             static_cast<double>(info.contact[0]),
                             static_cast<double>(info.contact[1]),
                             static_cast<double>(sol.status),
                             static_cast<double>(sol.clamped_joints)};
      std::copy(std::begin(vals), std::end(vals), v);
    }
    if (w.max_stance_slip_m > o.max_stance_slip) {
      fall_reason = "stance_slip";
      break;
    }
    if (k == total) break;
    const sim::RigidSimStatus status = simulator.step(tau, dt);
    w.min_base_height_m = std::min(w.min_base_height_m, reading.base_position.z() - init.ground);
    if (status != sim::RigidSimStatus::running) {
      if (status == sim::RigidSimStatus::fell)
        fall_reason = simulator.q()[2] < ss.fall_height ? "base_height" : "tilt";
      else
        fall_reason = sim::to_string(status);
      break;
    }
  }
  const double wall = seconds_since(run_start);

  s.fell = !fall_reason.empty();
  if (s.fell) s.fall_time_s = simulator.time();
  s.fall_reason = s.fell ? fall_reason : "none";
  s.simulated_time_s = simulator.time();
  for (std::size_t i = 0; i < n; ++i) {
    StepRecord r = nominal_step_record(config.plan, i);
    r.planned = planned[i];
    r.achieved = achieved[i];
    r.landed = landed[i];
    if (r.landed) {
      if (std::isfinite(lift_off_touchdown[i])) r.lift_off_touchdown_s = lift_off_touchdown[i];
      if (std::isfinite(commanded_touchdown[i])) r.commanded_touchdown_s = commanded_touchdown[i];
      r.touchdown_s = touchdown[i];
      r.stance_knee_at_touchdown_rad = stance_knee_at_touchdown[i];
    }
    if (r.landed) note_step_adjustment(s, r);
    s.steps.push_back(r);
  }
  w.mean_stance_knee_angle_rad = knee_count > 0 ? knee_sum / static_cast<double>(knee_count) : 0.0;
  w.toe_off_fraction =
      double_support > 0 ? static_cast<double>(toe_off) / static_cast<double>(double_support) : 0.0;
  w.dcm_tracking_rms_m = dcm_count > 0 ? std::sqrt(dcm_sq / static_cast<double>(dcm_count)) : 0.0;
  if (options.measure_timings) {
    w.qp_median_s = quantile(res.timings.qp_seconds, 0.5);
    w.qp_p99_s = quantile(res.timings.qp_seconds, 0.99);
    w.tick_median_s = quantile(res.timings.wbc_tick_seconds, 0.5);
    w.real_time_factor = wall > 0.0 ? simulator.time() / wall : 0.0;
    res.timings.wall_seconds = wall;
  }
  s.wbc = w;
  return res;
}

}  // namespace fmpc::experiments
