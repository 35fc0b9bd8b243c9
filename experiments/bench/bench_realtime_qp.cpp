// Real-time QP benchmark: dense strictly convex QPs of the ICP feedback size (n = 6, m = 12
// inequalities) and of a whole-body size (n = 60, m = 120), solved hot (gradient perturbed by 1%
// between solves, previous active set) and cold by the Goldfarb-Idnani active-set solver, and by
// the interior point (dense KKT, set up once, update_q then solve) and Ipopt as in-process peers.
//
//   bench_realtime_qp --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
//
// The QPs plant an optimum with a chosen number of active inequalities (3 of 12 for n = 6, 20
// of 120 for n = 60): x*, an active set S with multipliers z_S > 0, b_S = A_S x*, the other rows
// with slack, g = -(Hx* + A_Sᵀz_S). Each perturbation rescales the nominal g entrywise by
// (1 + 0.01 ξ), ξ ~ N(0, 1); 64 perturbed gradients are drawn once and cycled.

#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <random>
#include <stdexcept>
#include <vector>

#include "fmpc/miqp/active_set.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/miqp/problem.hpp"
#include "fmpc/miqp/test_problems.hpp"

namespace {

using fmpc::miqp::ActiveSetQp;
using fmpc::miqp::Status;

struct RealtimeQp {
  Eigen::MatrixXd H, A_in, A_eq;
  Eigen::VectorXd g, b_in, b_eq;
  std::vector<Eigen::VectorXd> perturbed_g;
};

// The shared generator's QP (miqp/test_problems.hpp), then 64 linear terms perturbed by 1%
// drawn from the same stream: the changing data of a real-time loop.
RealtimeQp make_qp(int n, int m, int active, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  const fmpc::miqp::test_problems::DenseInequalityQp q =
      fmpc::miqp::test_problems::realtime_qp(n, m, active, rng);
  RealtimeQp p;
  p.H = q.H;
  p.A_in = q.G;
  p.b_in = q.h;
  p.g = q.g;
  p.A_eq.resize(0, n);
  p.b_eq.resize(0);
  for (int k = 0; k < 64; ++k) {
    Eigen::VectorXd gk = p.g;
    for (int i = 0; i < n; ++i) gk[i] *= 1.0 + 0.01 * N(rng);
    p.perturbed_g.push_back(gk);
  }
  return p;
}

const RealtimeQp& qp_for(int n) {
  static const RealtimeQp small = make_qp(6, 12, 3, 2024);
  static const RealtimeQp large = make_qp(60, 120, 20, 2025);
  return n == 6 ? small : large;
}

fmpc::miqp::Problem as_problem(const RealtimeQp& p) {
  fmpc::miqp::DenseProblem d;
  d.P = p.H;
  d.q = p.g;
  d.A = p.A_in;
  d.b = p.b_in;
  d.cones = {{fmpc::miqp::ConeType::nonnegative, static_cast<int>(p.b_in.size())}};
  return d.to_sparse();
}

void report(benchmark::State& state, long solves, long failures, long iterations, long active) {
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["iterations"] = solves ? static_cast<double>(iterations) / solves : 0.0;
  state.counters["active"] = solves ? static_cast<double>(active) / solves : 0.0;
}

// The timed loop of both active-set benchmarks: a new gradient before each solve, the solve
// warm-started from the previous active set (hot, after one nominal solve) or from scratch.
void run_active_set(benchmark::State& state, bool hot) {
  const RealtimeQp& p = qp_for(static_cast<int>(state.range(0)));
  ActiveSetQp qp;
  qp.setup(p.H, p.g, p.A_eq, p.b_eq, p.A_in, p.b_in);
  if (hot && qp.solve().status != Status::solved) state.SkipWithError("nominal QP not solved");
  std::size_t k = 0;
  long solves = 0, failures = 0, iterations = 0, active = 0;
  for (auto _ : state) {
    qp.update_g(p.perturbed_g[k]);
    const auto& r = hot ? qp.solve_hot() : qp.solve();
    benchmark::DoNotOptimize(r.x.data());
    k = (k + 1) % p.perturbed_g.size();
    ++solves;
    failures += r.status != Status::solved;
    iterations += r.iterations;
    active += static_cast<long>(r.active_set.inequalities.size());
  }
  report(state, solves, failures, iterations, active);
}

void BM_ActiveSetHot(benchmark::State& state) { run_active_set(state, true); }

void BM_ActiveSetCold(benchmark::State& state) { run_active_set(state, false); }

void BM_IpmDense(benchmark::State& state) {
  const RealtimeQp& p = qp_for(static_cast<int>(state.range(0)));
  fmpc::miqp::IpmSettings settings;
  settings.kkt = fmpc::miqp::KktBackend::dense;
  fmpc::miqp::Ipm ipm;
  ipm.setup(as_problem(p), settings);
  std::size_t k = 0;
  long solves = 0, failures = 0, iterations = 0;
  for (auto _ : state) {
    ipm.update_q(p.perturbed_g[k]);
    const auto& r = ipm.solve();
    benchmark::DoNotOptimize(r.x.data());
    k = (k + 1) % p.perturbed_g.size();
    ++solves;
    failures += r.status != Status::solved;
    iterations += r.info.iterations;
  }
  report(state, solves, failures, iterations, 0);
}

void BM_Ipopt(benchmark::State& state) {
  const RealtimeQp& p = qp_for(static_cast<int>(state.range(0)));
  fmpc::miqp::Problem problem = as_problem(p);
  std::size_t k = 0;
  long solves = 0, failures = 0, iterations = 0;
  for (auto _ : state) {
    problem.q = p.perturbed_g[k];
    const fmpc::miqp::Result r = fmpc::miqp::solve_ipopt(problem);
    benchmark::DoNotOptimize(r.x.data());
    k = (k + 1) % p.perturbed_g.size();
    ++solves;
    failures += r.status != Status::solved;
    iterations += r.info.iterations;
  }
  report(state, solves, failures, iterations, 0);
}

BENCHMARK(BM_ActiveSetHot)->Arg(6)->Arg(60)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ActiveSetCold)->Arg(6)->Arg(60)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IpmDense)->Arg(6)->Arg(60)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Ipopt)->Arg(6)->Arg(60)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
