/// @file wbc_walk.cpp
/// The recorded walk of the whole-body controller benchmarks (wbc_walk.hpp).
#include "wbc_walk.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "bench_util.hpp"
#include "fmpc/sim/contact_terrain.hpp"
#include "runs/wbc_sensing.hpp"

namespace fmpc::experiments::wbc_walk {

namespace fd = fmpc::dynamics;
namespace fs = fmpc::sim;
namespace fw = fmpc::wbc;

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

Walk make_walk(const fd::Model& model, const WalkSpec& spec) {
  fd::GaitTiming timing;
  timing.swing_time = 0.7;
  timing.transfer_time = 0.4;
  timing.final_transfer_time = 0.6;
  Walk walk{model, standing_q(model), timing,
            fd::straight_walking(spec.steps, spec.step_length, 0.178, timing)};
  fd::Data d(model);
  fd::forward_kinematics(model, d, walk.q0);
  walk.com_height = fd::center_of_mass(model, d).z();
  walk.omega = std::sqrt(9.81 / walk.com_height);
  walk.straight_legs = spec.straight_legs;
  walk.sim_step = spec.sim_step;
  const int walk_ticks = static_cast<int>(std::lround((walk.plan.duration() + 0.5) / kControlDt));
  walk.ticks = spec.max_ticks > 0 ? std::min(spec.max_ticks, walk_ticks) : walk_ticks;
  return walk;
}

namespace {

fd::IcpPlannerSettings planner_settings(const Walk& w) {
  fd::IcpPlannerSettings ps;
  ps.omega = w.omega;
  ps.sole_center_x = 0.0425;  // middle of the sole, [-0.088, 0.173] about the ankle
  return ps;
}

Eigen::Vector2d com_xy(const Walk& w) {
  fd::Data d(w.model);
  fd::forward_kinematics(w.model, d, w.q0);
  return fd::center_of_mass(w.model, d).head<2>();
}

fw::WholeBodyControllerSettings controller_settings(const Walk& w) {
  fw::WholeBodyControllerSettings cs;
  cs.straight_legs = w.straight_legs;
  return cs;
}

}  // namespace

Stack::Stack(const Walk& w)
    : walk_(w),
      planner_(w.plan, planner_settings(w), com_xy(w)),
      phases_(fd::timeline(w.plan)),
      wbc_(w.model, w.q0, controller_settings(w)) {
  ref_.omega = w.omega;
  ref_.com_height = w.com_height;
}

const Eigen::VectorXd& Stack::tick(const fw::WbcSensed& s, bool first) {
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

Plant::Plant(const Walk& w)
    : system(w.model, fs::default_foot_contacts()),
      sim(system, fs::ContactTerrain::flat(0.0), settings(w.model, w.sim_step)) {
  sim.reset(w.q0, Eigen::VectorXd::Zero(w.model.nv));
}

fs::RigidSimSettings Plant::settings(const fd::Model& m, double sim_step) {
  fs::RigidSimSettings ss;
  ss.integrator = fs::RigidIntegrator::semi_implicit;
  ss.fixed_step = sim_step;
  ss.torque_limit = m.effort_limit;
  ss.fall_height = 0.5;
  ss.fall_tilt = 1.0;
  return ss;
}

void Plant::sense(const fd::Model& m, fw::WbcSensed& s) {
  wbc_sensed_from_reading(m, sim.sense(), s);
}

Recording record(const Walk& walk, const std::function<void(int, Stack&)>& observe) {
  Recording rec;
  rec.fall_time = std::nan("");
  rec.sensed.reserve(static_cast<std::size_t>(walk.ticks));
  rec.torques.reserve(static_cast<std::size_t>(walk.ticks));
  Plant plant(walk);
  Stack stack(walk);
  fw::WbcSensed s;
  for (int t = 0; t < walk.ticks; ++t) {
    plant.sense(walk.model, s);
    const Eigen::VectorXd& tau = stack.tick(s, t == 0);
    rec.sensed.push_back(s);
    rec.torques.push_back(tau);
    if (observe) observe(t, stack);
    if (plant.sim.step(tau, kControlDt) != fs::RigidSimStatus::running) {
      rec.fell = true;
      rec.fall_time = plant.sim.time();
      break;
    }
  }
  rec.landed = stack.landed();
  return rec;
}

Rerun rerun(const Walk& walk, const Recording& recording) {
  Rerun run;
  Plant plant(walk);
  Stack stack(walk);
  fw::WbcSensed s;
  const int ticks = recording.ticks();
  const auto w0 = bench::Clock::now();
  const double c0 = bench::process_cpu_seconds();
  for (int t = 0; t < ticks; ++t) {
    plant.sense(walk.model, s);
    const Eigen::VectorXd& tau = stack.tick(s, t == 0);
    run.identical = run.identical && tau == recording.torques[static_cast<std::size_t>(t)];
    if (plant.sim.step(tau, kControlDt) != fs::RigidSimStatus::running) break;
  }
  run.cpu_s = bench::process_cpu_seconds() - c0;
  run.wall_s = bench::seconds(w0, bench::Clock::now());
  run.simulated_s = plant.sim.time();
  return run;
}

Replay::Replay(const Walk& walk, const Recording& recording) : walk_(walk), recording_(recording) {}

void Replay::set_qp_hooks(fw::WbcQpHooks hooks) {
  hooks_ = std::move(hooks);
  if (stack_) stack_->wbc().qp().set_qp_hooks(hooks_);
}

void Replay::prepare() {
  if (recording_.ticks() == 0) throw std::invalid_argument("Replay::next: the recording is empty");
  if (!stack_ || index_ + 1 >= recording_.ticks()) {
    index_ = -1;
    stack_.emplace(walk_);
    stack_->wbc().qp().set_qp_hooks(hooks_);
  }
}

const Eigen::VectorXd& Replay::next() {
  prepare();
  ++index_;
  const auto k = static_cast<std::size_t>(index_);
  if (cold_) stack_->wbc().qp().reset();
  const Eigen::VectorXd& tau = stack_->tick(recording_.sensed[k], index_ == 0);
  identical_ = identical_ && tau == recording_.torques[k];
  return tau;
}

}  // namespace fmpc::experiments::wbc_walk
