#pragma once
/// @file walking_loop.hpp
/// What the two closed-loop walks share (docs/closed_loop.md): the reduced-order runner
/// (closed_loop.cpp) and the full stack on the rigid body (rigid_walk.cpp) reset the walking
/// controller the same way, hold the same command until the first one arrives, delay commands
/// by the simulated latency, count solves, write the same leading timeseries columns and the
/// same per-step records; and the run writers open their output files and write their CSV the
/// same way. Internal to experiments/ (not installed).
#include <cstddef>
#include <deque>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "fmpc/dynamics/walking_controller.hpp"
#include "fmpc/experiments/closed_loop.hpp"

namespace fmpc::experiments {

/// Resets `controller` for `config`'s robot, plan, period and latency from the initial
/// observation; returns the context it was given.
dynamics::ControllerContext reset_walking_controller(const ClosedLoopConfig& config,
                                                     dynamics::WalkingController& controller,
                                                     const dynamics::WalkingObservation& initial);

/// A run's result before the loop: the summary's controller, scenario, simulator (`reduced` or
/// `rigid_body`) and ω mode, and when `options` records the timeseries its columns: the
/// standard ones, the runner's, `simulator_columns`, then the controller's extras.
ClosedLoopResult start_walking_result(const ClosedLoopConfig& config,
                                      const dynamics::WalkingController& controller,
                                      const RunOptions& options, const std::string& simulator,
                                      const std::vector<std::string>& simulator_columns);

/// Ticks the controller on `observation`: the tick's wall time into the result's timings when
/// `options` measures them, solves and failed solves into its summary. Throws std::logic_error
/// when the command's extras do not match the controller's `extra_columns` (`extra_count`).
dynamics::WalkingCommand tick_walking_controller(dynamics::WalkingController& controller,
                                                 const dynamics::WalkingObservation& observation,
                                                 const RunOptions& options, std::size_t extra_count,
                                                 ClosedLoopResult& result);

/// Appends a timeseries row of a tick: the runner's columns (append_runner_row),
/// `simulator_columns` NaNs for the simulator to fill in after its step, then the command's
/// extras (NaN when it has none). Returns the index of the row's first value.
std::size_t append_walking_row(TimeSeries& timeseries, const dynamics::WalkingObservation& obs,
                               const dynamics::WalkingCommand& cmd, const Eigen::Vector2d& cop,
                               const Eigen::Vector2d& cmp, const Eigen::Vector2d& push,
                               std::size_t simulator_columns, std::size_t extra_count);

/// The commands on their way to the robot: each applies `delay` ticks of the simulator after the
/// controller computed it. Until the first one arrives the robot holds its CoP (and CMP) under
/// the initial CoM, tracking the initial DCM.
class DelayedCommands {
 public:
  explicit DelayedCommands(const dynamics::WalkingObservation& initial);
  /// Sends `cmd`, computed at simulator step `k`, to apply from step `k + delay` on.
  void send(long k, long delay, dynamics::WalkingCommand cmd);
  /// The command in force at simulator step `k` (every command due by then applied in order).
  const dynamics::WalkingCommand& at(long k);
  /// The command in force since the last at().
  const dynamics::WalkingCommand& current() const { return current_; }

 private:
  dynamics::WalkingCommand current_;
  std::deque<std::pair<long, dynamics::WalkingCommand>> pending_;
};

/// The record of step `index` of `plan` before the run: index, side and nominal pose; planned
/// and achieved NaN, not landed.
StepRecord nominal_step_record(const dynamics::FootstepPlan& plan, std::size_t index);

/// Raises the summary's largest step adjustment to the horizontal distance of a landed step's
/// achieved position from its nominal one.
void note_step_adjustment(ClosedLoopSummary& summary, const StepRecord& step);

/// The q-quantile (0 <= q <= 1) of `sorted` as the timings files report it: the order statistic
/// at floor(q n), the largest for q = 1. `sorted` must be ascending and not empty.
double order_statistic(const std::vector<double>& sorted, double q);

/// Opens `dir`/`name` for writing; throws std::runtime_error("cannot write PATH") when it cannot.
std::ofstream open_run_file(const std::string& dir, const std::string& name);

/// Writes `timeseries` as CSV: its header, then a line per row with each value as `cell` gives
/// it.
void write_timeseries_csv(std::ostream& out, const TimeSeries& timeseries,
                          std::string (*cell)(double));

}  // namespace fmpc::experiments
