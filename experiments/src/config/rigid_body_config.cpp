// The rigid-body part of the one closed-loop config reader (docs/rigid_sim.md,
// docs/closed_loop.md): simulator, contacts, initial state, joint controller or walking
// controller with the whole-body controller's settings. Everything is checked here, before any
// simulation: the URDF's frames, the plan's reach and the terrain under every step.
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>
#include <variant>

#include <Eigen/Geometry>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/experiments/plan_io.hpp"
#include "fmpc/experiments/rigid_sim_run.hpp"
#include "fmpc/experiments/sim_inputs.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "fmpc/sim/rigid_sim_humanoid.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;
namespace fd = fmpc::dynamics;

bool yes(YamlMap& m, const std::string& key) { return m.choice(key, {"true", "false"}) == "true"; }

void read_simulator(YamlMap& root, ClosedLoopConfig& c, bool walking) {
  RigidBodySimOptions& o = *c.rigid_body;
  YamlMap m = root.map("simulator");
  m.choice("type", {"rigid_body"});
  if (m.has("integrator"))
    o.sim.integrator = m.choice("integrator", {"cvode", "semi_implicit"}) == "cvode"
                           ? sim::RigidIntegrator::cvode
                           : sim::RigidIntegrator::semi_implicit;
  if (m.has("fixed_step")) o.sim.fixed_step = m.positive("fixed_step");
  if (m.has("rel_tol")) o.sim.rel_tol = m.positive("rel_tol");
  if (m.has("abs_tol")) o.sim.abs_tol = m.positive("abs_tol");
  o.sim.initial_step = m.non_negative_or("initial_step", o.sim.initial_step);
  if (m.has("contact_jacobian")) {
    const std::string j = m.choice("contact_jacobian", {"supplied", "finite_difference"});
    o.sim.contact_jacobian = j == "supplied";
  }
  if (m.has("control_dt")) c.control_dt = m.positive("control_dt");
  if (m.has("max_speed")) o.sim.max_speed = m.positive("max_speed");
  if (walking) {
    c.latency = m.non_negative_or("latency", c.latency);
    c.settle_time = m.non_negative_or("settle_time", c.settle_time);
    o.swing_height = m.non_negative_or("swing_height", o.swing_height);
  }
  m.finish();
}

void read_contact(YamlMap& root, RigidBodySimOptions& o) {
  if (!root.has("contact")) return;
  YamlMap m = root.map("contact");
  sim::ContactParameters& p = o.sim.contact;
  if (m.has("stiffness")) p.stiffness = m.positive("stiffness");
  if (m.has("exponent")) p.exponent = m.positive("exponent");
  p.dissipation = m.non_negative_or("dissipation", p.dissipation);
  p.friction = m.non_negative_or("friction", p.friction);
  if (m.has("slip_velocity")) p.slip_velocity = m.positive("slip_velocity");
  if (m.has("toes")) o.toe_contacts = yes(m, "toes");
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    m.fail(m.node(), "contact", e.what());
  }
  m.finish();
}

void read_initial(YamlMap& root, RigidBodySimOptions& o) {
  if (!root.has("initial")) return;
  YamlMap m = root.map("initial");
  o.sole_clearance = m.non_negative_or("sole_clearance", 0.0);
  if (m.has("center_com")) o.center_com = yes(m, "center_com");
  if (m.has("base_xy_yaw")) o.base_xy_yaw = m.vector3("base_xy_yaw");
  if (m.has("base_velocity")) o.base_velocity = m.vector3("base_velocity");
  if (m.has("posture")) {
    YamlMap p = m.map("posture");
    for (const auto& kv : p.node()) {
      const std::string name = kv.first.as<std::string>();
      o.posture[name] = p.number(name);
    }
    p.finish();
  }
  m.finish();
}

void read_joint_controller(YamlMap& root, RigidBodySimOptions& o) {
  if (!root.has("controller")) return;
  YamlMap m = root.map("controller");
  o.joint_controller = m.choice("type", {"none", "pd_posture"}) == "none"
                           ? JointController::none
                           : JointController::pd_posture;
  o.kp = m.non_negative_or("kp", 0.0);
  o.kd = m.non_negative_or("kd", 0.0);
  if (m.has("gains")) {
    YamlMap g = m.map("gains");
    for (const auto& kv : g.node()) {
      const std::string key = kv.first.as<std::string>();
      const Eigen::Vector2d kpkd = g.vector2(key);
      if (kpkd.minCoeff() < 0.0)
        g.fail(kv.second, g.path(key), "expected [kp, kd] >= 0, got a negative gain");
      o.gains[key] = {kpkd[0], kpkd[1]};
    }
    g.finish();
  }
  m.finish();
}

wbc::Gains read_gains(YamlMap& m, const std::string& key, wbc::Gains fallback) {
  if (!m.has(key)) return fallback;
  const Eigen::Vector2d g = m.vector2(key);
  if (g.minCoeff() < 0.0)
    m.fail(m.node()[key], m.path(key), "expected [kp, kd] >= 0, got a negative gain");
  return {g[0], g[1]};
}

// `wbc:` of a walking config: the whole-body controller's period, leg mode and main weights.
void read_wbc(YamlMap& root, RigidBodySimOptions& o) {
  if (!root.has("wbc")) return;
  YamlMap m = root.map("wbc");
  wbc::WholeBodyControllerSettings& s = o.wbc;
  if (m.has("dt")) o.wbc_dt = m.positive("dt");
  if (m.has("straight_legs")) s.straight_legs = yes(m, "straight_legs");
  // `toe_off: true | false`, or a map with `enabled` and the thresholds of the 5.5.1 criteria.
  if (m.has("toe_off")) {
    if (m.node()["toe_off"].IsMap()) {
      YamlMap t = m.map("toe_off");
      wbc::ToeOffSettings& ts = s.toe_off;
      if (t.has("enabled")) s.toe_off_enabled = yes(t, "enabled");
      ts.icp_foothold_distance =
          t.non_negative_or("icp_foothold_distance", ts.icp_foothold_distance);
      ts.cop_toe_distance = t.non_negative_or("cop_toe_distance", ts.cop_toe_distance);
      ts.cmp_polygon_distance = t.non_negative_or("cmp_polygon_distance", ts.cmp_polygon_distance);
      ts.knee_max = t.non_negative_or("knee_max", ts.knee_max);
      t.finish();
    } else {
      s.toe_off_enabled = yes(m, "toe_off");
    }
  }
  if (m.has("pelvis_yaw_from_feet")) s.pelvis_yaw_from_feet = yes(m, "pelvis_yaw_from_feet");
  // The swing over a rise or a drop (stairs, cinder blocks).
  s.step_up_rise = m.non_negative_or("step_up_rise", s.step_up_rise);
  s.step_up_clearance = m.non_negative_or("step_up_clearance", s.step_up_clearance);
  s.step_down_drop = m.non_negative_or("step_down_drop", s.step_down_drop);
  for (const char* key : {"step_up_lift_fraction", "step_down_drop_fraction"}) {
    if (!m.has(key)) continue;
    const double f = m.number(key);
    if (!(f >= 0.0 && f < 1.0))
      m.fail(m.node()[key], m.path(key),
             "expected a share of the swing in [0, 1), got " + std::to_string(f));
    (std::string(key) == "step_up_lift_fraction" ? s.step_up_lift_fraction
                                                 : s.step_down_drop_fraction) = f;
  }
  o.swing_target_freeze = m.non_negative_or("swing_target_freeze", o.swing_target_freeze);
  s.momentum_weight = m.non_negative_or("momentum_weight", s.momentum_weight);
  s.angular_momentum_weight =
      m.non_negative_or("angular_momentum_weight", s.angular_momentum_weight);
  s.contact_weight = m.non_negative_or("contact_weight", s.contact_weight);
  s.swing_weight = m.non_negative_or("swing_weight", s.swing_weight);
  s.pelvis_weight = m.non_negative_or("pelvis_weight", s.pelvis_weight);
  s.chest_weight = m.non_negative_or("chest_weight", s.chest_weight);
  s.posture_weight = m.non_negative_or("posture_weight", s.posture_weight);
  s.height = read_gains(m, "height_gains", s.height);
  s.swing_position = read_gains(m, "swing_position_gains", s.swing_position);
  s.swing_orientation = read_gains(m, "swing_orientation_gains", s.swing_orientation);
  s.pelvis = read_gains(m, "pelvis_gains", s.pelvis);
  s.privileged = read_gains(m, "privileged_gains", s.privileged);
  s.contact = read_gains(m, "contact_gains", s.contact);
  if (m.has("friction_edges")) s.qp.friction.edges = m.count("friction_edges");
  if (m.has("friction")) s.qp.friction.mu = m.positive("friction");
  m.finish();
}

void read_limits_and_events(YamlMap& root, RigidBodySimOptions& o, const fd::Model& model) {
  if (root.has("torque_limits")) {
    const std::string t = root.choice("torque_limits", {"urdf", "none"});
    if (t == "urdf") o.sim.torque_limit = model.effort_limit;
  }
  if (root.has("fall")) {
    YamlMap m = root.map("fall");
    if (m.has("base_height")) {
      o.sim.fall_height = m.number("base_height");
      o.fall_height_given = true;
    }
    if (m.has("base_height_fraction")) {
      o.fall_height_fraction = m.positive("base_height_fraction");
      if (o.fall_height_fraction >= 1.0)
        m.fail(m.node()["base_height_fraction"], m.path("base_height_fraction"),
               "expected a share of the standing height below 1, got " +
                   std::to_string(o.fall_height_fraction));
    }
    if (m.has("tilt")) o.sim.fall_tilt = m.positive("tilt");
    if (m.has("stance_slip")) o.max_stance_slip = m.positive("stance_slip");
    m.finish();
  }
  if (root.has("sensors")) {
    YamlMap m = root.map("sensors");
    if (m.has("seed")) o.sim.seed = static_cast<std::uint64_t>(m.non_negative("seed"));
    if (m.has("noise")) {
      YamlMap n = m.map("noise");
      sim::SensorNoise& s = o.sim.noise;
      s.joint_position = n.non_negative_or("joint_position", 0.0);
      s.joint_velocity = n.non_negative_or("joint_velocity", 0.0);
      s.base_position = n.non_negative_or("base_position", 0.0);
      s.base_orientation = n.non_negative_or("base_orientation", 0.0);
      s.base_linear_velocity = n.non_negative_or("base_linear_velocity", 0.0);
      s.base_angular_velocity = n.non_negative_or("base_angular_velocity", 0.0);
      s.force = n.non_negative_or("force", 0.0);
      s.torque = n.non_negative_or("torque", 0.0);
      n.finish();
    }
    m.finish();
  }
}

// The frames and joints the whole-body controller and the contacts name.
void check_walking_robot(YamlMap& root, const fd::Model& model, const std::string& urdf) {
  for (const char* frame : {"l_sole", "r_sole", "l_toe", "r_toe", "pelvis", "torso"}) {
    try {
      model.frame_id(frame);
    } catch (const std::exception&) {
      root.fail(root.node()["robot"], "robot",
                std::string("expected a URDF with the frame '") + frame +
                    "' (the whole-body controller's feet, pelvis and chest), got none in " + urdf);
    }
  }
  for (const char* joint :
       {"l_leg_kny", "r_leg_kny", "l_leg_hpy", "r_leg_hpy", "l_leg_aky", "r_leg_aky"}) {
    try {
      model.joint_index(joint);
    } catch (const std::exception&) {
      root.fail(root.node()["robot"], "robot",
                std::string("expected a URDF with the joint '") + joint + "', got none in " + urdf);
    }
  }
}

// The walk's plan against the robot and the terrain: the plan starts where the robot's feet
// are, every step is within the reduced model's reach of the foot it steps from, and every
// step has ground under it.
void check_walking_plan(YamlMap& root, const ClosedLoopConfig& c, const fd::Model& model,
                        const RigidInitialState& init) {
  const YAML::Node plan_node = root.node()["plan"];
  fd::Data d(model);
  fd::forward_kinematics(model, d, init.q);
  const std::array<fd::FootPose, 2> start = {c.plan.initial_left, c.plan.initial_right};
  const std::array<const char*, 2> sole = {"l_sole", "r_sole"};
  for (std::size_t f = 0; f < 2; ++f) {
    const fd::Transform X = fd::frame_placement(model, d, model.frame_id(sole[f]));
    const double e = (X.p.head<2>() - start[f].position.head<2>()).norm();
    if (e > 0.02)
      root.fail(plan_node, "plan",
                std::string("expected the plan's initial ") + (f == 0 ? "left" : "right") +
                    " foot within 0.02 m of the robot's " + sole[f] + " (" +
                    std::to_string(X.p.x()) + ", " + std::to_string(X.p.y()) + "), got " +
                    std::to_string(e) + " m away (set initial.base_xy_yaw or the plan's width)");
  }
  std::array<fd::FootPose, 2> feet = start;
  const fd::RobotDescription& r = c.robot;
  for (std::size_t i = 0; i < c.plan.steps.size(); ++i) {
    const fd::Step& st = c.plan.steps[i];
    const std::size_t sw = st.side == fd::Side::left ? 0 : 1;
    const fd::FootPose& stance = feet[1 - sw];
    const Eigen::Matrix2d R =
        Eigen::Rotation2Dd(stance.yaw).toRotationMatrix();  // stance frame in the world
    const Eigen::Vector2d rel = R.transpose() * (st.position.head<2>() - stance.position.head<2>());
    const double lateral = st.side == fd::Side::left ? rel.y() : -rel.y();
    const std::string key = "plan.steps[" + std::to_string(i) + "]";
    if (rel.x() < r.reach_x_min || rel.x() > r.reach_x_max || lateral < r.reach_y_min ||
        lateral > r.reach_y_max)
      root.fail(plan_node, key,
                "expected a step within the robot's reach of its stance foot (forward " +
                    std::to_string(r.reach_x_min) + " to " + std::to_string(r.reach_x_max) +
                    " m, width " + std::to_string(r.reach_y_min) + " to " +
                    std::to_string(r.reach_y_max) + " m), got forward " + std::to_string(rel.x()) +
                    " m, width " + std::to_string(lateral) + " m");
    // The surface under the step: the first solid met coming down from 0.5 m above it.
    sim::TerrainContact tc;
    double surface = std::numeric_limits<double>::quiet_NaN();
    for (double z = st.position.z() + 0.5; z > st.position.z() - 0.5; z -= 1e-3) {
      if (c.rigid_body->terrain.query(Eigen::Vector3d(st.position.x(), st.position.y(), z), tc)) {
        surface = z + tc.depth;
        break;
      }
    }
    if (!(std::abs(surface - st.position.z()) <= 0.05))
      root.fail(plan_node, key,
                "expected a terrain surface within 0.05 m of the step's height " +
                    std::to_string(st.position.z()) + " m under (" +
                    std::to_string(st.position.x()) + ", " + std::to_string(st.position.y()) +
                    "), got " +
                    (std::isfinite(surface) ? "the surface at " + std::to_string(surface) + " m"
                                            : std::string("no surface within 0.5 m")));
    feet[sw].position = st.position;
    feet[sw].yaw = st.yaw;
  }
}

}  // namespace

std::string to_string(JointController controller) {
  switch (controller) {
    case JointController::none:
      return "none";
    case JointController::pd_posture:
      return "pd_posture";
    case JointController::whole_body:
      return "whole_body";
  }
  return "unknown";
}

// Default controller.speed_up_notice on the rigid body [s] (docs/closed_loop.md): measured on
// atlas_wbc_push_forward_speedup.yaml, 0.05 s (the whole-body controller's shortest re-timed
// swing) let steps 1-3 and 6-8 be detected 37-54 ms after their commanded touchdown, 0.15 s
// 16-22 ms, as in the same walk without speed-up (9-20 ms: the detector's 5 ms hold and the
// foot's tracking lag).
constexpr double kRigidSpeedUpNotice = 0.15;

void read_rigid_body_config(YamlMap& root, const std::string& base_dir, ClosedLoopConfig& c) {
  const YAML::Node doc = root.node();
  c.simulator = SimulatorKind::rigid_body;
  c.rigid_body.emplace();
  RigidBodySimOptions& o = *c.rigid_body;
  const YAML::Node ctrl = doc["controller"];
  const bool walking =
      ctrl && ctrl.IsMap() && ctrl["type"] && ctrl["type"].IsScalar() &&
      (ctrl["type"].as<std::string>() == "icp" || ctrl["type"].as<std::string>() == "mpc");
  c.control_dt = walking ? 0.004 : 0.001;
  o.robot_urdf = resolve_config_path(root.string("robot"), base_dir);
  if (!fs::exists(o.robot_urdf))
    root.fail(doc["robot"], "robot", "expected a readable URDF file, got " + o.robot_urdf);
  if (walking) {
    o.joint_controller = JointController::whole_body;
    if (root.has("duration")) o.duration = root.positive("duration");
    c.plan = read_plan(root, "plan", base_dir);
    read_walking_controller(root, c);
    // A speed-up on the rigid body leaves the swing foot time to come down, unless the config
    // says otherwise: compressed into the last tens of ms, the descent lags its reference by
    // millimetres, which the slow 5.4.2 final descent turns into tens of ms of late landing.
    if (auto* icp = std::get_if<wbc::IcpControllerOptions>(&c.controller);
        icp != nullptr && !doc["controller"]["speed_up_notice"])
      icp->speed_up_notice = kRigidSpeedUpNotice;
    try {
      c.robot = root.has("reduced_model") ? read_robot(root.string("reduced_model"), base_dir)
                                          : fd::atlas_like();
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      root.fail(doc["reduced_model"], "reduced_model", e.what());
    }
  } else {
    o.duration = root.positive("duration");
  }
  read_simulator(root, c, walking);
  read_contact(root, o);
  if (root.has("terrain")) {
    o.terrain_config = read_terrain(root, SimulatorKind::rigid_body);
    o.terrain = o.terrain_config.solids();
  }
  read_initial(root, o);
  if (walking)
    read_wbc(root, o);
  else
    read_joint_controller(root, o);
  for (const PushConfig& p :
       read_pushes(root, walking ? &c.plan : nullptr, SimulatorKind::rigid_body))
    o.pushes.push_back(p.wrench());
  // Joint names, frames and torque limits need the model.
  fd::Model model;
  try {
    model = fd::load_urdf(o.robot_urdf);
  } catch (const std::exception& e) {
    root.fail(doc["robot"], "robot", e.what());
  }
  read_limits_and_events(root, o, model);
  for (const auto& [name, angle] : o.posture) {
    if (!std::isfinite(angle)) root.fail(doc["initial"]["posture"], "initial.posture", "NaN");
    try {
      model.joint_index(name);
    } catch (const std::invalid_argument&) {
      root.fail(doc["initial"]["posture"][name], "initial.posture." + name,
                "expected a joint of " + model.name + ", got '" + name + "'");
    }
  }
  root.finish();
  try {
    o.sim.validate();
  } catch (const std::invalid_argument& e) {
    root.fail(doc, "", e.what());
  }
  if (!walking) return;

  check_walking_robot(root, model, o.robot_urdf);
  RigidInitialState init;
  try {
    sim::HumanoidSystem robot(model, sim::default_foot_contacts(o.toe_contacts));
    init = rigid_initial_state(model, robot, o);
  } catch (const std::invalid_argument& e) {
    root.fail(doc["initial"] ? doc["initial"] : doc, "initial", e.what());
  }
  // The reduced model the walking controller plans with: the URDF's mass and the CoM height of
  // the initial posture above the ground, so that its ω is the robot's.
  o.standing_com_height = init.com.z() - init.ground;
  c.robot.mass = model.total_mass();
  c.robot.com_height = o.standing_com_height;
  check_walking_plan(root, c, model, init);
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    root.fail(doc, "", e.what());
  }
}

}  // namespace fmpc::experiments
