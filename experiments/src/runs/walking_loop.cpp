// The pieces both closed-loop walks share (walking_loop.hpp).
#include "runs/walking_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "fmpc/mpc/walking_controller.hpp"

namespace fmpc::experiments {

namespace fd = fmpc::dynamics;

fd::ControllerContext reset_walking_controller(const ClosedLoopConfig& config,
                                               fd::WalkingController& controller,
                                               const fd::WalkingObservation& initial) {
  fd::ControllerContext ctx;
  ctx.robot = config.robot;
  ctx.plan = config.plan;
  ctx.control_dt = config.control_dt;
  ctx.latency = config.latency;
  ctx.initial = initial;
  controller.reset(ctx);
  return ctx;
}

ClosedLoopResult start_walking_result(const ClosedLoopConfig& config,
                                      const fd::WalkingController& controller,
                                      const RunOptions& options, const std::string& simulator,
                                      const std::vector<std::string>& simulator_columns) {
  ClosedLoopResult res;
  ClosedLoopSummary& s = res.summary;
  s.controller = controller.name();
  s.scenario = config.scenario;
  s.simulator = simulator;
  if (const mpc::MpcControllerOptions* o = config.mpc())
    s.omega_mode = mpc::to_string(o->omega_mode);
  if (options.record_timeseries) {
    std::vector<std::string>& cols = res.timeseries.columns;
    cols = standard_columns();
    cols.insert(cols.end(), runner_columns().begin(), runner_columns().end());
    cols.insert(cols.end(), simulator_columns.begin(), simulator_columns.end());
    const std::vector<std::string> extras = controller.extra_columns();
    cols.insert(cols.end(), extras.begin(), extras.end());
  }
  return res;
}

fd::WalkingCommand tick_walking_controller(fd::WalkingController& controller,
                                           const fd::WalkingObservation& observation,
                                           const RunOptions& options, std::size_t extra_count,
                                           ClosedLoopResult& result) {
  const auto t0 = std::chrono::steady_clock::now();
  fd::WalkingCommand cmd = controller.tick(observation);
  if (options.measure_timings) {
    const auto t1 = std::chrono::steady_clock::now();
    result.timings.tick_seconds.push_back(std::chrono::duration<double>(t1 - t0).count());
  }
  ClosedLoopSummary& s = result.summary;
  if (cmd.solved) ++s.solves;
  if (cmd.solved && cmd.solve_failed) ++s.failed_solves;
  if (!cmd.extras.empty() && cmd.extras.size() != extra_count)
    throw std::logic_error("controller " + s.controller + ": extras has " +
                           std::to_string(cmd.extras.size()) + " values for " +
                           std::to_string(extra_count) + " columns");
  return cmd;
}

std::size_t append_walking_row(TimeSeries& timeseries, const fd::WalkingObservation& obs,
                               const fd::WalkingCommand& cmd, const Eigen::Vector2d& cop,
                               const Eigen::Vector2d& cmp, const Eigen::Vector2d& push,
                               std::size_t simulator_columns, std::size_t extra_count) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double>& v = timeseries.values;
  const std::size_t row = v.size();
  append_runner_row(v, obs, cmd, cop, cmp, push);
  v.resize(v.size() + simulator_columns, nan);
  for (std::size_t e = 0; e < extra_count; ++e)
    v.push_back(cmd.extras.empty() ? nan : cmd.extras[e]);
  return row;
}

DelayedCommands::DelayedCommands(const fd::WalkingObservation& initial) {
  current_.cop = initial.com.head<2>();
  current_.cmp = current_.cop;
  current_.dcm_ref = initial.dcm.head<2>();
  current_.vrp_ref = current_.cop;
}

void DelayedCommands::send(long k, long delay, fd::WalkingCommand cmd) {
  pending_.emplace_back(k + delay, std::move(cmd));
}

const fd::WalkingCommand& DelayedCommands::at(long k) {
  while (!pending_.empty() && pending_.front().first <= k) {
    current_ = std::move(pending_.front().second);
    pending_.pop_front();
  }
  return current_;
}

StepRecord nominal_step_record(const fd::FootstepPlan& plan, std::size_t index) {
  const fd::Step& st = plan.steps[index];
  StepRecord r;
  r.index = index;
  r.side = st.side;
  r.nominal = Eigen::Vector3d(st.position.x(), st.position.y(), st.yaw);
  r.planned = r.achieved = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  return r;
}

void note_step_adjustment(ClosedLoopSummary& summary, const StepRecord& step) {
  summary.max_step_adjustment_m = std::max(
      summary.max_step_adjustment_m, (step.achieved.head<2>() - step.nominal.head<2>()).norm());
}

double order_statistic(const std::vector<double>& sorted, double q) {
  return sorted[std::min(sorted.size() - 1,
                         static_cast<std::size_t>(q * static_cast<double>(sorted.size())))];
}

std::ofstream open_run_file(const std::string& dir, const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(dir) / name;
  std::ofstream f(p);
  if (!f) throw std::runtime_error("cannot write " + p.string());
  return f;
}

void write_timeseries_csv(std::ostream& out, const TimeSeries& timeseries,
                          std::string (*cell)(double)) {
  const std::size_t nc = timeseries.columns.size();
  for (std::size_t c = 0; c < nc; ++c) out << (c ? "," : "") << timeseries.columns[c];
  out << "\n";
  for (std::size_t r = 0; r < timeseries.rows(); ++r) {
    for (std::size_t c = 0; c < nc; ++c)
      out << (c ? "," : "") << cell(timeseries.values[r * nc + c]);
    out << "\n";
  }
}

}  // namespace fmpc::experiments
