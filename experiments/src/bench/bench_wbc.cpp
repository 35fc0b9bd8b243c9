/// @file bench_wbc.cpp
/// `fmpc bench wbc [--json OUT] [--ticks N]`: the whole-body controller of chapter 5 on the
/// 36-DoF Atlas-like robot, timed on a straight-leg walk in the rigid-body simulator. One
/// walk records every tick's sensor reading, solves the tick's QP with our interior point and
/// Ipopt as well (same problem, objectives compared), and the walk is run again untimed-free for
/// the real-time factor; then the recorded readings are replayed through a fresh controller to
/// time the whole tick and, separately, its QP stage. The replay reproduces the recorded torques
/// bit for bit (checked), so the timed QPs are the recorded ones.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/dynamics_peers.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/sim/contact_terrain.hpp"
#include "fmpc/sim/rigid_sim.hpp"
#include "fmpc/sim/rigid_sim_humanoid.hpp"
#include "fmpc/wbc/whole_body_controller.hpp"

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;
namespace fs = fmpc::sim;
namespace fw = fmpc::wbc;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

const char* kUsage =
    "usage: fmpc bench wbc [--json OUT] [--ticks N] [--reps R] [--ipm-every K]\n"
    "         [--ipopt-every K] [--bent] [--steps N] [--step-length M] [--robots-dir DIR]\n"
    "Times the whole-body controller (dissertation chapter 5) on the 36-DoF Atlas-like robot:\n"
    "a walk of N steps (default 4 x 0.15 m, 0.7 s swing, 0.4 s transfer, straight legs with\n"
    "the privileged configuration; --bent for bent legs) on flat ground, the ICP planner's\n"
    "reference with the ICP feedback CMP r = xi - xi_r'/omega + 1.5 (xi - xi_r), 1 kHz control,\n"
    "the rigid-body simulator in its semi-implicit mode at 5e-5 s. Reported:\n"
    "  qp      the QP stage of a tick (reduced QP, active-set setup and solve warm-started from\n"
    "          the previous tick's working set): median, p99, max over the ticks of R replays\n"
    "  ipm     our interior point on the same QPs (every K-th tick, setup + solve)\n"
    "  ipopt   Ipopt on the same QPs (every K-th tick); the objectives of both against ours\n"
    "  tick    the whole control tick: ICP reference and feedback, contacts, tasks, QP,\n"
    "          inverse dynamics; median and p99\n"
    "  rtf     real-time factor of the closed loop (simulated time / wall time, simulator\n"
    "          included, one thread); also per CPU time of the process\n"
    "Per-call times are the thread's CPU time (the machine may be shared); wall-clock medians\n"
    "are reported next to them. Targets: QP median <= 40 us, p99 <= 150 us, tick median\n"
    "<= 100 us, real-time factor >= 1.\n";

Args bench_args() {
  Args a;
  a.option("json", true, "write the results as JSON to this file")
      .option("ticks", true, "control ticks of the walk to use (default: the whole walk)")
      .option("reps", true, "replays of the recorded ticks for the timings (default 3)")
      .option("ipm-every", true, "solve every K-th tick's QP with our interior point (default 1)")
      .option("ipopt-every", true, "solve every K-th tick's QP with Ipopt (default 20)")
      .option("bent", false, "bent legs (5.7 with a CoM height task) instead of straight legs")
      .option("steps", true, "steps of the walk (default 4)")
      .option("step-length", true, "step length [m] (default 0.15)")
      .option("robots-dir", true, "folder with atlas.urdf (default data/robots)")
      .option("help", false, "show this help");
  return a;
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double max_of(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
}

/// Bent-knee standing posture with flat soles on z = 0 (the start of every walk here).
Eigen::VectorXd standing_q(const fd::Model& m) {
  Eigen::VectorXd q = m.neutral();
  for (const char* s : {"l", "r"}) {
    const std::string p = s;
    q[7 + m.joint_index(p + "_leg_hpy")] = -0.3;
    q[7 + m.joint_index(p + "_leg_kny")] = 0.6;
    q[7 + m.joint_index(p + "_leg_aky")] = -0.3;
  }
  q[7 + m.joint_index("l_arm_shx")] = -1.2;
  q[7 + m.joint_index("r_arm_shx")] = 1.2;
  fd::Data d(m);
  fd::forward_kinematics(m, d, q);
  q[2] -= fd::frame_placement(m, d, m.frame_id("l_sole")).p.z();
  return q;
}

struct Walk {
  const fd::Model& model;
  Eigen::VectorXd q0;
  fd::FootstepPlan plan;
  double omega = 0.0, com_height = 0.0;
  bool straight_legs = true;
  int ticks = 0;
};

/// The balance layer and the whole-body controller of one run: the ICP planner's reference,
/// the ICP feedback CMP and the swing commands of the plan's steps (a step is commanded until
/// its touchdown is detected from the foot force), then WholeBodyController::tick.
class Stack {
 public:
  explicit Stack(const Walk& w)
      : walk_(w),
        planner_(w.plan, planner_settings(w), com_xy(w)),
        phases_(fd::timeline(w.plan)),
        wbc_(w.model, w.q0, controller_settings(w)) {
    ref_.omega = w.omega;
    ref_.com_height = w.com_height;
  }

  const Eigen::VectorXd& tick(const fw::WbcSensed& s, bool first) {
    const fd::IcpSample ir = planner_.sample(s.time);
    const Eigen::Vector2d xi = first ? ir.dcm : wbc_.info().icp;
    // ICP feedback (3.9 with k = 1.5 ω): r_cmp = ξ − ξ̇_r/ω + (k/ω)(ξ − ξ_r).
    ref_.cmp = xi - ir.dcm_velocity / walk_.omega + 1.5 * (xi - ir.dcm);
    ref_.desired_icp = ir.dcm;
    ref_.step = fd::StepCommand{};
    if (landed_ < walk_.plan.steps.size()) {
      for (const fd::Phase& ph : phases_) {
        if (ph.kind != fd::PhaseKind::swing || ph.step_index != landed_) continue;
        const fd::Step& st = walk_.plan.steps[landed_];
        ref_.step.active = true;
        ref_.step.index = landed_;
        ref_.step.side = st.side;
        ref_.step.target.position = st.position;
        ref_.step.target.yaw = st.yaw;
        ref_.step.lift_off_time = ph.t_begin;
        ref_.step.touchdown_time = ph.t_end;
      }
    }
    const Eigen::VectorXd& tau = wbc_.tick(s, ref_);
    if (wbc_.info().touchdown) ++landed_;
    return tau;
  }

  fw::WholeBodyController& wbc() { return wbc_; }
  std::size_t landed() const { return landed_; }

 private:
  static fd::IcpPlannerSettings planner_settings(const Walk& w) {
    fd::IcpPlannerSettings ps;
    ps.omega = w.omega;
    ps.sole_center_x = 0.0425;  // middle of the sole, [-0.088, 0.173] about the ankle
    return ps;
  }
  static Eigen::Vector2d com_xy(const Walk& w) {
    fd::Data d(w.model);
    fd::forward_kinematics(w.model, d, w.q0);
    return fd::center_of_mass(w.model, d).head<2>();
  }
  static fw::WholeBodyControllerSettings controller_settings(const Walk& w) {
    fw::WholeBodyControllerSettings cs;
    cs.straight_legs = w.straight_legs;
    return cs;
  }

  const Walk& walk_;
  fd::IcpPlanner planner_;
  std::vector<fd::Phase> phases_;
  fw::WholeBodyController wbc_;
  fw::WbcReference ref_;
  std::size_t landed_ = 0;
};

/// The simulator of every run: semi-implicit at 5e-5 s (at 2e-4 s the regularized friction
/// lets the stance feet creep under the WBC's forces, docs/wbc.md), torque limits of the URDF.
struct Plant {
  explicit Plant(const Walk& w)
      : system(w.model, fs::default_foot_contacts()),
        sim(system, fs::ContactTerrain::flat(0.0), settings(w.model)) {
    sim.reset(w.q0, Eigen::VectorXd::Zero(w.model.nv));
  }
  static fs::RigidSimSettings settings(const fd::Model& m) {
    fs::RigidSimSettings ss;
    ss.integrator = fs::RigidIntegrator::semi_implicit;
    ss.fixed_step = 5.0e-5;
    ss.torque_limit = m.effort_limit;
    ss.fall_height = 0.5;
    ss.fall_tilt = 1.0;
    return ss;
  }
  void sense(const fd::Model& m, fw::WbcSensed& s) {
    const fs::SensorReading r = sim.sense();
    fw::WholeBodyController::state_from_base(m, r.base_position, r.base_orientation,
                                             r.base_linear_velocity, r.base_angular_velocity,
                                             r.joint_position, r.joint_velocity, s.q, s.v);
    s.time = r.t;
    for (std::size_t f = 0; f < 2; ++f) {
      s.foot_normal_force[f] = r.group_wrench[f].force.z();
      s.foot_cop[f] = r.group_cop[f];
    }
  }
  fs::HumanoidSystem system;
  fs::RigidSim sim;
};

constexpr double kControlDt = 0.001;

struct PeerStats {
  std::vector<double> times;
  int solved = 0, attempted = 0;
  double max_rel_diff = 0.0;  // |objective − ours| / max(1, |ours|)
  double max_vdot_diff = 0.0;
};

double objective_of(const fw::WholeBodyQp& qp, const Eigen::VectorXd& x) {
  return 0.5 * x.dot(qp.hessian() * x) + qp.gradient().dot(x);
}

void compare(PeerStats& st, const miqp::Result& r, double ours, const Eigen::VectorXd& x, int nv,
             double t) {
  st.times.push_back(t);
  ++st.attempted;
  if (r.status != miqp::Status::solved && r.status != miqp::Status::almost_solved) return;
  ++st.solved;
  st.max_rel_diff =
      std::max(st.max_rel_diff, std::abs(r.info.objective - ours) / std::max(1.0, std::abs(ours)));
  st.max_vdot_diff = std::max(st.max_vdot_diff, (r.x.head(nv) - x.head(nv)).cwiseAbs().maxCoeff());
}

}  // namespace

int cmd_bench_wbc(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  Args args = bench_args();
  if (wants_help(argv)) {
    out << kUsage << "options:\n" << args.describe();
    return 0;
  }
  args.parse(argv);
  if (!args.positional().empty())
    throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  const int max_ticks = args.get_int("ticks", 0);
  if (args.has("ticks") && max_ticks < 1)
    throw UsageError("--ticks: expected >= 1, got " + args.get("ticks", ""));
  const int reps = args.get_int("reps", 3);
  if (reps < 1) throw UsageError("--reps: expected >= 1, got " + args.get("reps", ""));
  const int ipm_every = args.get_int("ipm-every", 1);
  if (ipm_every < 0) throw UsageError("--ipm-every: expected >= 0 (0: none)");
  const int ipopt_every = args.get_int("ipopt-every", 20);
  if (ipopt_every < 0) throw UsageError("--ipopt-every: expected >= 0 (0: none)");
  const int steps = args.get_int("steps", 4);
  if (steps < 1) throw UsageError("--steps: expected >= 1, got " + args.get("steps", ""));
  const double step_length = args.get_double("step-length", 0.15);
  if (!(std::abs(step_length) <= 0.5))
    throw UsageError("--step-length: expected |m| <= 0.5, got " + args.get("step-length", ""));

  fd::Model model;
  try {
    model = fd::load_urdf(args.get("robots-dir", peers::default_robots_dir()) + "/atlas.urdf");
  } catch (const std::exception& e) {
    err << "fmpc bench wbc: " << e.what() << "\n";
    return 2;
  }
  fd::GaitTiming timing;
  timing.swing_time = 0.7;
  timing.transfer_time = 0.4;
  timing.final_transfer_time = 0.6;
  Walk walk{model, standing_q(model), fd::straight_walking(steps, step_length, 0.178, timing)};
  {
    fd::Data d(model);
    fd::forward_kinematics(model, d, walk.q0);
    walk.com_height = fd::center_of_mass(model, d).z();
  }
  walk.omega = std::sqrt(9.81 / walk.com_height);
  walk.straight_legs = !args.has("bent");
  const int walk_ticks = static_cast<int>(std::lround((walk.plan.duration() + 0.5) / kControlDt));
  walk.ticks = max_ticks > 0 ? std::min(max_ticks, walk_ticks) : walk_ticks;

  // ---- 1. The recorded walk, with the peers on its QPs.
  std::vector<fw::WbcSensed> sensed;
  std::vector<Eigen::VectorXd> torques;
  sensed.reserve(static_cast<std::size_t>(walk.ticks));
  torques.reserve(static_cast<std::size_t>(walk.ticks));
  PeerStats ipm, ipopt;
  int failed_qps = 0, fallback_qps = 0, qp_vars_sum = 0;
  bool fell = false;
  double fall_time = std::nan("");
  std::size_t landed = 0;
  {
    Plant plant(walk);
    Stack stack(walk);
    fw::WbcSensed s;
    miqp::Ipm solver;
    for (int t = 0; t < walk.ticks; ++t) {
      plant.sense(model, s);
      const Eigen::VectorXd& tau = stack.tick(s, t == 0);
      sensed.push_back(s);
      torques.push_back(tau);
      const fw::WholeBodyQp& qp = stack.wbc().qp();
      const fw::WbcSolution& sol = qp.solution();
      failed_qps += sol.status != fw::WbcStatus::solved;
      fallback_qps += sol.status == fw::WbcStatus::solved_fallback;
      qp_vars_sum += qp.num_vars();
      const bool peer_ipm = ipm_every > 0 && t % ipm_every == 0;
      const bool peer_ipopt = ipopt_every > 0 && t % ipopt_every == 0;
      if (sol.status == fw::WbcStatus::solved && (peer_ipm || peer_ipopt)) {
        Eigen::VectorXd x(qp.num_vars());
        x << sol.vdot, sol.rho;
        const double ours = objective_of(qp, x);
        const miqp::Problem problem = qp.problem();
        if (peer_ipm) {
          const double c0 = thread_cpu_s();
          solver.setup(problem);
          const miqp::Result& r = solver.solve();
          compare(ipm, r, ours, x, model.nv, thread_cpu_s() - c0);
        }
        if (peer_ipopt) {
          const double c0 = thread_cpu_s();
          const miqp::Result r = miqp::solve_ipopt(problem);
          compare(ipopt, r, ours, x, model.nv, thread_cpu_s() - c0);
        }
      }
      if (plant.sim.step(tau, kControlDt) != fs::RigidSimStatus::running) {
        fell = true;
        fall_time = plant.sim.time();
        break;
      }
    }
    landed = stack.landed();
  }
  const int ticks = static_cast<int>(sensed.size());

  // ---- 2. The same closed loop without recording: real-time factor.
  double loop_wall = 0.0, loop_cpu = 0.0, simulated = 0.0;
  bool loop_identical = true;
  {
    Plant plant(walk);
    Stack stack(walk);
    fw::WbcSensed s;
    const auto w0 = Clock::now();
    const double c0 = process_cpu_s();
    int t = 0;
    for (; t < ticks; ++t) {
      plant.sense(model, s);
      const Eigen::VectorXd& tau = stack.tick(s, t == 0);
      loop_identical = loop_identical && tau == torques[static_cast<std::size_t>(t)];
      if (plant.sim.step(tau, kControlDt) != fs::RigidSimStatus::running) {
        ++t;
        break;
      }
    }
    loop_cpu = process_cpu_s() - c0;
    loop_wall = seconds(w0, Clock::now());
    simulated = plant.sim.time();
  }

  // ---- 3. Replays of the recorded readings: the whole tick, then the QP stage alone.
  std::vector<double> tick_cpu, tick_wall, qp_cpu, qp_wall;
  bool replay_identical = true;
  for (int r = 0; r < reps; ++r) {
    Stack stack(walk);
    for (int t = 0; t < ticks; ++t) {
      const fw::WbcSensed& s = sensed[static_cast<std::size_t>(t)];
      const auto w0 = Clock::now();
      const double c0 = thread_cpu_s();
      const Eigen::VectorXd& tau = stack.tick(s, t == 0);
      const double c1 = thread_cpu_s();
      tick_wall.push_back(seconds(w0, Clock::now()));
      tick_cpu.push_back(c1 - c0);
      replay_identical = replay_identical && tau == torques[static_cast<std::size_t>(t)];
    }
  }
  for (int r = 0; r < reps; ++r) {
    Stack stack(walk);
    Clock::time_point w0;
    double c0 = 0.0;
    stack.wbc().qp().set_qp_hooks({[&] {
                                     w0 = Clock::now();
                                     c0 = thread_cpu_s();
                                   },
                                   [&] {
                                     const double c1 = thread_cpu_s();
                                     qp_wall.push_back(seconds(w0, Clock::now()));
                                     qp_cpu.push_back(c1 - c0);
                                   }});
    for (int t = 0; t < ticks; ++t) {
      const Eigen::VectorXd& tau = stack.tick(sensed[static_cast<std::size_t>(t)], t == 0);
      replay_identical = replay_identical && tau == torques[static_cast<std::size_t>(t)];
    }
  }

  const double rtf = simulated / loop_wall;
  const double rtf_cpu = simulated / loop_cpu;
  json j;
  j["scenario"] = {{"robot", model.name},
                   {"nv", model.nv},
                   {"steps", walk.plan.steps.size()},
                   {"step_length_m", step_length},
                   {"swing_s", timing.swing_time},
                   {"transfer_s", timing.transfer_time},
                   {"straight_legs", walk.straight_legs},
                   {"control_dt_s", kControlDt},
                   {"simulator", "rigid_body semi_implicit"},
                   {"sim_step_s", Plant::settings(model).fixed_step}};
  j["targets"] = {{"qp_median_s", 40e-6},
                  {"qp_p99_s", 150e-6},
                  {"tick_median_s", 100e-6},
                  {"real_time_factor", 1.0}};
  j["clock"] = "thread CPU time per call, ours and the peers' (wall-clock medians in *_wall_s)";
  j["ticks"] = ticks;
  j["repetitions"] = reps;
  j["fell"] = fell;
  j["fall_time_s"] = json_number(fall_time);
  j["steps_landed"] = landed;
  j["qp_solves"] = qp_cpu.size();
  j["qp_failed"] = failed_qps;
  j["qp_fallback"] = fallback_qps;
  j["mean_qp_variables"] = ticks > 0 ? static_cast<double>(qp_vars_sum) / ticks : 0.0;
  j["qp_median_s"] = json_number(percentile(qp_cpu, 0.5));
  j["qp_p99_s"] = json_number(percentile(qp_cpu, 0.99));
  j["qp_max_s"] = json_number(max_of(qp_cpu));
  j["qp_median_wall_s"] = json_number(percentile(qp_wall, 0.5));
  j["tick_median_s"] = json_number(percentile(tick_cpu, 0.5));
  j["tick_p99_s"] = json_number(percentile(tick_cpu, 0.99));
  j["tick_max_s"] = json_number(max_of(tick_cpu));
  j["tick_median_wall_s"] = json_number(percentile(tick_wall, 0.5));
  j["ipm_solves"] = ipm.attempted;
  j["ipm_solved"] = ipm.solved;
  j["ipm_median_s"] = json_number(percentile(ipm.times, 0.5));
  j["ipm_max_objective_rel_diff"] = ipm.max_rel_diff;
  j["ipm_max_vdot_abs_diff"] = ipm.max_vdot_diff;
  j["ipopt_solves"] = ipopt.attempted;
  j["ipopt_solved"] = ipopt.solved;
  j["ipopt_median_s"] = json_number(percentile(ipopt.times, 0.5));
  j["ipopt_max_objective_rel_diff"] = ipopt.max_rel_diff;
  j["ipopt_max_vdot_abs_diff"] = ipopt.max_vdot_diff;
  j["max_objective_rel_diff"] = std::max(ipm.max_rel_diff, ipopt.max_rel_diff);
  j["simulated_s"] = simulated;
  j["loop_wall_s"] = loop_wall;
  j["loop_cpu_s"] = loop_cpu;
  j["real_time_factor"] = json_number(rtf);
  j["real_time_factor_cpu"] = json_number(rtf_cpu);
  j["loop_identical"] = loop_identical;
  j["replay_identical"] = replay_identical;

  const auto us = [](double s) {
    std::ostringstream o;
    if (std::isfinite(s)) {
      o << std::fixed << std::setprecision(1) << 1e6 * s;
    } else {
      o << "-";
    }
    return o.str();
  };
  out << "bench wbc: " << ticks << " ticks of a " << (walk.straight_legs ? "straight" : "bent")
      << "-leg walk (" << landed << " of " << walk.plan.steps.size() << " steps landed"
      << (fell ? ", fell" : "") << "), " << reps << " replays; times in us (thread CPU)\n";
  out << "  qp     median " << us(percentile(qp_cpu, 0.5)) << "  p99 "
      << us(percentile(qp_cpu, 0.99)) << "  max " << us(max_of(qp_cpu)) << "  (wall median "
      << us(percentile(qp_wall, 0.5)) << "; " << failed_qps << " not solved by the active set)\n";
  out << "  tick   median " << us(percentile(tick_cpu, 0.5)) << "  p99 "
      << us(percentile(tick_cpu, 0.99)) << "  max " << us(max_of(tick_cpu)) << "  (wall median "
      << us(percentile(tick_wall, 0.5)) << ")\n";
  out << "  ipm    median " << us(percentile(ipm.times, 0.5)) << " on " << ipm.attempted << " QPs, "
      << ipm.solved << " solved, max objective rel diff " << std::scientific << std::setprecision(2)
      << ipm.max_rel_diff << std::defaultfloat << "\n";
  out << "  ipopt  median " << us(percentile(ipopt.times, 0.5)) << " on " << ipopt.attempted
      << " QPs, " << ipopt.solved << " solved, max objective rel diff " << std::scientific
      << std::setprecision(2) << ipopt.max_rel_diff << std::defaultfloat << "\n";
  out << "  rtf    " << std::fixed << std::setprecision(2) << rtf << " (wall), " << rtf_cpu
      << " (CPU) over " << std::setprecision(3) << simulated << " s simulated" << std::defaultfloat
      << "; replay identical: " << (replay_identical ? "yes" : "no")
      << ", rerun identical: " << (loop_identical ? "yes" : "no") << "\n";
  if (args.has("json")) {
    std::ofstream f(args.get("json", ""));
    if (!f) {
      err << "fmpc bench wbc: cannot write " << args.get("json", "") << "\n";
      return 2;
    }
    f << j.dump(2) << "\n";
  }
  return 0;
}

}  // namespace fmpc::experiments
