/// @file bench_mpc.cpp
/// `fmpc bench mpc [--steps 1,2,4] [--peer bonmin] [--json OUT] [--export-cbf DIR]`: the MPC's
/// solve times over every tick of a closed-loop walk (6 steps of 0.3 m, 1.5 s steps, 0.375 s
/// double support, ESCHER-like, Table 2.2 weights with m from --steps, a 270 N forward push of
/// 0.1 s midway through the third step). Our branch-and-bound is timed in the loop (previous
/// solution as incumbent, as the controller runs it); the peer solves exactly the same MIQCPs
/// afterwards. The loop is the closed-loop runner (closed_loop.hpp) with the reduced-order
/// simulator, as `fmpc sim data/sims/escher_mpc_push_forward_270n.yaml` runs it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "bench_util.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/miqp/bonmin_adapter.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/mpc/receding_horizon.hpp"
#include "fmpc/mpc/walking_controller.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;
namespace fd = fmpc::dynamics;
using nlohmann::json;

const char* kUsage =
    "usage: fmpc bench mpc [--steps 1,2,4] [--peer bonmin] [--json OUT] [--export-cbf DIR]\n"
    "Closed-loop 6-step 0.3 m walk (1.5 s steps, 0.375 s double support, ESCHER-like, Table 2.2\n"
    "weights) with a 270 N forward push of 0.1 s midway through the third step, once per m of\n"
    "--steps. Every MPC tick's MIQCP is solved by our branch-and-bound in the loop (previous\n"
    "solution as incumbent) and, with --peer bonmin, by Bonmin on exactly the same problems.\n"
    "Rows: bnb (in the loop, warm), bnb_cold (the same problems, no incumbent), bnb_nom (no\n"
    "previous solution, the nominal point as the first incumbent), bonmin.\n"
    "Prints median, p90 and max solve time, nodes and gap per (m, solver); --json OUT writes\n"
    "{\"results\": [{\"steps\", \"solver\", \"ticks\", \"median_s\", \"p90_s\", \"max_s\",\n"
    "\"max_gap\", \"median_nodes\", ...}]}; the bnb rows add tick_median_s, tick_p99_s and\n"
    "tick_max_s (the whole adapter tick that solved: build, setup, solve, decode) and\n"
    "tick_cpu_median_s, tick_cpu_p99_s, tick_cpu_max_s (the same ticks in thread CPU time).\n"
    "The loop: the closed-loop runner with the reduced-order simulator and the MPC adapter\n"
    "(as fmpc sim data/sims/escher_mpc_push_forward_270n.yaml). Solve times are measured\n"
    "wall-clock times of the solver only; the loop itself never reads the clock.\n";

Args bench_args() {
  Args a;
  a.option("steps", true, "comma-separated window sizes m (default 1,2,4)")
      .option("peer", true, "bonmin: also solve every MIQCP with Bonmin")
      .option("json", true, "write the results as JSON")
      .option("export-cbf", true, "write every MIQCP as CBF into this folder")
      .option("node-limit", true, "B&B node budget per solve (default 100000)")
      .option("help", false, "show this help");
  return a;
}

std::vector<int> parse_steps(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < 1 || v > 12) {
      throw UsageError("--steps: expected comma-separated integers in [1, 12], got " + s);
    }
    out.push_back(static_cast<int>(v));
  }
  if (out.empty()) throw UsageError("--steps: expected at least one value, got " + s);
  return out;
}

struct Stats {
  double median = 0.0, p90 = 0.0, p99 = 0.0, max = 0.0;
};

Stats stats(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  s.median = bench::percentile(v, 0.5);
  s.p90 = bench::percentile(v, 0.9);
  s.p99 = bench::percentile(v, 0.99);
  s.max = bench::max_of(v);
  return s;
}

// The keys every row of the JSON has: the window size, the solver, how many problems it solved,
// its solve times, median nodes and how many solves were proven optimal.
json result_row(int m, const char* solver, std::size_t ticks, const Stats& times,
                double median_nodes, long optimal) {
  return {{"steps", m},
          {"solver", solver},
          {"ticks", ticks},
          {"median_s", times.median},
          {"p90_s", times.p90},
          {"max_s", times.max},
          {"median_nodes", median_nodes},
          {"optimal", optimal}};
}

// Forwards to the MPC adapter and records the thread CPU time of every tick, next to the
// runner's wall-clock tick times: on a machine shared with other jobs the wall-clock maxima are
// mostly preemptions, which the CPU time of the ticking thread does not count.
class CpuTimedController : public fd::WalkingController {
 public:
  explicit CpuTimedController(fd::WalkingController& inner) : inner_(inner) {}
  std::string name() const override { return inner_.name(); }
  void reset(const fd::ControllerContext& context) override {
    cpu_seconds.clear();
    inner_.reset(context);
  }
  fd::WalkingCommand tick(const fd::WalkingObservation& observation) override {
    const double t0 = bench::thread_cpu_seconds();
    fd::WalkingCommand cmd = inner_.tick(observation);
    cpu_seconds.push_back(bench::thread_cpu_seconds() - t0);
    return cmd;
  }
  std::vector<std::string> extra_columns() const override { return inner_.extra_columns(); }
  std::vector<double> cpu_seconds;

 private:
  fd::WalkingController& inner_;
};

struct Collected {
  miqp::Problem problem;
  double objective = 0.0;
  Eigen::VectorXd nominal;  ///< the problem's nominal point (nominal steps and segments)
};

struct RunOut {
  std::vector<Collected> problems;
  std::vector<double> times, gaps, nodes, tick_times, tick_cpu_times;
  long optimal = 0, failed = 0;
  long cache_hits = 0, cache_misses = 0;  ///< ξ_f reused / recomputed (mpc::MpcBuildCache)
  double max_adjustment = 0.0;
  bool fell = false;
};

RunOut closed_loop(int m, long node_limit, const std::string& cbf_dir) {
  // The closed loop of data/sims/escher_mpc_push_forward_270n.yaml, built in memory: the
  // committed runner (run_closed_loop) with the reduced-order simulator and the MPC adapter.
  fd::GaitTiming timing;
  timing.swing_time = 1.125;
  timing.transfer_time = 0.375;
  timing.final_transfer_time = 0.5;
  ClosedLoopConfig config;
  config.scenario = "bench_mpc_push_forward_270n";
  config.robot = fd::escher_like();
  config.plan = fd::straight_walking(6, 0.3, 0.25, timing);
  config.pushes.push_back(
      sim::Push{Eigen::Vector2d(270.0, 0.0), push_start_time(config.plan, 2, "mid_swing"), 0.1});
  config.validate();
  mpc::MpcControllerOptions options;
  options.settings.weights = mpc::table_2_2();
  options.settings.weights.steps = m;
  options.settings.bnb.node_limit = node_limit;
  mpc::MpcWalkingController controller(options);
  RunOut out;
  if (!cbf_dir.empty()) fs::create_directories(cbf_dir);
  controller.set_observer(
      [&](const mpc::MpcProblem& p, const mpc::MpcSolution& sol, const mpc::SolveRecord& rec) {
        out.problems.push_back({p.problem, sol.objective, p.nominal_point()});
        out.times.push_back(rec.solve_time_s);
        out.gaps.push_back(sol.gap);
        out.nodes.push_back(static_cast<double>(sol.nodes));
        if (sol.status == miqp::MipStatus::optimal) {
          ++out.optimal;
        } else {
          ++out.failed;
        }
        if (!cbf_dir.empty()) {
          char name[64];
          std::snprintf(name, sizeof(name), "m%d_%05zu.cbf", m, out.problems.size() - 1);
          mpc::export_cbf(p, (fs::path(cbf_dir) / name).string());
        }
      });
  // Wall time of each tick that solved (problem build + solve + decode), from the runner's
  // timings of every tick: a solve requested at t was computed in the tick at t. Reported only.
  RunOptions run_options;
  run_options.record_timeseries = false;
  run_options.measure_timings = true;
  CpuTimedController timed(controller);
  const ClosedLoopResult result = run_closed_loop(config, timed, run_options);
  const std::vector<double>& ticks = result.timings.tick_seconds;
  for (const mpc::SolveRecord& rec : controller.controller()->records()) {
    const auto k = static_cast<std::size_t>(std::llround(rec.request_time / config.control_dt));
    if (k < ticks.size()) out.tick_times.push_back(ticks[k]);
    if (k < timed.cpu_seconds.size()) out.tick_cpu_times.push_back(timed.cpu_seconds[k]);
  }
  out.cache_hits = controller.controller()->build_cache().hits;
  out.cache_misses = controller.controller()->build_cache().misses;
  out.max_adjustment = result.summary.max_step_adjustment_m;
  out.fell = result.summary.fell;
  return out;
}

}  // namespace

int cmd_bench_mpc(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  Args args = bench_args();
  if (!bench::parse_bench_options(args, argv, kUsage, out)) return 0;
  const std::vector<int> steps = parse_steps(args.get("steps", "1,2,4"));
  const std::string peer = args.get("peer", "");
  if (!peer.empty() && peer != "bonmin") {
    throw UsageError("--peer: expected bonmin, got " + peer);
  }
  const int node_limit = bench::int_option(args, "node-limit", 100000, 1);
  const std::string cbf = args.get("export-cbf", "");

  json results = json::array();
  out << std::left << std::setw(4) << "m" << std::setw(9) << "solver" << std::setw(7) << "ticks"
      << std::setw(12) << "median_ms" << std::setw(10) << "p90_ms" << std::setw(10) << "max_ms"
      << std::setw(11) << "max_gap" << std::setw(9) << "nodes"
      << "notes\n";
  int rc = 0;
  for (int m : steps) {
    const RunOut run = closed_loop(m, node_limit, cbf);
    const Stats t = stats(run.times);
    const Stats nd = stats(run.nodes);
    const Stats tick = stats(run.tick_times);
    const Stats tick_cpu = stats(run.tick_cpu_times);
    double cold_median = 0.0;
    const double max_gap =
        run.gaps.empty() ? 0.0 : *std::max_element(run.gaps.begin(), run.gaps.end());
    auto print = [&](const char* solver, std::size_t ticks, const Stats& ts, double gap,
                     double nodes, const std::string& notes) {
      out << std::left << std::setw(4) << m << std::setw(9) << solver << std::setw(7) << ticks
          << std::setw(12) << std::setprecision(4) << ts.median * 1e3 << std::setw(10)
          << ts.p90 * 1e3 << std::setw(10) << ts.max * 1e3 << std::setw(11) << std::setprecision(2)
          << gap << std::setw(9) << nodes << notes << "\n";
    };
    std::ostringstream notes;
    notes << run.optimal << " optimal, " << run.failed << " not; tick (build+solve) median "
          << std::setprecision(3) << tick.median * 1e3 << " ms, max " << tick.max * 1e3
          << " ms, p99 " << tick.p99 * 1e3 << " ms (thread CPU time: median "
          << tick_cpu.median * 1e3 << " ms, max " << tick_cpu.max * 1e3
          << " ms); window-end DCM reused in " << run.cache_hits << " of "
          << run.cache_hits + run.cache_misses << " builds; max step adjustment "
          << std::setprecision(3) << run.max_adjustment * 100 << " cm; "
          << (run.fell ? "FELL" : "kept walking");
    print("bnb", run.times.size(), t, max_gap, nd.median, notes.str());
    json bnb_row = result_row(m, "bnb", run.times.size(), t, nd.median, run.optimal);
    bnb_row.update({{"max_gap", json_number(max_gap)},
                    {"median_tick_s", tick.median},
                    {"max_tick_s", tick.max},
                    {"tick_median_s", tick.median},
                    {"tick_p99_s", tick.p99},
                    {"tick_max_s", tick.max},
                    {"tick_cpu_median_s", tick_cpu.median},
                    {"tick_cpu_p99_s", tick_cpu.p99},
                    {"tick_cpu_max_s", tick_cpu.max},
                    {"build_cache_hits", run.cache_hits},
                    {"build_cache_misses", run.cache_misses},
                    {"max_step_adjustment_m", run.max_adjustment},
                    {"fell", run.fell},
                    {"warm_start", true}});
    results.push_back(bnb_row);
    if (run.failed > 0) rc = 1;
    {
      // The same MIQCPs re-solved by our B&B without the incumbent (as Bonmin gets them).
      std::vector<double> ct, cn, cg;
      long optimal = 0;
      for (const Collected& c : run.problems) {
        miqp::BranchAndBound bnb;
        bnb.setup(c.problem, mpc::default_bnb_settings());
        const miqp::BnbResult& r = bnb.solve();
        ct.push_back(r.solve_time_s);
        cn.push_back(static_cast<double>(r.nodes));
        cg.push_back(r.gap);
        if (r.status == miqp::MipStatus::optimal) ++optimal;
      }
      const Stats st = stats(ct), sn = stats(cn);
      const double g = cg.empty() ? 0.0 : *std::max_element(cg.begin(), cg.end());
      print("bnb_cold", ct.size(), st, g, sn.median,
            std::to_string(optimal) + " optimal; no incumbent, same problems");
      json cold_row = result_row(m, "bnb_cold", ct.size(), st, sn.median, optimal);
      cold_row.update({{"max_gap", json_number(g)}, {"warm_start", false}});
      results.push_back(cold_row);
      cold_median = st.median;
      // Again without the previous solution, but with the nominal point as the first incumbent
      // (what mpc::solve does when the window changed).
      std::vector<double> nt, nn;
      long nopt = 0;
      for (const Collected& c : run.problems) {
        miqp::BranchAndBound bnb;
        bnb.setup(c.problem, mpc::default_bnb_settings());
        bnb.set_incumbent(c.nominal);
        const miqp::BnbResult& r = bnb.solve();
        nt.push_back(r.solve_time_s);
        nn.push_back(static_cast<double>(r.nodes));
        if (r.status == miqp::MipStatus::optimal) ++nopt;
      }
      const Stats snt = stats(nt), snn = stats(nn);
      print("bnb_nom", nt.size(), snt, 0.0, snn.median,
            std::to_string(nopt) + " optimal; nominal point as the first incumbent");
      json nominal_row = result_row(m, "bnb_nominal", nt.size(), snt, snn.median, nopt);
      nominal_row["warm_start"] = false;
      results.push_back(nominal_row);
    }
    if (peer == "bonmin") {
      std::vector<double> times, nodes, gaps;
      double max_diff = 0.0;
      double max_rel = 0.0;  // |bonmin - bnb| / |bnb|, not floored at 1
      long optimal = 0;
      miqp::BonminSettings bs;
      for (const Collected& c : run.problems) {
        const miqp::BnbResult r = miqp::solve_bonmin(c.problem, bs);
        times.push_back(r.solve_time_s);
        nodes.push_back(static_cast<double>(r.nodes));
        gaps.push_back(r.gap);
        if (r.status == miqp::MipStatus::optimal) {
          ++optimal;
          max_diff = std::max(max_diff,
                              (r.objective - c.objective) / std::max(1.0, std::abs(c.objective)));
          max_rel = std::max(max_rel, std::abs(r.objective - c.objective) /
                                          std::max(1e-12, std::abs(c.objective)));
        }
      }
      const Stats bt = stats(times);
      const Stats bn = stats(nodes);
      const double bgap = gaps.empty() ? 0.0 : *std::max_element(gaps.begin(), gaps.end());
      std::ostringstream bnotes;
      bnotes << optimal << " optimal; median ratio bonmin/bnb " << std::setprecision(3)
             << (t.median > 0 ? bt.median / t.median : 0.0) << ", bonmin/bnb_cold "
             << (cold_median > 0 ? bt.median / cold_median : 0.0)
             << "; max (bonmin - bnb) objective / max(1,|obj|) " << std::setprecision(2) << max_diff
             << ", max |bonmin - bnb| / |bnb| " << max_rel;
      print("bonmin", times.size(), bt, bgap, bn.median, bnotes.str());
      json bonmin_row = result_row(m, "bonmin", times.size(), bt, bn.median, optimal);
      bonmin_row.update({{"max_gap", json_number(bgap)},
                         {"max_rel_objective_above_bnb", max_diff},
                         {"max_rel_objective_difference", max_rel}});
      results.push_back(bonmin_row);
    }
  }
  if (args.has("json") &&
      !bench::write_json_file(
          args.get("json", ""),
          json{{"benchmark", "mpc"},
               {"scenario", "6 x 0.3 m, 1.5 s steps, 270 N forward push, Table 2.2"},
               {"results", results}},
          1, "fmpc bench mpc", err))
    return 2;
  return rc;
}

}  // namespace fmpc::experiments
