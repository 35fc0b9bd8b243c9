/// @file bench_icp.cpp
/// `fmpc bench icp [--json OUT]`: time per control tick of the chapter 3 ICP feedback variants,
/// measured on the controller the closed loop runs (wbc::IcpWalkingController, built from the
/// same options a `fmpc sim` config gives) in the reduced-order simulator: the QP alone and the
/// whole tick. Our interior point (miqp::Ipm) and Ipopt solve the same QPs in-process as peers.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <sstream>
#include <vector>

#include "bench_util.hpp"
#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/wbc/icp_controller.hpp"

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;
using json = nlohmann::json;
using bench::Clock;
using bench::percentile;
using bench::seconds;

const char* kBenchIcpUsage =
    "usage: fmpc bench icp [--json OUT] [--reps N] [--peer-every K] [--peers LIST]\n"
    "Times the control ticks of each ICP feedback variant (dissertation 3.4) in closed loop:\n"
    "the controller of `fmpc sim` (wbc::IcpWalkingController) drives the reduced-order\n"
    "simulator with the Atlas-like robot walking 8 steps of 0.3 m (0.7 s swing, 0.25 s\n"
    "transfer) at 250 Hz, pushed in the middle of every swing but the first and the last\n"
    "(150-310 N for 0.1 s, a new direction each step). Per variant: the QP alone\n"
    "(IcpFeedbackQp::solve: build and warm-started active-set solve) and the whole tick\n"
    "(WalkingController::tick: support and reach rows, reference, step-adjustment\n"
    "multipliers, QP, swing speed-up), median and 99th percentile over all ticks of all\n"
    "repetitions. Every K-th tick's QP is also solved by our interior point (setup + solve)\n"
    "and Ipopt; their medians, the ratio to ours and the largest difference in x are reported.\n"
    "Targets: QP <= 3 us, tick <= 10 us median for the simple variant.\n";

Args bench_icp_args() {
  Args a;
  a.option("json", true, "write the results as JSON to this file")
      .option("reps", true, "repetitions of the run for our timings (default 20)")
      .option("peer-every", true, "solve every K-th tick with the peers (default 10)")
      .option("peers", true, "comma list of peers: ipm, ipopt (default both; 'none' for none)")
      .option("help", false, "show this help");
  return a;
}

struct Variant {
  std::string name;
  wbc::IcpControllerOptions options;
};

std::vector<Variant> variants() {
  using wbc::SpeedUpMode;
  using wbc::StepAdjustmentMode;
  const auto make = [](StepAdjustmentMode steps, bool slack, bool angular, SpeedUpMode speed_up) {
    wbc::IcpControllerOptions o;
    o.step_adjustment = steps;
    o.adjusted_steps = steps == StepAdjustmentMode::plan_inversion ? 2 : 1;
    o.use_slack = slack;
    o.angular_momentum = angular;
    o.speed_up = speed_up;
    return o;
  };
  const StepAdjustmentMode simple = StepAdjustmentMode::simple;
  const StepAdjustmentMode inversion = StepAdjustmentMode::plan_inversion;
  return {
      {"simple", make(simple, true, true, SpeedUpMode::none)},
      {"simple_no_slack", make(simple, false, true, SpeedUpMode::none)},
      {"simple_no_angular", make(simple, true, false, SpeedUpMode::none)},
      {"simple_speed_up", make(simple, true, true, SpeedUpMode::dynamics)},
      {"simple_descent", make(simple, true, true, SpeedUpMode::optimization)},
      {"feedback_only", make(StepAdjustmentMode::none, true, false, SpeedUpMode::none)},
      {"plan_inversion", make(inversion, true, true, SpeedUpMode::none)},
      {"plan_inversion_no_slack", make(inversion, false, true, SpeedUpMode::none)},
      {"plan_inversion_no_angular", make(inversion, true, false, SpeedUpMode::none)},
      {"plan_inversion_speed_up", make(inversion, true, true, SpeedUpMode::dynamics)},
  };
}

// The benchmark's closed loop: the same runner and simulator as `fmpc sim`.
ClosedLoopConfig bench_config(const fd::GaitTiming& gait) {
  ClosedLoopConfig c;
  c.scenario = "bench_icp";
  c.robot = fd::atlas_like();
  c.plan = fd::straight_walking(8, 0.3, 0.25, gait);
  c.control_dt = 0.004;  // 250 Hz, the dissertation's control rate on Atlas
  c.settle_time = 0.5;
  for (std::size_t i = 1; i + 1 < c.plan.steps.size(); ++i) {
    const double angle = 2.0 * std::numbers::pi * static_cast<double>(i) / 5.0 + 0.3;
    const double magnitude = 150.0 + 40.0 * static_cast<double>((3 * i) % 5);
    c.pushes.push_back(
        sim::Push::from_polar(magnitude, angle, push_start_time(c.plan, i, "mid_swing"), 0.1));
  }
  c.validate();
  return c;
}

struct PeerStats {
  std::vector<double> times;
  int solved = 0;
  double max_dx = 0.0;
};

// A QP of the loop handed to the peers, with our solution.
struct PeerQp {
  miqp::Problem problem;
  Eigen::VectorXd x;
};

}  // namespace

int cmd_bench_icp(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  Args args = bench_icp_args();
  if (!bench::parse_bench_options(args, argv, kBenchIcpUsage, out)) return 0;
  const int reps = bench::int_option(args, "reps", 20, 1);
  const int every = bench::int_option(args, "peer-every", 10, 1);
  const auto selected = bench::peer_selection(args, {"ipm", "ipopt"});
  const bool use_ipm = selected.at("ipm"), use_ipopt = selected.at("ipopt");

  fd::GaitTiming gait;
  gait.swing_time = 0.7;
  gait.transfer_time = 0.25;
  gait.final_transfer_time = 0.25;
  const ClosedLoopConfig config = bench_config(gait);
  const double dt = config.control_dt;
  RunOptions timed;
  timed.record_timeseries = false;
  timed.measure_timings = true;

  json results = json::array();
  bool header = false;
  for (const Variant& v : variants()) {
    wbc::IcpWalkingController controller(v.options);
    // The run's record: statuses, iterations, active inequalities and the plan-time shift.
    ClosedLoopResult record;
    int solved = 0, active = 0, qp_count = 0;
    long iterations = 0;
    controller.set_qp_hooks({{}, [&](const wbc::IcpFeedbackQp& qp, const wbc::FeedbackOutput& o) {
                               ++qp_count;
                               solved += o.status == miqp::Status::solved;
                               iterations += o.iterations;
                               active += qp.raw_result().active_set.inequalities.empty() ? 0 : 1;
                             }});
    record = run_closed_loop(config, controller);
    const std::size_t ticks = record.timings.tick_seconds.size();
    // Whole ticks, without hooks; the first run warms up and is not recorded.
    controller.set_qp_hooks({});
    std::vector<double> tick_times;
    tick_times.reserve(ticks * static_cast<std::size_t>(reps));
    for (int r = -1; r < reps; ++r) {
      const ClosedLoopResult run = run_closed_loop(config, controller, timed);
      if (r >= 0)
        tick_times.insert(tick_times.end(), run.timings.tick_seconds.begin(),
                          run.timings.tick_seconds.end());
    }
    // The QP alone: the clock read around the tick's feedback QP solve.
    std::vector<double> qp_times;
    qp_times.reserve(ticks * static_cast<std::size_t>(reps));
    Clock::time_point q0;
    bool recording = false;
    controller.set_qp_hooks({[&] { q0 = Clock::now(); },
                             [&](const wbc::IcpFeedbackQp&, const wbc::FeedbackOutput&) {
                               const double s = seconds(q0, Clock::now());
                               if (recording) qp_times.push_back(s);
                             }});
    for (int r = -1; r < reps; ++r) {
      recording = r >= 0;
      run_closed_loop(config, controller, timed);
    }
    // Peers on every K-th QP of one more run.
    std::vector<PeerQp> peer_qps;
    long count = 0;
    controller.set_qp_hooks({{}, [&](const wbc::IcpFeedbackQp& qp, const wbc::FeedbackOutput& o) {
                               if (count++ % every == 0 && o.status == miqp::Status::solved)
                                 peer_qps.push_back({qp.problem(), qp.raw_result().x});
                             }});
    if (use_ipm || use_ipopt) run_closed_loop(config, controller, timed);
    controller.set_qp_hooks({});
    PeerStats ipm, ipopt;
    miqp::Ipm solver;
    for (const PeerQp& pq : peer_qps) {
      if (use_ipm) {
        const auto t0 = Clock::now();
        solver.setup(pq.problem);
        const miqp::Result& res = solver.solve();
        ipm.times.push_back(seconds(t0, Clock::now()));
        if (res.status == miqp::Status::solved) {
          ++ipm.solved;
          ipm.max_dx = std::max(ipm.max_dx, (res.x - pq.x).cwiseAbs().maxCoeff());
        }
      }
      if (use_ipopt) {
        const auto t0 = Clock::now();
        const miqp::Result res = miqp::solve_ipopt(pq.problem);
        ipopt.times.push_back(seconds(t0, Clock::now()));
        if (res.status == miqp::Status::solved) {
          ++ipopt.solved;
          ipopt.max_dx = std::max(ipopt.max_dx, (res.x - pq.x).cwiseAbs().maxCoeff());
        }
      }
    }
    // Total swing shortening of the speed-ups: the controller's plan-time shift at the end.
    double shift = 0.0;
    const TimeSeries& ts = record.timeseries;
    const auto col = std::find(ts.columns.begin(), ts.columns.end(), "plan_time_shift");
    if (col != ts.columns.end() && ts.rows() > 0)
      shift = ts.values[(ts.rows() - 1) * ts.columns.size() +
                        static_cast<std::size_t>(col - ts.columns.begin())];
    if (!header) {
      out << "bench icp: " << ticks << " ticks x " << reps
          << " repetitions per variant (closed loop); peers every " << every << " ticks\n";
      out << std::left << std::setw(27) << "variant" << std::right << std::setw(9) << "qp_med"
          << std::setw(9) << "qp_p99" << std::setw(9) << "tick_med" << std::setw(9) << "tick_p99"
          << std::setw(8) << "solved" << std::setw(9) << "ipm_med" << std::setw(8) << "ratio"
          << std::setw(10) << "ipopt_med" << std::setw(8) << "ratio" << std::setw(10) << "max_dx"
          << "   (times in us)\n";
      header = true;
    }
    const double qp_med = percentile(qp_times, 0.5);
    const double tick_med = percentile(tick_times, 0.5);
    const double ipm_med = percentile(ipm.times, 0.5);
    const double ipopt_med = percentile(ipopt.times, 0.5);
    json j;
    j["variant"] = v.name;
    j["controller"] = controller.name();
    j["model"] = wbc::to_string(v.options.step_adjustment);
    j["adjusted_steps"] = v.options.adjusted_steps;
    j["slack"] = v.options.use_slack;
    j["angular_momentum"] = v.options.angular_momentum;
    j["speed_up"] = wbc::to_string(v.options.speed_up);
    j["total_swing_shortening_s"] = shift;
    j["fell"] = record.summary.fell;
    j["ticks"] = ticks;
    j["qp_solves"] = qp_count;
    j["repetitions"] = reps;
    j["qp_median_s"] = qp_med;
    j["qp_p99_s"] = percentile(qp_times, 0.99);
    j["tick_median_s"] = tick_med;
    j["tick_p99_s"] = percentile(tick_times, 0.99);
    j["solved_ticks"] = solved;
    j["ticks_with_active_inequalities"] = active;
    j["mean_active_set_changes"] =
        qp_count > 0 ? static_cast<double>(iterations) / static_cast<double>(qp_count) : 0.0;
    j["peer_ticks"] = std::max(ipm.times.size(), ipopt.times.size());
    j["ipm_median_s"] = json_number(ipm_med);
    j["ipm_ratio"] = json_number(ipm_med / qp_med);
    j["ipm_solved"] = ipm.solved;
    j["ipm_max_abs_dx"] = ipm.max_dx;
    j["ipopt_median_s"] = json_number(ipopt_med);
    j["ipopt_ratio"] = json_number(ipopt_med / qp_med);
    j["ipopt_solved"] = ipopt.solved;
    j["ipopt_max_abs_dx"] = ipopt.max_dx;
    results.push_back(j);
    const auto us = [](double s) {
      std::ostringstream o;
      if (std::isfinite(s)) {
        o << std::fixed << std::setprecision(s < 1e-4 ? 2 : 0) << 1e6 * s;
      } else {
        o << "-";
      }
      return o.str();
    };
    const auto ratio = [](double a, double b) {
      std::ostringstream o;
      if (std::isfinite(a / b)) {
        o << std::fixed << std::setprecision(0) << a / b << "x";
      } else {
        o << "-";
      }
      return o.str();
    };
    std::ostringstream dx;
    dx << std::scientific << std::setprecision(1) << std::max(ipm.max_dx, ipopt.max_dx);
    out << std::left << std::setw(27) << v.name << std::right << std::setw(9) << us(qp_med)
        << std::setw(9) << us(j["qp_p99_s"].get<double>()) << std::setw(9) << us(tick_med)
        << std::setw(9) << us(j["tick_p99_s"].get<double>()) << std::setw(8)
        << (std::to_string(qp_count > 0 ? solved * 100 / qp_count : 0) + "%") << std::setw(9)
        << us(ipm_med) << std::setw(8) << ratio(ipm_med, qp_med) << std::setw(10) << us(ipopt_med)
        << std::setw(8) << ratio(ipopt_med, qp_med) << std::setw(10) << dx.str() << "\n";
  }
  if (args.has("json")) {
    json doc;
    doc["scenario"] = {{"robot", config.robot.name},
                       {"steps", config.plan.steps.size()},
                       {"step_length_m", 0.3},
                       {"swing_s", gait.swing_time},
                       {"transfer_s", gait.transfer_time},
                       {"control_dt_s", dt},
                       {"pushes", config.pushes.size()},
                       {"closed_loop", true},
                       {"repetitions", reps},
                       {"peer_every", every}};
    doc["targets"] = {{"simple_qp_median_s", 3e-6}, {"simple_tick_median_s", 10e-6}};
    doc["results"] = results;
    std::ofstream f(args.get("json", ""));
    if (!f) {
      err << "fmpc bench icp: cannot write " << args.get("json", "") << "\n";
      return 2;
    }
    f << doc.dump(2) << "\n";
  }
  return 0;
}

}  // namespace fmpc::experiments
