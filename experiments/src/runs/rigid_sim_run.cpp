#include "fmpc/experiments/rigid_sim_run.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/experiments/plan_io.hpp"
#include "fmpc/experiments/sim_inputs.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "fmpc/sim/rigid_sim_humanoid.hpp"
#include "runs/walking_loop.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

double joint_gain_lookup(const RigidBodySimOptions& c, const std::string& joint, bool kp) {
  std::size_t best = 0;
  double value = kp ? c.kp : c.kd;
  for (const auto& [key, g] : c.gains) {
    if (joint.find(key) != std::string::npos && key.size() > best) {
      best = key.size();
      value = kp ? g.first : g.second;
    }
  }
  return value;
}

std::string status_reason(sim::RigidSimStatus s) { return sim::to_string(s); }

}  // namespace

RigidInitialState rigid_initial_state(const dynamics::Model& model, sim::HumanoidSystem& robot,
                                      const RigidBodySimOptions& c) {
  const int nj = model.njoints();
  // Initial state: the posture, base upright at (x, y, yaw), lowest contact point placed.
  Eigen::VectorXd q = model.neutral();
  for (const auto& [name, angle] : c.posture) q[7 + model.joint_index(name)] = angle;
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(c.base_xy_yaw.z(), Eigen::Vector3d::UnitZ()));
  q[3] = yaw.w();
  q[4] = yaw.x();
  q[5] = yaw.y();
  q[6] = yaw.z();
  if (c.center_com) {
    std::vector<int> hip, ankle;
    for (int j = 0; j < nj; ++j) {
      const std::string& name = model.joint_names[static_cast<std::size_t>(j + 1)];
      if (name.find("_leg_hpy") != std::string::npos) hip.push_back(j);
      if (name.find("_leg_aky") != std::string::npos) ankle.push_back(j);
    }
    const Eigen::VectorXd q0 = q;
    auto offset = [&](double delta) {  // CoM x minus the centre of the contact points
      q = q0;
      for (int j : hip) q[7 + j] += delta;
      for (int j : ankle) q[7 + j] -= delta;
      robot.update(q, Eigen::VectorXd::Zero(model.nv));
      double cx = 0.0;
      for (int i = 0; i < robot.num_contacts(); ++i) cx += robot.contact_position(i).x();
      return robot.com().x() - cx / robot.num_contacts();
    };
    double lo = -0.5, hi = 0.5;
    const double f_lo = offset(lo), f_hi = offset(hi);
    if (hip.empty() || ankle.empty() || f_lo * f_hi > 0.0)
      throw std::invalid_argument(
          "initial.center_com: expected *_leg_hpy and *_leg_aky joints "
          "that move the CoM over the feet within 0.5 rad, got none");
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      if ((offset(mid) > 0.0) == (f_lo > 0.0))
        lo = mid;
      else
        hi = mid;
    }
    offset(0.5 * (lo + hi));
  }
  robot.update(q, Eigen::VectorXd::Zero(model.nv));
  double lowest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < robot.num_contacts(); ++i)
    lowest = std::min(lowest, robot.contact_position(i).z());
  double ground = 0.0;
  sim::TerrainContact tc;
  for (double z = 2.0; z > -2.0; z -= 1e-3) {  // the surface height under the base
    if (c.terrain.query(Eigen::Vector3d(c.base_xy_yaw.x(), c.base_xy_yaw.y(), z), tc)) {
      ground = z + tc.depth;
      break;
    }
  }
  const sim::ContactParameters& cp = c.sim.contact;
  const double share = model.total_mass() * robot.gravity() / robot.num_contacts();
  const double static_depth = std::pow(share / cp.stiffness, 1.0 / cp.exponent);
  q[0] = c.base_xy_yaw.x();
  q[1] = c.base_xy_yaw.y();
  q[2] = ground - lowest + (c.sole_clearance > 0.0 ? c.sole_clearance : -static_depth);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(model.nv);
  v.head<3>() = yaw.toRotationMatrix().transpose() * c.base_velocity;  // base-frame linear
  RigidInitialState init;
  init.q = q;
  init.v = v;
  init.ground = ground;
  robot.update(q, v);
  init.com = robot.com();
  return init;
}

RigidSimRunResult run_rigid_sim(const ClosedLoopConfig& config, bool record) {
  if (!config.standalone_rigid_body())
    throw std::invalid_argument(
        "controller: expected none or pd_posture for a standalone rigid-body run, got " +
        config.controller_type());
  const RigidBodySimOptions& c = *config.rigid_body;
  const dynamics::Model model = dynamics::load_urdf(c.robot_urdf);
  sim::HumanoidSystem robot(model, sim::default_foot_contacts(c.toe_contacts));
  sim::RigidSim simulator(robot, c.terrain, c.sim);
  for (const sim::WrenchPush& p : c.pushes) simulator.add_push(p);
  const int nj = model.njoints();
  const RigidInitialState init = rigid_initial_state(model, robot, c);
  const double ground = init.ground;
  simulator.reset(init.q, init.v);
  const Eigen::VectorXd q_ref = init.q.tail(nj);
  const bool pd = c.joint_controller == JointController::pd_posture;
  Eigen::VectorXd kp(nj), kd(nj);
  for (int j = 0; j < nj; ++j) {
    const std::string& name = model.joint_names[static_cast<std::size_t>(j + 1)];
    kp[j] = pd ? joint_gain_lookup(c, name, true) : 0.0;
    kd[j] = pd ? joint_gain_lookup(c, name, false) : 0.0;
  }

  RigidSimRunResult out;
  TimeSeries& ts = out.timeseries;
  ts.columns = {"t",     "com_x", "com_y", "com_z", "dcm_x", "dcm_y", "dcm_ref_x", "dcm_ref_y",
                "vrp_x", "vrp_y", "cop_x", "cop_y", "cmp_x", "cmp_y"};  // ARCHITECTURE.md
  for (const char* name : {"base_x",      "base_y",   "base_z",     "base_qw",        "base_qx",
                           "base_qy",     "base_qz",  "base_vx",    "base_vy",        "base_vz",
                           "left_fz",     "right_fz", "left_cop_x", "left_cop_y",     "right_cop_x",
                           "right_cop_y", "total_fz", "energy",     "max_abs_torque", "rhs_calls"})
    ts.columns.push_back(name);
  const double weight = model.total_mass() * robot.gravity();
  const long ticks = std::lround(c.duration / config.control_dt);
  double fz_tail = 0.0;
  long tail_count = 0;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(nj);
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k <= ticks; ++k) {
    const sim::SensorReading r = simulator.sense();
    if (record) {
      robot.update(simulator.q(), simulator.v());
      const Eigen::Vector3d com = robot.com();
      const Eigen::Vector3d vcom = robot.com_velocity();
      const double omega = std::sqrt(robot.gravity() / std::max(com.z() - ground, 1e-3));
      const Eigen::Vector2d dcm = com.head<2>() + vcom.head<2>() / omega;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      Eigen::Vector3d f = Eigen::Vector3d::Zero();
      for (const sim::Wrench& w : r.group_wrench) f += w.force;
      // CMP: where the line of the total ground force through the CoM meets the ground.
      Eigen::Vector2d cmp = Eigen::Vector2d::Constant(nan);
      if (f.z() > 1e-6) cmp = com.head<2>() - (com.z() - ground) / f.z() * f.head<2>();
      const double row[] = {r.t,
                            com.x(),
                            com.y(),
                            com.z(),
                            dcm.x(),
                            dcm.y(),
                            nan,
                            nan,
                            nan,
                            nan,
                            r.cop.x(),
                            r.cop.y(),
                            cmp.x(),
                            cmp.y(),
                            r.base_position.x(),
                            r.base_position.y(),
                            r.base_position.z(),
                            r.base_orientation.w(),
                            r.base_orientation.x(),
                            r.base_orientation.y(),
                            r.base_orientation.z(),
                            r.base_linear_velocity.x(),
                            r.base_linear_velocity.y(),
                            r.base_linear_velocity.z(),
                            r.group_wrench[0].force.z(),
                            r.group_wrench[1].force.z(),
                            r.group_cop[0].x(),
                            r.group_cop[0].y(),
                            r.group_cop[1].x(),
                            r.group_cop[1].y(),
                            r.total_normal_force,
                            robot.mechanical_energy(),
                            tau.size() ? tau.cwiseAbs().maxCoeff() : 0.0,
                            static_cast<double>(simulator.counters().rhs_calls)};
      ts.values.insert(ts.values.end(), std::begin(row), std::end(row));
    }
    if (k > ticks - std::lround(0.1 / config.control_dt)) {
      fz_tail += r.total_normal_force;
      ++tail_count;
    }
    if (k == ticks || simulator.status() != sim::RigidSimStatus::running) break;
    tau = kp.cwiseProduct(q_ref - r.joint_position) - kd.cwiseProduct(r.joint_velocity);
    simulator.step(tau, config.control_dt);
    tau = simulator.applied_torque();
  }
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.simulated_seconds = simulator.time();
  out.counters = simulator.counters();
  out.status = simulator.status();
  robot.update(simulator.q(), simulator.v());
  nlohmann::json& s = out.summary;
  s["controller"] = to_string(c.joint_controller);
  s["scenario"] = config.scenario;
  s["simulator"] = "rigid_body";
  s["integrator"] = sim::to_string(c.sim.integrator);
  s["robot"] = model.name;
  s["mass_kg"] = model.total_mass();
  s["status"] = status_reason(out.status);
  s["fell"] = out.status != sim::RigidSimStatus::running;
  s["fall_time_s"] = out.status != sim::RigidSimStatus::running
                         ? nlohmann::json(simulator.event_time())
                         : nlohmann::json(nullptr);
  s["fall_reason"] =
      out.status == sim::RigidSimStatus::running ? "none" : status_reason(out.status);
  s["steps"] = nlohmann::json::array();
  s["max_step_adjustment_m"] = 0.0;
  s["solves"] = 0;
  s["failed_solves"] = 0;
  s["max_cmp_outside_support_m"] = nullptr;
  s["simulated_time_s"] = simulator.time();
  s["final_base_height_m"] = simulator.q()[2];
  s["final_com"] = {robot.com().x(), robot.com().y(), robot.com().z()};
  s["weight_n"] = weight;
  s["mean_normal_force_last_0.1s_n"] = tail_count ? fz_tail / tail_count : 0.0;
  s["rhs_calls"] = out.counters.rhs_calls;
  s["jacobian_calls"] = out.counters.jacobian_calls;
  s["integrator_steps"] = out.counters.steps;
  s["restarts"] = out.counters.restarts;
  return out;
}

void write_rigid_sim(const RigidSimRunResult& r, const std::string& dir) {
  fs::create_directories(dir);
  {
    std::ofstream f = open_run_file(dir, "summary.json");
    f << r.summary.dump(2) << "\n";
  }
  {
    // Exact values; a value that is not finite is an empty cell.
    std::ofstream f = open_run_file(dir, "timeseries.csv");
    write_timeseries_csv(f, r.timeseries, [](double x) {
      return std::isfinite(x) ? exact_number(x) : std::string();
    });
  }
  {
    std::ofstream f = open_run_file(dir, "timings.json");
    nlohmann::json t;
    t["wall_s"] = r.wall_seconds;
    t["simulated_s"] = r.simulated_seconds;
    t["real_time_factor"] = r.wall_seconds > 0 ? r.simulated_seconds / r.wall_seconds : 0.0;
    t["rhs_calls"] = r.counters.rhs_calls;
    t["us_per_rhs_call"] = r.counters.rhs_calls
                               ? 1e6 * r.wall_seconds / static_cast<double>(r.counters.rhs_calls)
                               : 0.0;
    f << t.dump(2) << "\n";
  }
}

int run_rigid_sim_command(const ClosedLoopConfig& config, const std::string& out_dir,
                          std::ostream& out, std::ostream& err) {
  const RigidBodySimOptions& c = *config.rigid_body;
  const RigidSimRunResult r = run_rigid_sim(config);
  try {
    write_rigid_sim(r, out_dir);
  } catch (const std::exception& e) {
    err << "fmpc sim: " << e.what() << "\n";
    return 2;
  }
  const double rtf = r.wall_seconds > 0 ? r.simulated_seconds / r.wall_seconds : 0.0;
  out << "rigid_body " << config.scenario << " (" << sim::to_string(c.sim.integrator)
      << "): " << r.summary["status"].get<std::string>() << " after " << r.simulated_seconds
      << " s simulated; mean normal force over the last 0.1 s "
      << r.summary["mean_normal_force_last_0.1s_n"].get<double>() << " N (weight "
      << r.summary["weight_n"].get<double>() << " N)\n"
      << "real-time factor " << std::setprecision(3) << rtf << " (" << r.simulated_seconds
      << " s simulated in " << r.wall_seconds << " s wall, " << r.counters.rhs_calls
      << " dynamics evaluations, "
      << (r.counters.rhs_calls ? 1e6 * r.wall_seconds / static_cast<double>(r.counters.rhs_calls)
                               : 0.0)
      << " us each incl. overhead)\nwrote " << out_dir << "\n";
  return 0;
}

}  // namespace fmpc::experiments
