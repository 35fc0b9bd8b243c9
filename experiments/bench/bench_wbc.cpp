// Whole-body controller benchmark on the 36-DoF Atlas-like robot. The walk of
// experiments/src/bench/wbc_walk.hpp (the one `fmpc bench wbc` times; here four 0.15 m steps with
// bent legs, the simulator at 2e-4 s) is recorded once; then the recorded sensor readings are
// replayed, tick by tick, through a fresh copy of the same controller stack (ICP planner, ICP
// feedback CMP, WholeBodyController), so what is timed is the code the closed loop runs:
//
//   BM_WbcTick        the whole control tick (ICP reference and feedback, kinematics and
//                     dynamics, tasks, null space, QP from the previous tick's active set,
//                     inverse dynamics)
//   BM_WbcQpHot       the QP stage of each replayed tick (WholeBodyQp's reduced QP, active-set
//                     update and solve from the previous tick's working set), timed by the QP
//                     hooks
//   BM_WbcQpCold      the same stage with the hot-start state dropped before each tick
//                     (active-set setup and a cold solve)
//   BM_WbcQpIpm       the recorded ticks' QPs (WholeBodyQp::problem) by our interior point
//                     (dense KKT, setup + solve)
//   BM_WbcQpIpopt     every 20th of them by Ipopt
//
// Each reports median_us and p99_us of the per-call thread CPU times over the run (for the QP
// stage benchmarks an iteration is one replayed tick, of which only the QP stage is counted), and
// max_obj_rel_diff, the largest relative objective difference against the recorded walk's
// active-set optimum. Run:
//
//   bench_wbc --benchmark_min_time=2 --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "bench/bench_util.hpp"
#include "bench/wbc_walk.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fw = fmpc::wbc;
namespace ww = fmpc::experiments::wbc_walk;
using fmpc::experiments::bench::thread_cpu_seconds;

double objective_of(const fw::WholeBodyQp& qp) {
  Eigen::VectorXd x(qp.num_vars());
  x << qp.solution().vdot, qp.solution().rho;
  return 0.5 * x.dot(qp.hessian() * x) + qp.gradient().dot(x);
}

double rel_diff(double a, double ref) { return std::abs(a - ref) / std::max(1.0, std::abs(ref)); }

const fd::Model& model() {
  static const fd::Model m =
      fd::load_urdf(std::string(FMPC_SOURCE_DIR) + "/data/robots/atlas.urdf");
  return m;
}

const ww::Walk& walk() {
  static const ww::Walk w = [] {
    ww::WalkSpec spec;
    spec.straight_legs = false;
    spec.sim_step = 2.0e-4;
    return ww::make_walk(model(), spec);
  }();
  return w;
}

// The recorded walk, with every tick's QP as a problem for the peers and its active-set optimum.
struct Recorded {
  ww::Recording recording;
  std::vector<fmpc::miqp::Problem> problems;
  std::vector<double> objectives;  // ½xᵀHx + gᵀx of the tick's solution
};

const Recorded& recorded() {
  static const Recorded rec = [] {
    Recorded r;
    r.recording = ww::record(walk(), [&r](int, ww::Stack& stack) {
      const fw::WholeBodyQp& qp = stack.wbc().qp();
      r.problems.push_back(qp.problem());
      r.objectives.push_back(objective_of(qp));
    });
    return r;
  }();
  return rec;
}

void report(benchmark::State& state, std::vector<double>& us) {
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  state.counters["samples"] = static_cast<double>(us.size());
}

// Per-call times on this thread's CPU clock [us].
double thread_cpu_us() { return 1e6 * thread_cpu_seconds(); }

bool usable(benchmark::State& state, const Recorded& r) {
  if (r.recording.fell) state.SkipWithError("the recorded walk fell");
  return !r.recording.fell && r.recording.ticks() > 0;
}

void BM_WbcTick(benchmark::State& state) {
  const Recorded& r = recorded();
  if (!usable(state, r)) return;
  ww::Replay replay(walk(), r.recording);
  std::vector<double> us;
  for (auto _ : state) {
    const double t0 = thread_cpu_us();
    benchmark::DoNotOptimize(replay.next().data());
    us.push_back(thread_cpu_us() - t0);
  }
  report(state, us);
  state.counters["identical"] = replay.identical();
}
BENCHMARK(BM_WbcTick)->Unit(benchmark::kMicrosecond);

// The QP stage of the replayed ticks, hot (as the closed loop runs it) or cold.
void run_qp_stage(benchmark::State& state, bool hot) {
  const Recorded& r = recorded();
  if (!usable(state, r)) return;
  ww::Replay replay(walk(), r.recording);
  replay.set_cold(!hot);
  std::vector<double> us;
  double t0 = 0.0;
  replay.set_qp_hooks({[&] { t0 = thread_cpu_us(); }, [&] { us.push_back(thread_cpu_us() - t0); }});
  int failed = 0;
  double max_diff = 0.0, iterations = 0.0, hot_started = 0.0, vars = 0.0;
  for (auto _ : state) {
    replay.next();
    const fw::WholeBodyQp& qp = replay.stack().wbc().qp();
    const fw::WbcSolution& sol = qp.solution();
    failed += sol.status != fw::WbcStatus::solved;
    iterations += sol.iterations;
    hot_started += sol.hot_started;
    vars += qp.num_vars();
    if (sol.status == fw::WbcStatus::solved) {
      max_diff = std::max(
          max_diff,
          rel_diff(objective_of(qp), r.objectives[static_cast<std::size_t>(replay.index())]));
    }
  }
  report(state, us);
  const double calls = std::max(1.0, static_cast<double>(state.iterations()));
  state.counters["failed"] = failed;
  state.counters["max_obj_rel_diff"] = max_diff;
  state.counters["mean_changes"] = iterations / calls;
  state.counters["hot_started"] = hot_started / calls;
  state.counters["mean_vars"] = vars / calls;
}

void BM_WbcQpHot(benchmark::State& state) { run_qp_stage(state, true); }
void BM_WbcQpCold(benchmark::State& state) { run_qp_stage(state, false); }
BENCHMARK(BM_WbcQpHot)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WbcQpCold)->Unit(benchmark::kMicrosecond);

void run_peer(benchmark::State& state, bool ipopt) {
  const Recorded& r = recorded();
  if (!usable(state, r)) return;
  const std::size_t stride = ipopt ? 20 : 1;
  std::vector<double> us;
  std::size_t k = 0;
  int failed = 0;
  double max_diff = 0.0;
  for (auto _ : state) {
    if (k >= r.problems.size()) k = 0;
    const double t0 = thread_cpu_us();
    const fmpc::miqp::Result res =
        ipopt ? fmpc::miqp::solve_ipopt(r.problems[k]) : fmpc::miqp::solve_ipm(r.problems[k]);
    us.push_back(thread_cpu_us() - t0);
    const bool ok =
        res.status == fmpc::miqp::Status::solved || res.status == fmpc::miqp::Status::almost_solved;
    failed += !ok;
    if (ok) max_diff = std::max(max_diff, rel_diff(res.info.objective, r.objectives[k]));
    k += stride;
  }
  report(state, us);
  state.counters["failed"] = failed;
  state.counters["max_obj_rel_diff"] = max_diff;
}

void BM_WbcQpIpm(benchmark::State& state) { run_peer(state, false); }
void BM_WbcQpIpopt(benchmark::State& state) { run_peer(state, true); }
BENCHMARK(BM_WbcQpIpm)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WbcQpIpopt)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
