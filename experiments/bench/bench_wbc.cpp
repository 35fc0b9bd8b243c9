// Whole-body controller benchmark on the 36-DoF Atlas-like robot. A walk (four 0.15 m steps,
// bent legs, ICP planner + ICP feedback CMP, semi-implicit rigid-body simulator at 2e-4 s, 1 kHz
// control) is run once to record every control tick's inputs and QP; then
//
//   BM_WbcTick        the whole controller tick (kinematics and dynamics, tasks, null space,
//                     QP from the previous tick's active set, inverse dynamics) replayed in order
//   BM_WbcQpHot       the recorded QPs as the tick hands them to the active set (the ρ of
//                     points without contact left out): ActiveSetQp setup + solve from the
//                     previous tick's active set (what the tick does)
//   BM_WbcQpCold      the same QPs solved cold
//   BM_WbcQpIpm       the same QPs by our interior point (dense KKT, setup + solve)
//   BM_WbcQpIpopt     every 20th QP by Ipopt
//
// Each reports median_us and p99_us of the per-call thread CPU times over the run, and
// the peers report max_obj_rel_diff, the largest relative objective difference against the
// active set. Run:
//
//   bench_wbc --benchmark_min_time=2 --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/miqp/active_set.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/sim/contact_terrain.hpp"
#include "fmpc/sim/rigid_sim.hpp"
#include "fmpc/sim/rigid_sim_humanoid.hpp"
#include "fmpc/wbc/whole_body_controller.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fs = fmpc::sim;
namespace fw = fmpc::wbc;

struct RecordedQp {
  Eigen::MatrixXd H;
  Eigen::VectorXd g, b_eq, b_in;
  Eigen::MatrixXd A_eq;
  double objective = 0.0;  // active-set optimum (½xᵀHx + gᵀx)
};

// The QP as WholeBodyQp hands it to the active set: the ρ of points without contact (no
// equality column) and their bounds left out; the same optimum with those ρ at zero.
struct ReducedQp {
  Eigen::MatrixXd H, A_eq, A_in;
  Eigen::VectorXd g, b_eq, b_in;
  std::vector<int> full_row;  // row of the full A_in of each reduced inequality row
  std::vector<int> row_of;    // reduced row of each full A_in row (-1: left out)
};

ReducedQp reduce(const RecordedQp& p, const Eigen::MatrixXd& A_in, int nv) {
  std::vector<int> cols;
  for (int c = 0; c < p.H.rows(); ++c) {
    if (c < nv || p.A_eq.col(c).cwiseAbs().maxCoeff() > 0.0) cols.push_back(c);
  }
  std::vector<int> col_of(static_cast<std::size_t>(p.H.rows()), -1);
  for (std::size_t i = 0; i < cols.size(); ++i)
    col_of[static_cast<std::size_t>(cols[i])] = static_cast<int>(i);
  ReducedQp r;
  const int n = static_cast<int>(cols.size());
  r.H.resize(n, n);
  r.g.resize(n);
  r.A_eq.resize(p.A_eq.rows(), n);
  for (int i = 0; i < n; ++i) {
    r.g[i] = p.g[cols[static_cast<std::size_t>(i)]];
    r.A_eq.col(i) = p.A_eq.col(cols[static_cast<std::size_t>(i)]);
    for (int j = 0; j < n; ++j)
      r.H(i, j) = p.H(cols[static_cast<std::size_t>(i)], cols[static_cast<std::size_t>(j)]);
  }
  r.b_eq = p.b_eq;
  r.row_of.assign(static_cast<std::size_t>(A_in.rows()), -1);
  for (int row = 0; row < A_in.rows(); ++row) {
    Eigen::Index col = 0;
    A_in.row(row).cwiseAbs().maxCoeff(&col);  // every row bounds a single variable
    if (col_of[static_cast<std::size_t>(col)] < 0) continue;
    r.row_of[static_cast<std::size_t>(row)] = static_cast<int>(r.full_row.size());
    r.full_row.push_back(row);
  }
  const int m = static_cast<int>(r.full_row.size());
  r.A_in = Eigen::MatrixXd::Zero(m, n);
  r.b_in.resize(m);
  for (int k = 0; k < m; ++k) {
    const int row = r.full_row[static_cast<std::size_t>(k)];
    for (int i = 0; i < n; ++i) r.A_in(k, i) = A_in(row, cols[static_cast<std::size_t>(i)]);
    r.b_in[k] = p.b_in[row];
  }
  return r;
}

struct Recording {
  fd::Model model;
  Eigen::VectorXd q0;
  std::vector<fw::WbcSensed> sensed;
  std::vector<fw::WbcReference> refs;
  std::vector<RecordedQp> qps;
  std::vector<ReducedQp> reduced;
  Eigen::MatrixXd A_in;
  bool fell = false;
};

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

const Recording& recording() {
  static const Recording rec = [] {
    Recording r{fd::load_urdf(std::string(FMPC_SOURCE_DIR) + "/data/robots/atlas.urdf"),
                {},
                {},
                {},
                {},
                {},
                {},
                false};
    const fd::Model& m = r.model;
    r.q0 = standing_q(m);
    fs::HumanoidSystem system(m, fs::default_foot_contacts());
    fs::RigidSimSettings ss;
    ss.integrator = fs::RigidIntegrator::semi_implicit;
    ss.fixed_step = 2.0e-4;
    ss.torque_limit = m.effort_limit;
    ss.fall_height = 0.5;
    ss.fall_tilt = 1.0;
    fs::RigidSim sim(system, fs::ContactTerrain::flat(0.0), ss);
    sim.reset(r.q0, Eigen::VectorXd::Zero(m.nv));
    fd::GaitTiming timing;
    timing.swing_time = 0.7;
    timing.transfer_time = 0.4;
    timing.final_transfer_time = 0.6;
    const fd::FootstepPlan plan = fd::straight_walking(4, 0.15, 0.178, timing);
    fd::Data d(m);
    fd::forward_kinematics(m, d, r.q0);
    const double com_height = fd::center_of_mass(m, d).z();
    const double omega = std::sqrt(9.81 / com_height);
    fd::IcpPlannerSettings ps;
    ps.omega = omega;
    ps.sole_center_x = 0.0425;
    const fd::IcpPlanner planner(plan, ps, fd::center_of_mass(m, d).head<2>());
    const std::vector<fd::Phase> phases = fd::timeline(plan);
    fw::WholeBodyController wbc(m, r.q0);
    fw::WbcSensed s;
    fw::WbcReference ref;
    ref.omega = omega;
    ref.com_height = com_height;
    std::size_t landed = 0;
    const int ticks = static_cast<int>(std::lround((plan.duration() + 0.5) / 0.001));
    for (int t = 0; t < ticks; ++t) {
      const fs::SensorReading sr = sim.sense();
      fw::WholeBodyController::state_from_base(m, sr.base_position, sr.base_orientation,
                                               sr.base_linear_velocity, sr.base_angular_velocity,
                                               sr.joint_position, sr.joint_velocity, s.q, s.v);
      s.time = sr.t;
      for (std::size_t f = 0; f < 2; ++f) {
        s.foot_normal_force[f] = sr.group_wrench[f].force.z();
        s.foot_cop[f] = sr.group_cop[f];
      }
      const fd::IcpSample ir = planner.sample(s.time);
      const Eigen::Vector2d xi = t == 0 ? ir.dcm : wbc.info().icp;
      ref.cmp = xi - ir.dcm_velocity / omega + 1.5 * (xi - ir.dcm);
      ref.desired_icp = ir.dcm;
      ref.step = fd::StepCommand{};
      if (landed < plan.steps.size()) {
        for (const fd::Phase& ph : phases) {
          if (ph.kind == fd::PhaseKind::swing && ph.step_index == landed) {
            ref.step.active = true;
            ref.step.index = landed;
            ref.step.side = plan.steps[landed].side;
            ref.step.target.position = plan.steps[landed].position;
            ref.step.target.yaw = plan.steps[landed].yaw;
            ref.step.lift_off_time = ph.t_begin;
            ref.step.touchdown_time = ph.t_end;
          }
        }
      }
      r.sensed.push_back(s);
      r.refs.push_back(ref);
      const Eigen::VectorXd tau = wbc.tick(s, ref);
      const fw::WholeBodyQp& qp = wbc.qp();
      RecordedQp rq{qp.hessian(), qp.gradient(), qp.b_eq(), qp.b_in(), qp.A_eq(), 0.0};
      Eigen::VectorXd x(qp.num_vars());
      x << qp.solution().vdot, qp.solution().rho;
      rq.objective = 0.5 * x.dot(rq.H * x) + rq.g.dot(x);
      r.qps.push_back(std::move(rq));
      if (r.A_in.size() == 0) r.A_in = qp.A_in();
      if (wbc.info().touchdown) ++landed;
      if (sim.step(tau, 0.001) != fs::RigidSimStatus::running) {
        r.fell = true;
        break;
      }
    }
    for (const RecordedQp& p : r.qps) r.reduced.push_back(reduce(p, r.A_in, m.nv));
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

// Per-call times on this thread's CPU clock: the machine is shared, and a wall clock would
// put other processes' time slices into the percentiles.
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}
double elapsed_us(double t0) { return thread_cpu_us() - t0; }

void BM_WbcTick(benchmark::State& state) {
  const Recording& r = recording();
  if (r.fell) state.SkipWithError("the recorded walk fell");
  fw::WholeBodyController wbc(r.model, r.q0);
  std::vector<double> us;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == r.sensed.size()) {
      k = 0;
      wbc.reset(0.0);
    }
    const double t0 = thread_cpu_us();
    benchmark::DoNotOptimize(wbc.tick(r.sensed[k], r.refs[k]).data());
    us.push_back(elapsed_us(t0));
    ++k;
  }
  report(state, us);
}
BENCHMARK(BM_WbcTick)->Unit(benchmark::kMicrosecond);

void run_active_set(benchmark::State& state, bool hot) {
  const Recording& r = recording();
  fmpc::miqp::ActiveSetQp qp;
  std::vector<int> warm, warm_r;  // previous working set in full A_in rows, and this QP's rows
  warm.reserve(static_cast<std::size_t>(r.A_in.rows()));
  warm_r.reserve(static_cast<std::size_t>(r.A_in.rows()));
  std::vector<double> us;
  std::size_t k = 0;
  int failed = 0;
  double max_diff = 0.0, iterations = 0.0, active = 0.0, vars = 0.0;
  for (auto _ : state) {
    if (k == r.qps.size()) {
      k = 0;
      warm.clear();
    }
    const RecordedQp& p = r.qps[k];
    const ReducedQp& rq = r.reduced[k];
    const double t0 = thread_cpu_us();
    qp.setup(rq.H, rq.g, rq.A_eq, rq.b_eq, rq.A_in, rq.b_in);
    warm_r.clear();
    for (const int row : warm) {
      const int red = rq.row_of[static_cast<std::size_t>(row)];
      if (red >= 0) warm_r.push_back(red);
    }
    const fmpc::miqp::ActiveSetResult& res =
        hot && !warm_r.empty() ? qp.solve(std::span<const int>(warm_r.data(), warm_r.size()))
                               : qp.solve();
    us.push_back(elapsed_us(t0));
    failed += res.status != fmpc::miqp::Status::solved;
    iterations += res.iterations;
    active += static_cast<double>(res.active_set.inequalities.size());
    vars += static_cast<double>(rq.H.rows());
    warm.clear();
    for (const int row : res.active_set.inequalities) {
      warm.push_back(rq.full_row[static_cast<std::size_t>(row)]);
    }
    max_diff = std::max(
        max_diff, std::abs(res.objective - p.objective) / std::max(1.0, std::abs(p.objective)));
    ++k;
  }
  report(state, us);
  state.counters["failed"] = failed;
  state.counters["max_obj_rel_diff"] = max_diff;
  const double calls = static_cast<double>(std::max<std::size_t>(1, us.size()));
  state.counters["mean_changes"] = iterations / calls;
  state.counters["mean_active"] = active / calls;
  state.counters["mean_vars"] = vars / calls;
}

void BM_WbcQpHot(benchmark::State& state) { run_active_set(state, true); }
void BM_WbcQpCold(benchmark::State& state) { run_active_set(state, false); }
BENCHMARK(BM_WbcQpHot)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WbcQpCold)->Unit(benchmark::kMicrosecond);

fmpc::miqp::Problem as_problem(const RecordedQp& p, const Eigen::MatrixXd& A_in) {
  fmpc::miqp::DenseProblem d;
  d.P = p.H;
  d.q = p.g;
  d.A.resize(p.A_eq.rows() + A_in.rows(), p.H.rows());
  d.A << p.A_eq, A_in;
  d.b.resize(d.A.rows());
  d.b << p.b_eq, p.b_in;
  d.cones = {{fmpc::miqp::ConeType::zero, static_cast<int>(p.A_eq.rows())},
             {fmpc::miqp::ConeType::nonnegative, static_cast<int>(A_in.rows())}};
  return d.to_sparse();
}

void run_peer(benchmark::State& state, bool ipopt) {
  const Recording& r = recording();
  const std::size_t stride = ipopt ? 20 : 1;
  std::vector<fmpc::miqp::Problem> problems;
  std::vector<double> objectives;
  for (std::size_t k = 0; k < r.qps.size(); k += stride) {
    problems.push_back(as_problem(r.qps[k], r.A_in));
    objectives.push_back(r.qps[k].objective);
  }
  std::vector<double> us;
  std::size_t k = 0;
  int failed = 0;
  double max_diff = 0.0;
  for (auto _ : state) {
    if (k == problems.size()) k = 0;
    const double t0 = thread_cpu_us();
    const fmpc::miqp::Result res =
        ipopt ? fmpc::miqp::solve_ipopt(problems[k]) : fmpc::miqp::solve_ipm(problems[k]);
    us.push_back(elapsed_us(t0));
    const bool ok =
        res.status == fmpc::miqp::Status::solved || res.status == fmpc::miqp::Status::almost_solved;
    failed += !ok;
    if (ok) {
      max_diff = std::max(max_diff, std::abs(res.info.objective - objectives[k]) /
                                        std::max(1.0, std::abs(objectives[k])));
    }
    ++k;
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
