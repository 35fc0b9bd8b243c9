// The closed-loop runner shared by every controller and simulator (docs/closed_loop.md).
#include "fmpc/experiments/closed_loop.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "fmpc/experiments/bisection.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/experiments/plan_io.hpp"
#include "fmpc/experiments/sim_inputs.hpp"
#include "fmpc/experiments/yaml_util.hpp"

#include "fmpc/experiments/mpc_config.hpp"
#include "fmpc/experiments/rigid_sim_run.hpp"
#include "fmpc/miqp/refuse.hpp"
#include "fmpc/mpc/walking_controller.hpp"
#include "runs/walking_loop.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;
namespace fd = fmpc::dynamics;

using miqp::refuse;

// Nearest whole number of simulator steps in `seconds`, refusing a mismatch beyond 1e-9 s.
long steps_of(double seconds, double dt, const std::string& field, bool exact) {
  const double k = std::round(seconds / dt);
  if (exact && std::abs(k * dt - seconds) > 1e-9)
    throw std::invalid_argument(field + ": expected a whole multiple of sim.dt = " +
                                std::to_string(dt) + ", got " + std::to_string(seconds));
  return static_cast<long>(k);
}

Eigen::Vector3d pose3(const fd::FootPose& p) { return {p.position.x(), p.position.y(), p.yaw}; }

nlohmann::json vec_json(const Eigen::Vector3d& v) {
  return nlohmann::json::array({json_number(v.x()), json_number(v.y()), json_number(v.z())});
}

}  // namespace

// ------------------------------------------------------------------------------ config parsing

void read_walking_controller(YamlMap& root, ClosedLoopConfig& c) {
  if (!root.has("controller")) return;
  YamlMap m = root.map("controller");
  if (m.choice("type", {"icp", "mpc"}) == "mpc") {
    c.controller = parse_mpc_controller_options(root.node()["controller"], root.file());
    return;
  }
  wbc::IcpControllerOptions o;
  if (m.has("angular_momentum"))
    o.angular_momentum = m.choice("angular_momentum", {"true", "false"}) == "true";
  if (m.has("speed_up")) {
    const std::string s = m.choice("speed_up", {"none", "dynamics", "optimization"});
    o.speed_up = s == "none" ? wbc::SpeedUpMode::none
                             : (s == "dynamics" ? wbc::SpeedUpMode::dynamics
                                                : wbc::SpeedUpMode::optimization);
  }
  if (m.has("step_adjustment")) {
    const std::string s = m.choice("step_adjustment", {"none", "simple", "plan_inversion"});
    o.step_adjustment = s == "none" ? wbc::StepAdjustmentMode::none
                                    : (s == "simple" ? wbc::StepAdjustmentMode::simple
                                                     : wbc::StepAdjustmentMode::plan_inversion);
  }
  if (m.has("adjusted_steps")) o.adjusted_steps = m.count("adjusted_steps");
  if (m.has("simple_safety_factor")) o.simple_safety_factor = m.positive("simple_safety_factor");
  if (m.has("min_swing_time")) o.min_swing_time = m.positive("min_swing_time");
  o.speed_up_notice = m.non_negative_or("speed_up_notice", o.speed_up_notice);
  if (m.has("use_slack")) o.use_slack = m.choice("use_slack", {"true", "false"}) == "true";
  o.cop_shrink = m.non_negative_or("cop_shrink", o.cop_shrink);
  o.cmp_expand = m.number_or("cmp_expand", o.cmp_expand);
  o.speed_up_weight = m.non_negative_or("speed_up_weight", o.speed_up_weight);
  if (m.has("k_xi")) o.weights.k_xi = m.vector2("k_xi");
  if (m.has("cop_weight")) o.weights.cop = m.vector2("cop_weight");
  if (m.has("angular_weight")) o.weights.angular = m.vector2("angular_weight");
  if (m.has("step_weight")) o.weights.step = m.vector2("step_weight");
  if (m.has("slack_weight")) o.weights.slack = m.vector2("slack_weight");
  if (m.has("descent")) {
    YamlMap d = m.map("descent");
    o.descent.gain = d.number_or("gain", o.descent.gain);
    o.descent.fd_step = d.has("fd_step") ? d.positive("fd_step") : o.descent.fd_step;
    if (d.has("iterations_per_tick"))
      o.descent.iterations_per_tick = d.count("iterations_per_tick");
    d.finish();
  }
  m.finish();
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    root.fail(root.node()["controller"], "controller", e.what());
  }
  c.controller = o;
}

namespace {

void read_simulator(YamlMap& root, ClosedLoopConfig& c) {
  if (!root.has("simulator")) return;
  YamlMap m = root.map("simulator");
  if (m.has("type"))
    c.simulator = m.choice("type", {"reduced", "rigid_body"}) == "reduced"
                      ? SimulatorKind::reduced
                      : SimulatorKind::rigid_body;
  if (m.has("dt")) c.sim.dt = m.positive("dt");
  if (m.has("control_dt")) c.control_dt = m.positive("control_dt");
  c.latency = m.non_negative_or("latency", c.latency);
  c.settle_time = m.non_negative_or("settle_time", c.settle_time);
  c.sim.swing_height = m.non_negative_or("swing_height", c.sim.swing_height);
  c.sim.capture_min_step_time =
      m.non_negative_or("capture_min_step_time", c.sim.capture_min_step_time);
  c.sim.rest_tolerance = m.non_negative_or("rest_tolerance", c.sim.rest_tolerance);
  c.sim.cmp_margin = m.number_or("cmp_margin", c.sim.cmp_margin);
  m.finish();
}

}  // namespace

double push_start_time(const dynamics::FootstepPlan& plan, std::size_t step,
                       const std::string& at) {
  if (step >= plan.steps.size())
    throw std::invalid_argument("push step: expected an index below " +
                                std::to_string(plan.steps.size()) + ", got " +
                                std::to_string(step));
  for (const fd::Phase& ph : fd::timeline(plan)) {
    if (ph.step_index != step) continue;
    if (at == "transfer_start" && ph.kind == fd::PhaseKind::transfer) return ph.t_begin;
    if (at == "swing_start" && ph.kind == fd::PhaseKind::swing) return ph.t_begin;
    if (at == "mid_swing" && ph.kind == fd::PhaseKind::swing) return 0.5 * (ph.t_begin + ph.t_end);
  }
  throw std::invalid_argument("push at: expected mid_swing, swing_start or transfer_start, got " +
                              at);
}

void ClosedLoopConfig::validate() const {
  if (standalone_rigid_body()) {
    if (!(control_dt > 0.0) || !std::isfinite(control_dt))
      refuse("control_dt", "a positive period", control_dt);
    return;
  }
  robot.validate();
  plan.validate();
  std::visit([](const auto& options) { options.validate(); }, controller);
  if (!(control_dt > 0.0) || !std::isfinite(control_dt))
    refuse("control_dt", "a positive period", control_dt);
  if (rigid_body) {
    // The walking controller ticks on whole-body ticks.
    const double wdt = rigid_body->wbc_dt;
    if (!(wdt > 0.0) || !std::isfinite(wdt)) refuse("wbc.dt", "a positive period", wdt);
    const double k = std::round(control_dt / wdt);
    if (k < 1.0 || std::abs(k * wdt - control_dt) > 1e-9)
      throw std::invalid_argument("control_dt: expected a whole multiple of wbc.dt = " +
                                  std::to_string(wdt) + ", got " + std::to_string(control_dt));
  } else {
    sim.validate();
    for (const sim::Push& p : pushes) p.validate();
    steps_of(control_dt, sim.dt, "control_dt", true);
    if (control_dt < sim.dt - 1e-12) refuse("control_dt", "at least sim.dt", control_dt);
  }
  if (!(latency >= 0.0) || !std::isfinite(latency))
    refuse("latency", "a finite delay >= 0", latency);
  if (!(settle_time >= 0.0) || !std::isfinite(settle_time))
    refuse("settle_time", "a finite time >= 0", settle_time);
}

std::string ClosedLoopConfig::controller_type() const {
  if (standalone_rigid_body()) return to_string(rigid_body->joint_controller);
  return std::holds_alternative<mpc::MpcControllerOptions>(controller) ? "mpc" : "icp";
}

ClosedLoopConfig parse_closed_loop_config(const std::string& text, const std::string& file,
                                          const std::string& base_dir) {
  return parse_closed_loop_config(load_yaml_string(text, file), file, base_dir);
}

ClosedLoopConfig parse_closed_loop_config(const YAML::Node& doc, const std::string& file,
                                          const std::string& base_dir) {
  YamlMap root(doc, file, "");
  ClosedLoopConfig c;
  const fs::path base(base_dir);
  c.scenario = root.has("scenario") ? root.string("scenario") : fs::path(file).stem().string();
  bool rigid = false;
  if (doc.IsMap()) {
    for (const auto& kv : doc) {
      if (kv.first.as<std::string>() != "simulator" || !kv.second.IsMap()) continue;
      for (const auto& sv : kv.second)
        if (sv.first.as<std::string>() == "type" && sv.second.IsScalar() &&
            sv.second.as<std::string>() == "rigid_body")
          rigid = true;
    }
  }
  if (rigid) {
    read_rigid_body_config(root, base.string(), c);  // rigid_sim_run.hpp, docs/rigid_sim.md
    return c;
  }
  try {
    c.robot =
        root.has("robot") ? read_robot(root.string("robot"), base.string()) : fd::atlas_like();
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    root.fail(doc["robot"], "robot", e.what());
  }
  c.plan = read_plan(root, "plan", base.string());
  read_walking_controller(root, c);
  read_simulator(root, c);
  for (const PushConfig& p : read_pushes(root, &c.plan, SimulatorKind::reduced))
    c.pushes.push_back(p.reduced());
  if (root.has("terrain")) c.terrain = read_terrain(root, SimulatorKind::reduced).footholds();
  root.finish();
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    root.fail(doc, "", e.what());
  }
  return c;
}

ClosedLoopConfig load_closed_loop_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, 0, "", "expected a readable config file, got none");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_closed_loop_config(ss.str(), path, fs::path(path).parent_path().string());
}

const std::vector<std::string>& measured_summary_fields() {
  static const std::vector<std::string> fields = {"wbc.qp_median_s", "wbc.qp_p99_s",
                                                  "wbc.tick_median_s", "wbc.real_time_factor"};
  return fields;
}

const std::vector<std::string>& standard_columns() {
  static const std::vector<std::string> cols = {"t",     "com_x",     "com_y",     "com_z", "dcm_x",
                                                "dcm_y", "dcm_ref_x", "dcm_ref_y", "vrp_x", "vrp_y",
                                                "cop_x", "cop_y",     "cmp_x",     "cmp_y"};
  return cols;
}

std::unique_ptr<dynamics::WalkingController> make_controller(const ClosedLoopConfig& config) {
  if (const mpc::MpcControllerOptions* o = config.mpc())
    return std::make_unique<mpc::MpcWalkingController>(*o, config.terrain);
  return wbc::make_icp_controller(*config.icp(), config.terrain);
}

const std::vector<std::string>& runner_columns() {
  static const std::vector<std::string> cols = {
      "com_vx", "com_vy", "push_x",  "push_y",  "left_contact", "right_contact",  "left_x",
      "left_y", "left_z", "right_x", "right_y", "right_z",      "steps_completed"};
  return cols;
}

void append_runner_row(std::vector<double>& v, const dynamics::WalkingObservation& obs,
                       const dynamics::WalkingCommand& cmd, const Eigen::Vector2d& cop,
                       const Eigen::Vector2d& cmp, const Eigen::Vector2d& push) {
  v.insert(v.end(), {obs.time,
                     obs.com.x(),
                     obs.com.y(),
                     obs.com.z(),
                     obs.dcm.x(),
                     obs.dcm.y(),
                     cmd.dcm_ref.x(),
                     cmd.dcm_ref.y(),
                     cmd.vrp_ref.x(),
                     cmd.vrp_ref.y(),
                     cop.x(),
                     cop.y(),
                     cmp.x(),
                     cmp.y(),
                     obs.com_velocity.x(),
                     obs.com_velocity.y(),
                     push.x(),
                     push.y(),
                     obs.left_contact ? 1.0 : 0.0,
                     obs.right_contact ? 1.0 : 0.0,
                     obs.left_foot.position.x(),
                     obs.left_foot.position.y(),
                     obs.left_foot.position.z(),
                     obs.right_foot.position.x(),
                     obs.right_foot.position.y(),
                     obs.right_foot.position.z(),
                     static_cast<double>(obs.steps_completed)});
}

namespace {

ClosedLoopResult run_reduced(const ClosedLoopConfig& config,
                             dynamics::WalkingController& controller, const RunOptions& options) {
  sim::ReducedSimulator simulator(config.robot, config.plan, config.sim, config.pushes,
                                  config.terrain);
  const dynamics::ControllerContext ctx =
      reset_walking_controller(config, controller, simulator.observe());

  const double dt = config.sim.dt;
  const long per_tick = steps_of(config.control_dt, dt, "control_dt", true);
  const long delay = steps_of(config.latency, dt, "latency", false);
  const long total = steps_of(config.plan.duration() + config.settle_time, dt, "duration", false);

  ClosedLoopResult res = start_walking_result(config, controller, options, "reduced", {});
  ClosedLoopSummary& s = res.summary;
  const std::size_t extras = controller.extra_columns().size();
  DelayedCommands commands(ctx.initial);

  for (long k = 0; k < total && !simulator.fallen(); ++k) {
    std::size_t row = 0;
    bool ticked = false;
    if (k % per_tick == 0) {
      const dynamics::WalkingObservation obs = simulator.observe();
      dynamics::WalkingCommand cmd = tick_walking_controller(controller, obs, options, extras, res);
      if (options.record_timeseries) {
        // CoP and CMP are filled in after the simulator step that applies them.
        row = append_walking_row(res.timeseries, obs, cmd, Eigen::Vector2d::Zero(),
                                 Eigen::Vector2d::Zero(), simulator.push_force(), 0, extras);
      }
      ticked = true;
      commands.send(k, delay, std::move(cmd));
    }
    simulator.step(commands.at(k));
    s.max_cmp_outside_support_m =
        std::max(s.max_cmp_outside_support_m, simulator.cmp_outside_support());
    if (ticked && options.record_timeseries) {
      // The CoP and CMP the simulator applied from this tick on (after clipping).
      auto& v = res.timeseries.values;
      v[row + 10] = simulator.applied_cop().x();
      v[row + 11] = simulator.applied_cop().y();
      v[row + 12] = simulator.applied_cmp().x();
      v[row + 13] = simulator.applied_cmp().y();
    }
  }
  simulator.finish();

  s.fell = simulator.fallen();
  if (s.fell) s.fall_time_s = simulator.fall_time();
  s.fall_reason = sim::to_string(simulator.fall_reason());
  s.simulated_time_s = simulator.time();
  for (std::size_t i = 0; i < config.plan.steps.size(); ++i) {
    StepRecord r = nominal_step_record(config.plan, i);
    for (const sim::Touchdown& td : simulator.touchdowns()) {
      if (td.index != i) continue;
      r.landed = true;
      r.planned = pose3(td.target);
      r.achieved = pose3(td.pose);
      note_step_adjustment(s, r);
    }
    s.steps.push_back(r);
  }
  return res;
}

}  // namespace

ClosedLoopResult run_closed_loop(const ClosedLoopConfig& config,
                                 dynamics::WalkingController& controller,
                                 const RunOptions& options) {
  if (config.simulator == SimulatorKind::rigid_body)
    return run_rigid_body(config, controller, options);
  config.validate();
  return run_reduced(config, controller, options);
}

ClosedLoopResult run_closed_loop(const ClosedLoopConfig& config, const RunOptions& options) {
  std::unique_ptr<dynamics::WalkingController> controller = make_controller(config);
  return run_closed_loop(config, *controller, options);
}

ClosedLoopSummary run_closed_loop_summary(const ClosedLoopConfig& config) {
  RunOptions o;
  o.record_timeseries = false;
  o.measure_timings = false;
  return run_closed_loop(config, o).summary;
}

nlohmann::json summary_to_json(const ClosedLoopSummary& s) {
  nlohmann::json j;
  j["controller"] = s.controller;
  j["scenario"] = s.scenario;
  j["simulator"] = s.simulator;
  if (!s.omega_mode.empty()) j["omega_mode"] = s.omega_mode;
  j["model"] =
      s.simulator == "reduced" ? "reduced-order (point-mass time-varying DCM)" : "rigid-body";
  j["fell"] = s.fell;
  j["fall_time_s"] = s.fall_time_s ? json_number(*s.fall_time_s) : nlohmann::json(nullptr);
  j["fall_reason"] = s.fall_reason;
  nlohmann::json steps = nlohmann::json::array();
  for (const StepRecord& r : s.steps) {
    steps.push_back({{"index", r.index},
                     {"side", dynamics::to_string(r.side)},
                     {"nominal", vec_json(r.nominal)},
                     {"planned", vec_json(r.planned)},
                     {"achieved", vec_json(r.achieved)}});
    // The rigid body's touchdowns (null for a step that did not land); the reduced runs'
    // summaries keep their keys.
    if (s.wbc) {
      const nlohmann::json none(nullptr);
      const auto opt = [&](const std::optional<double>& v) { return v ? json_number(*v) : none; };
      nlohmann::json& st = steps.back();
      st["lift_off_touchdown_s"] = opt(r.lift_off_touchdown_s);
      st["commanded_touchdown_s"] = opt(r.commanded_touchdown_s);
      st["touchdown_s"] = opt(r.touchdown_s);
      st["stance_knee_at_touchdown_rad"] = opt(r.stance_knee_at_touchdown_rad);
    }
  }
  j["steps"] = steps;
  j["max_step_adjustment_m"] = json_number(s.max_step_adjustment_m);
  j["solves"] = s.solves;
  j["failed_solves"] = s.failed_solves;
  j["max_cmp_outside_support_m"] = json_number(s.max_cmp_outside_support_m);
  j["simulated_time_s"] = json_number(s.simulated_time_s);
  if (s.wbc) {
    const WbcRunSummary& w = *s.wbc;
    j["wbc"] = {{"qp_median_s", json_number(w.qp_median_s)},
                {"qp_p99_s", json_number(w.qp_p99_s)},
                {"tick_median_s", json_number(w.tick_median_s)},
                {"real_time_factor", json_number(w.real_time_factor)},
                {"measured",
                 "qp_median_s, qp_p99_s, tick_median_s and real_time_factor are "
                 "wall-clock measurements; every other field is simulated"},
                {"ticks", w.ticks},
                {"qp_failed", w.qp_failed},
                {"qp_fallback", w.qp_fallback},
                {"torque_clamped_ticks", w.torque_clamped_ticks},
                {"mean_stance_knee_angle_rad", json_number(w.mean_stance_knee_angle_rad)},
                {"toe_off_fraction", json_number(w.toe_off_fraction)},
                {"dcm_tracking_rms_m", json_number(w.dcm_tracking_rms_m)},
                {"dcm_tracking_max_m", json_number(w.dcm_tracking_max_m)},
                {"max_stance_slip_m", json_number(w.max_stance_slip_m)},
                {"max_foothold_error_m", json_number(w.max_foothold_error_m)},
                {"standing_base_height_m", json_number(w.standing_base_height_m)},
                {"min_base_height_m", json_number(w.min_base_height_m)}};
  }
  return j;
}

void write_closed_loop(const ClosedLoopResult& result, const std::string& dir) {
  fs::create_directories(dir);
  {
    std::ofstream f = open_run_file(dir, "summary.json");
    f << summary_to_json(result.summary).dump(2) << "\n";
  }
  {
    std::ofstream f = open_run_file(dir, "timeseries.csv");
    write_timeseries_csv(f, result.timeseries, shortest_number);
  }
  {
    std::ofstream f = open_run_file(dir, "timings.json");
    std::vector<double> t = result.timings.tick_seconds;
    nlohmann::json j;
    j["controller"] = result.summary.controller;
    j["note"] = "wall-clock time of each controller tick; never compared for identity";
    j["ticks"] = t.size();
    if (!t.empty()) {
      std::vector<double> sorted = t;
      std::sort(sorted.begin(), sorted.end());
      j["tick_median_s"] = order_statistic(sorted, 0.5);
      j["tick_p90_s"] = order_statistic(sorted, 0.9);
      j["tick_p99_s"] = order_statistic(sorted, 0.99);
      j["tick_max_s"] = sorted.back();
    }
    j["tick_seconds"] = t;
    const Timings& tm = result.timings;
    if (!tm.wbc_tick_seconds.empty()) {
      // The rigid-body stack: every whole-body tick and QP solve, and the whole run.
      j["wall_s"] = tm.wall_seconds;
      j["wbc_tick_seconds"] = tm.wbc_tick_seconds;
      j["qp_seconds"] = tm.qp_seconds;
    }
    f << j.dump(1) << "\n";
  }
}

PushSearchResult max_recoverable_push(const ClosedLoopConfig& config, const PushSearch& search) {
  if (!(search.duration > 0.0)) refuse("duration", "a positive duration", search.duration);
  if (!(search.tolerance > 0.0)) refuse("tolerance", "a positive force", search.tolerance);
  if (!(search.max_force > 0.0)) refuse("max_force", "a positive force", search.max_force);
  if (search.verify_count < 0)
    refuse("verify_count", "a non-negative count", static_cast<double>(search.verify_count));
  if (!(search.verify_spacing >= 0.0))
    refuse("verify_spacing", "a non-negative force", search.verify_spacing);
  PushSearchResult r;
  r.push_start_s = push_start_time(config.plan, search.step_index, "mid_swing");
  ClosedLoopConfig c = config;
  const BisectionVerify verify{
      search.verify_count, search.verify_spacing > 0.0 ? search.verify_spacing : search.tolerance};
  const BisectionResult b =
      bisect_threshold(0.0, search.max_force, search.tolerance, verify, [&](double force) {
        const sim::Push push =
            sim::Push::from_polar(force, search.direction, r.push_start_s, search.duration);
        if (c.rigid_body) {
          // On the rigid body the same horizontal force acts on the base, as a `pushes:`
          // element of a rigid-body config does (sim_inputs.hpp, PushConfig::wrench).
          sim::WrenchPush w;
          w.start = push.start;
          w.duration = push.duration;
          w.force = Eigen::Vector3d(push.force.x(), push.force.y(), 0.0);
          c.rigid_body->pushes = {w};
        } else {
          c.pushes = {push};
        }
        return !run_closed_loop_summary(c).fell;
      });
  r.runs = b.evaluations;
  r.monotone = b.monotone;
  r.verify_runs = b.verify_evaluations;
  r.verified_from_n = std::isnan(b.verified_from) ? 0.0 : b.verified_from;
  if (b.outcome != BisectionOutcome::fails_at_low) r.largest_recovered_force_n = b.largest_pass;
  switch (b.outcome) {
    case BisectionOutcome::fails_at_low:
      r.fell_unpushed = true;
      break;
    case BisectionOutcome::passes_at_high:
      r.recovered_at_max = true;
      r.max_force_n = r.min_failing_force_n = search.max_force;
      break;
    case BisectionOutcome::bracketed:
      r.max_force_n = b.pass;
      r.min_failing_force_n = b.fail;
      break;
  }
  return r;
}

}  // namespace fmpc::experiments
