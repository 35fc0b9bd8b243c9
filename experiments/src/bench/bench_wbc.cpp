/// @file bench_wbc.cpp
/// `fmpc bench wbc [--json OUT] [--ticks N]`: the whole-body controller of chapter 5 on the
/// 36-DoF Atlas-like robot, timed on a straight-leg walk in the rigid-body simulator (the walk
/// of wbc_walk.hpp, shared with the Google Benchmark experiments/bench/bench_wbc.cpp). One
/// walk records every tick's sensor reading, solves the tick's QP with our interior point and
/// Ipopt as well (same problem, objectives compared), and the walk is run again unrecorded for
/// the real-time factor; then the recorded readings are replayed through a fresh controller to
/// time the whole tick and, separately, its QP stage. The replay reproduces the recorded torques
/// bit for bit (checked), so the timed QPs are the recorded ones.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <vector>

#include "bench_util.hpp"
#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/dynamics_peers.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/wbc/whole_body_controller.hpp"
#include "wbc_walk.hpp"

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;
namespace fw = fmpc::wbc;
using json = nlohmann::json;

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
  if (!bench::parse_bench_options(args, argv, kUsage, out)) return 0;
  const int max_ticks = bench::int_option(args, "ticks", 0, 1);  // 0: the whole walk
  const int reps = bench::int_option(args, "reps", 3, 1);
  const int ipm_every = args.get_int("ipm-every", 1);
  if (ipm_every < 0) throw UsageError("--ipm-every: expected >= 0 (0: none)");
  const int ipopt_every = args.get_int("ipopt-every", 20);
  if (ipopt_every < 0) throw UsageError("--ipopt-every: expected >= 0 (0: none)");
  const int steps = bench::int_option(args, "steps", 4, 1);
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
  wbc_walk::WalkSpec spec;
  spec.steps = steps;
  spec.step_length = step_length;
  spec.straight_legs = !args.has("bent");
  spec.max_ticks = max_ticks;
  const wbc_walk::Walk walk = wbc_walk::make_walk(model, spec);
  const fd::GaitTiming& timing = walk.timing;

  // ---- 1. The recorded walk, with the peers on its QPs.
  PeerStats ipm, ipopt;
  int failed_qps = 0, fallback_qps = 0, qp_vars_sum = 0;
  miqp::Ipm solver;
  const wbc_walk::Recording rec = wbc_walk::record(walk, [&](int t, wbc_walk::Stack& stack) {
    const fw::WholeBodyQp& qp = stack.wbc().qp();
    const fw::WbcSolution& sol = qp.solution();
    failed_qps += sol.status != fw::WbcStatus::solved;
    fallback_qps += sol.status == fw::WbcStatus::solved_fallback;
    qp_vars_sum += qp.num_vars();
    const bool peer_ipm = ipm_every > 0 && t % ipm_every == 0;
    const bool peer_ipopt = ipopt_every > 0 && t % ipopt_every == 0;
    if (sol.status != fw::WbcStatus::solved || !(peer_ipm || peer_ipopt)) return;
    Eigen::VectorXd x(qp.num_vars());
    x << sol.vdot, sol.rho;
    const double ours = objective_of(qp, x);
    const miqp::Problem problem = qp.problem();
    if (peer_ipm) {
      const double c0 = bench::thread_cpu_seconds();
      solver.setup(problem);
      const miqp::Result& r = solver.solve();
      compare(ipm, r, ours, x, model.nv, bench::thread_cpu_seconds() - c0);
    }
    if (peer_ipopt) {
      const double c0 = bench::thread_cpu_seconds();
      const miqp::Result r = miqp::solve_ipopt(problem);
      compare(ipopt, r, ours, x, model.nv, bench::thread_cpu_seconds() - c0);
    }
  });
  const int ticks = rec.ticks();
  const bool fell = rec.fell;
  const std::size_t landed = rec.landed;

  // ---- 2. The same closed loop without recording: real-time factor.
  const wbc_walk::Rerun loop = wbc_walk::rerun(walk, rec);
  const double simulated = loop.simulated_s, loop_wall = loop.wall_s, loop_cpu = loop.cpu_s;
  const bool loop_identical = loop.identical;

  // ---- 3. Replays of the recorded readings: the whole tick, then the QP stage alone.
  std::vector<double> tick_cpu, tick_wall, qp_cpu, qp_wall;
  const auto total = static_cast<std::size_t>(reps) * static_cast<std::size_t>(ticks);
  tick_cpu.reserve(total);
  tick_wall.reserve(total);
  qp_cpu.reserve(total);
  qp_wall.reserve(total);
  wbc_walk::Replay tick_replay(walk, rec);
  for (std::size_t k = 0; k < total; ++k) {
    // A fresh controller for each replay is built outside the timer: the tick is timed, not
    // the construction (the first tick's cold start is still a tick).
    tick_replay.prepare();
    const auto w0 = bench::Clock::now();
    const double c0 = bench::thread_cpu_seconds();
    tick_replay.next();
    const double c1 = bench::thread_cpu_seconds();
    tick_wall.push_back(bench::seconds(w0, bench::Clock::now()));
    tick_cpu.push_back(c1 - c0);
  }
  wbc_walk::Replay qp_replay(walk, rec);
  bench::Clock::time_point w0;
  double c0 = 0.0;
  qp_replay.set_qp_hooks({[&] {
                            w0 = bench::Clock::now();
                            c0 = bench::thread_cpu_seconds();
                          },
                          [&] {
                            const double c1 = bench::thread_cpu_seconds();
                            qp_wall.push_back(bench::seconds(w0, bench::Clock::now()));
                            qp_cpu.push_back(c1 - c0);
                          }});
  for (std::size_t k = 0; k < total; ++k) qp_replay.next();
  const bool replay_identical = tick_replay.identical() && qp_replay.identical();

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
                   {"control_dt_s", wbc_walk::kControlDt},
                   {"simulator", "rigid_body semi_implicit"},
                   {"sim_step_s", walk.sim_step}};
  j["targets"] = {{"qp_median_s", 40e-6},
                  {"qp_p99_s", 150e-6},
                  {"tick_median_s", 100e-6},
                  {"real_time_factor", 1.0}};
  j["clock"] = "thread CPU time per call, ours and the peers' (wall-clock medians in *_wall_s)";
  j["ticks"] = ticks;
  j["repetitions"] = reps;
  j["fell"] = fell;
  j["fall_time_s"] = json_number(rec.fall_time);
  j["steps_landed"] = landed;
  j["qp_solves"] = qp_cpu.size();
  j["qp_failed"] = failed_qps;
  j["qp_fallback"] = fallback_qps;
  j["mean_qp_variables"] = ticks > 0 ? static_cast<double>(qp_vars_sum) / ticks : 0.0;
  j["qp_median_s"] = json_number(bench::percentile(qp_cpu, 0.5));
  j["qp_p99_s"] = json_number(bench::percentile(qp_cpu, 0.99));
  j["qp_max_s"] = json_number(bench::max_of(qp_cpu));
  j["qp_median_wall_s"] = json_number(bench::percentile(qp_wall, 0.5));
  j["tick_median_s"] = json_number(bench::percentile(tick_cpu, 0.5));
  j["tick_p99_s"] = json_number(bench::percentile(tick_cpu, 0.99));
  j["tick_max_s"] = json_number(bench::max_of(tick_cpu));
  j["tick_median_wall_s"] = json_number(bench::percentile(tick_wall, 0.5));
  j["ipm_solves"] = ipm.attempted;
  j["ipm_solved"] = ipm.solved;
  j["ipm_median_s"] = json_number(bench::percentile(ipm.times, 0.5));
  j["ipm_max_objective_rel_diff"] = ipm.max_rel_diff;
  j["ipm_max_vdot_abs_diff"] = ipm.max_vdot_diff;
  j["ipopt_solves"] = ipopt.attempted;
  j["ipopt_solved"] = ipopt.solved;
  j["ipopt_median_s"] = json_number(bench::percentile(ipopt.times, 0.5));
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
  out << "  qp     median " << us(bench::percentile(qp_cpu, 0.5)) << "  p99 "
      << us(bench::percentile(qp_cpu, 0.99)) << "  max " << us(bench::max_of(qp_cpu))
      << "  (wall median " << us(bench::percentile(qp_wall, 0.5)) << "; " << failed_qps
      << " not solved by the active set)\n";
  out << "  tick   median " << us(bench::percentile(tick_cpu, 0.5)) << "  p99 "
      << us(bench::percentile(tick_cpu, 0.99)) << "  max " << us(bench::max_of(tick_cpu))
      << "  (wall median " << us(bench::percentile(tick_wall, 0.5)) << ")\n";
  out << "  ipm    median " << us(bench::percentile(ipm.times, 0.5)) << " on " << ipm.attempted
      << " QPs, " << ipm.solved << " solved, max objective rel diff " << std::scientific
      << std::setprecision(2) << ipm.max_rel_diff << std::defaultfloat << "\n";
  out << "  ipopt  median " << us(bench::percentile(ipopt.times, 0.5)) << " on " << ipopt.attempted
      << " QPs, " << ipopt.solved << " solved, max objective rel diff " << std::scientific
      << std::setprecision(2) << ipopt.max_rel_diff << std::defaultfloat << "\n";
  out << "  rtf    " << std::fixed << std::setprecision(2) << rtf << " (wall), " << rtf_cpu
      << " (CPU) over " << std::setprecision(3) << simulated << " s simulated" << std::defaultfloat
      << "; replay identical: " << (replay_identical ? "yes" : "no")
      << ", rerun identical: " << (loop_identical ? "yes" : "no") << "\n";
  if (args.has("json") &&
      !bench::write_json_file(args.get("json", ""), j, 2, "fmpc bench wbc", err))
    return 2;
  return 0;
}

}  // namespace fmpc::experiments
