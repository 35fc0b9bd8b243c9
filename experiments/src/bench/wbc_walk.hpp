#pragma once
/// @file wbc_walk.hpp
/// The walk both whole-body controller benchmarks time, `fmpc bench wbc` (bench_wbc.cpp here)
/// and the Google Benchmark experiments/bench/bench_wbc.cpp: the 36-DoF Atlas-like robot
/// walking straight on flat ground under the chapter 5 controller, with the ICP planner's
/// reference and the ICP feedback CMP as its balance layer, at 1 kHz control in the rigid-body
/// simulator's semi-implicit mode. One recorded closed loop gives every tick's sensor reading and
/// torques; a Replay feeds those readings to a fresh controller, tick by tick, so both
/// benchmarks time the same code the closed loop runs. Internal to experiments/ (not installed).
#include <Eigen/Dense>
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/sim/rigid_sim.hpp"
#include "fmpc/sim/rigid_sim_humanoid.hpp"
#include "fmpc/wbc/whole_body_controller.hpp"

namespace fmpc::experiments::wbc_walk {

/// Control period of every walk here [s].
constexpr double kControlDt = 0.001;

/// What a benchmark chooses of its walk.
struct WalkSpec {
  int steps = 4;
  double step_length = 0.15;
  /// Straight legs with the privileged configuration (5.8); false: bent legs (5.7).
  bool straight_legs = true;
  /// The simulator's fixed step [s]. At 2e-4 s the regularized friction lets the stance feet
  /// creep under the controller's forces (docs/wbc.md); 5e-5 s holds them.
  double sim_step = 5.0e-5;
  /// Control ticks to run; 0: the whole walk (the plan and 0.5 s of standing after it).
  int max_ticks = 0;
};

/// Bent-knee standing posture with flat soles on z = 0 (the start of every walk here).
Eigen::VectorXd standing_q(const dynamics::Model& model);

/// A walk: the spec resolved against a model (borrowed: it must outlive the walk).
struct Walk {
  const dynamics::Model& model;
  Eigen::VectorXd q0;
  dynamics::GaitTiming timing;
  dynamics::FootstepPlan plan;
  double omega = 0.0, com_height = 0.0;
  bool straight_legs = true;
  double sim_step = 0.0;
  int ticks = 0;
};

/// The walk of a spec: 0.7 s swing, 0.4 s transfer (0.6 s final), 0.178 m step width, from
/// standing_q; ω from the standing CoM height.
Walk make_walk(const dynamics::Model& model, const WalkSpec& spec);

/// The balance layer and the whole-body controller of one run: the ICP planner's reference,
/// the ICP feedback CMP and the swing commands of the plan's steps (a step is commanded until
/// its touchdown is detected from the foot force), then WholeBodyController::tick.
class Stack {
 public:
  explicit Stack(const Walk& walk);
  /// One control tick; `first` uses the reference DCM as the measured one (no estimate yet).
  const Eigen::VectorXd& tick(const wbc::WbcSensed& sensed, bool first);
  wbc::WholeBodyController& wbc() { return wbc_; }
  const wbc::WholeBodyController& wbc() const { return wbc_; }
  /// Steps whose touchdown has been detected.
  std::size_t landed() const { return landed_; }

 private:
  const Walk& walk_;
  dynamics::IcpPlanner planner_;
  std::vector<dynamics::Phase> phases_;
  wbc::WholeBodyController wbc_;
  wbc::WbcReference ref_;
  std::size_t landed_ = 0;
};

/// The simulated robot of every run: flat ground, the URDF's torque limits, semi-implicit at the
/// walk's fixed step.
struct Plant {
  explicit Plant(const Walk& walk);
  static sim::RigidSimSettings settings(const dynamics::Model& model, double sim_step);
  /// The simulator's sensor reading as the controller takes it.
  void sense(const dynamics::Model& model, wbc::WbcSensed& sensed);
  sim::HumanoidSystem system;
  sim::RigidSim sim;
};

/// Every tick of one closed-loop walk.
struct Recording {
  std::vector<wbc::WbcSensed> sensed;
  std::vector<Eigen::VectorXd> torques;
  bool fell = false;
  double fall_time = 0.0;  // NaN when the walk did not fall
  std::size_t landed = 0;
  int ticks() const { return static_cast<int>(sensed.size()); }
};

/// Runs the walk's closed loop and records it. `observe(t, stack)` (if given) runs after tick t's
/// controller call and before the simulator step, with the tick's QP still in the controller.
/// Stops at the first tick after which the simulator reports anything but running.
Recording record(const Walk& walk, const std::function<void(int, Stack&)>& observe = {});

/// The closed loop run again without recording, for the real-time factor.
struct Rerun {
  double simulated_s = 0.0;
  double wall_s = 0.0;
  double cpu_s = 0.0;     // CPU time of the process
  bool identical = true;  // the torques of every tick equal the recording's
};
Rerun rerun(const Walk& walk, const Recording& recording);

/// The recorded readings fed to a fresh Stack in order, one tick per next(); after the last one
/// it starts over with another fresh Stack (the QP hooks and the cold option carry over).
class Replay {
 public:
  Replay(const Walk& walk, const Recording& recording);
  /// Builds the fresh Stack the next call of next() needs (at the start and after the last
  /// recorded tick; nothing otherwise), so that a timer around next() times only the tick.
  void prepare();
  /// The next recorded tick through the stack (prepare() first if it was not called); its
  /// torques.
  const Eigen::VectorXd& next();
  /// Index of the tick next() returned last.
  int index() const { return index_; }
  /// Whether every replayed tick so far reproduced the recorded torques bit for bit.
  bool identical() const { return identical_; }
  /// Callbacks around each tick's QP stage (WholeBodyQp::set_qp_hooks).
  void set_qp_hooks(wbc::WbcQpHooks hooks);
  /// Cold: the whole-body QP drops its hot-start state before each tick (active-set setup and a
  /// cold solve instead of the update and the previous tick's working set).
  void set_cold(bool cold) { cold_ = cold; }
  Stack& stack() { return *stack_; }

 private:
  const Walk& walk_;
  const Recording& recording_;
  std::optional<Stack> stack_;
  wbc::WbcQpHooks hooks_;
  bool cold_ = false;
  bool identical_ = true;
  int index_ = -1;
};

}  // namespace fmpc::experiments::wbc_walk
