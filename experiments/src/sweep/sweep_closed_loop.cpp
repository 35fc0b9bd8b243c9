// The `closed_loop` sweep case kind: one closed-loop run (closed_loop.hpp) from a `fmpc sim`
// configuration, with an optional single `push` mapping that the sweep can vary (and bisect on).
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include "fmpc/dynamics/capturability_push_bound.hpp"
#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/sweep_cases.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "fmpc/reachability/polygon.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

// The case's scenario as a ClosedLoopConfig. `push:` (one mapping with the keys of an element of
// `pushes:`) replaces the scenario's pushes, so that parameters like push.direction_deg and a
// bisection on push.magnitude address it by a dotted path.
ClosedLoopConfig case_config(const SweepCaseInput& in) {
  YAML::Node cfg = YAML::Clone(in.config);
  const bool has_push = cfg["push"].IsDefined();
  if (has_push) {
    if (cfg["pushes"].IsDefined())
      throw ConfigError(in.file, 0, "push", "expected either push or pushes, got both");
    YAML::Node seq(YAML::NodeType::Sequence);
    seq.push_back(cfg["push"]);
    cfg["pushes"] = seq;
    cfg.remove("push");
  }
  const std::string base_dir = fs::path(in.file).parent_path().string();
  try {
    return parse_closed_loop_config(cfg, in.file, base_dir.empty() ? "." : base_dir);
  } catch (const ConfigError& e) {
    // The case's nodes are copies (their lines may be the base file's or the spec's, or none):
    // drop the line (the engine finds the key's line in the spec) and name the push by the key
    // the sweep uses.
    std::string key = e.key();
    if (has_push && key.rfind("pushes[0]", 0) == 0) key = "push" + key.substr(9);
    std::string what = e.what();
    const std::string prefix = e.key() + ": ";
    const std::size_t at = what.find(prefix);
    throw ConfigError(in.file, 0, key,
                      at == std::string::npos ? what : what.substr(at + prefix.size()));
  }
}

// Direction of the case's single push [rad] from its YAML (a bisection starts at magnitude 0,
// where the force vector has no direction), or nullopt.
std::optional<double> push_direction(const YAML::Node& cfg) {
  YAML::Node p = cfg["push"];
  if (!p.IsDefined() && cfg["pushes"].IsSequence() && cfg["pushes"].size() == 1)
    p = cfg["pushes"][0];
  if (!p.IsDefined() || !p.IsMap()) return std::nullopt;
  if (p["direction_deg"].IsDefined())
    return p["direction_deg"].as<double>() * std::numbers::pi / 180;
  if (p["force"].IsSequence() && p["force"].size() == 2) {
    const double fx = p["force"][0].as<double>(), fy = p["force"][1].as<double>();
    if (fx != 0.0 || fy != 0.0) return std::atan2(fy, fx);
  }
  return std::nullopt;
}

// The run's single push as a horizontal force, from whichever simulator the run uses (on the
// rigid body: a pure horizontal force on the base), or nullopt (none, several, or a rigid-body
// push with a torque or a vertical force, which the LIPM bound does not model).
std::optional<sim::Push> single_push(const ClosedLoopConfig& c) {
  if (!c.rigid_body) {
    if (c.pushes.size() != 1) return std::nullopt;
    return c.pushes.front();
  }
  if (c.rigid_body->pushes.size() != 1) return std::nullopt;
  const sim::WrenchPush& w = c.rigid_body->pushes.front();
  if (w.force.z() != 0.0 || !w.torque.isZero(0.0)) return std::nullopt;
  sim::Push p;
  p.force = w.force.head<2>();
  p.start = w.start;
  p.duration = w.duration;
  return p;
}

}  // namespace

double capture_cmp_margin(const ClosedLoopConfig& c) {
  const dynamics::RobotDescription& r = c.robot;
  // The CMP bound the run may use: the controller's (ICP with angular momentum: cmp_expand or
  // the robot's margin for the variant; without angular momentum the CMP is the CoP; the MPC:
  // its cmp_margin, the robot's when negative), never more than the simulator's clipping.
  const double sim_margin = c.sim.cmp_margin >= 0.0
                                ? c.sim.cmp_margin
                                : std::max(r.cmp_margin, r.cmp_margin_plan_inversion);
  double margin = sim_margin;
  if (const wbc::IcpControllerOptions* icp = c.icp()) {
    margin = !icp->angular_momentum   ? 0.0
             : icp->cmp_expand >= 0.0 ? icp->cmp_expand
             : icp->step_adjustment == wbc::StepAdjustmentMode::plan_inversion
                 ? r.cmp_margin_plan_inversion
                 : r.cmp_margin;
  } else if (const mpc::MpcControllerOptions* m = c.mpc()) {
    margin = m->cmp_margin >= 0.0 ? m->cmp_margin : r.cmp_margin;
  }
  return std::min(margin, sim_margin);
}

// The capture problem of the run's push (docs/capturability_push_bound.md): the ICP
// reference at the push start about the stance ankle, the sole rectangles grown by the CMP bound
// the run may use, the reach box with the left/right alternation, the plan's later timing, the
// footholds fixed when the controller does not adjust steps, and the pushed step's touchdown
// anywhere from the minimum swing time (speed-up) to the nominal one on the simulator's steps.
// nullopt (empty fields) when the run has no single push during a swing or its feet do not
// share one yaw.
std::optional<dynamics::PushBoundProblem> capture_bound_problem(
    const ClosedLoopConfig& c, double direction, std::size_t* pushed_step,
    const std::optional<Eigen::Vector2d>& dcm_at_push) {
  namespace fd = dynamics;
  const fd::RobotDescription& r = c.robot;
  const std::optional<sim::Push> run_push = single_push(c);
  if (!run_push || c.plan.steps.empty()) return std::nullopt;
  const sim::Push& push = *run_push;
  std::optional<fd::Phase> swing;
  for (const fd::Phase& ph : fd::timeline(c.plan))
    if (ph.kind == fd::PhaseKind::swing && ph.t_begin <= push.start && push.start < ph.t_end)
      swing = ph;
  if (!swing) return std::nullopt;
  const std::size_t k0 = swing->step_index;
  if (pushed_step) *pushed_step = k0;
  const double yaw = swing->stance.yaw;
  for (std::size_t k = k0; k < c.plan.steps.size(); ++k)
    if (std::abs(c.plan.steps[k].yaw - yaw) > 1e-12) return std::nullopt;
  const Eigen::Matrix2d rt = reachability::rotation(yaw).transpose();

  const double margin = capture_cmp_margin(c);
  const auto sole = [&](fd::Side side) {
    fd::Box2 b;
    b.lo = Eigen::Vector2d(r.sole_x_min, side == fd::Side::left ? r.sole_y_min : -r.sole_y_max);
    b.hi = Eigen::Vector2d(r.sole_x_max, side == fd::Side::left ? r.sole_y_max : -r.sole_y_min);
    return b.grown(margin);
  };
  const auto reach = [&](fd::Side side) {
    fd::Box2 b;
    b.lo = Eigen::Vector2d(r.reach_x_min, side == fd::Side::left ? r.reach_y_min : -r.reach_y_max);
    b.hi = Eigen::Vector2d(r.reach_x_max, side == fd::Side::left ? r.reach_y_max : -r.reach_y_min);
    return b.grown(c.sim.reach_tolerance);
  };

  fd::PushBoundProblem p;
  p.omega = std::sqrt(fd::kGravity / r.com_height);
  p.mass = r.mass;
  p.direction = rt * Eigen::Vector2d(std::cos(direction), std::sin(direction));
  p.duration = push.duration;
  // The reference the controller tracks, from the simulator's initial CoM at rest.
  const auto centre = [&](fd::Side side, const fd::FootPose& f) {
    const double cy = side == fd::Side::left ? r.sole_center_y() : -r.sole_center_y();
    return Eigen::Vector2d(f.position.head<2>() +
                           reachability::rotation(f.yaw) * Eigen::Vector2d(r.sole_center_x(), cy));
  };
  const Eigen::Vector2d start = 0.5 * (centre(fd::Side::left, c.plan.initial_left) +
                                       centre(fd::Side::right, c.plan.initial_right));
  const fd::IcpPlanner planner(c.plan, fd::IcpPlannerSettings::for_robot(r), start);
  const Eigen::Vector2d stance = swing->stance.position.head<2>();
  p.icp = rt * ((dcm_at_push ? *dcm_at_push : planner.sample(push.start).dcm) - stance);
  p.stance_cop = sole(swing->stance_side);
  p.touchdown_max = swing->t_end - push.start;
  p.touchdown_min = p.touchdown_max;
  if (c.icp() && c.icp()->speed_up != wbc::SpeedUpMode::none)
    p.touchdown_min =
        std::clamp(swing->t_begin + c.icp()->min_swing_time - push.start, 0.0, p.touchdown_max);
  p.touchdown_grid = c.sim.dt;
  Eigen::Vector2d previous = stance;
  for (std::size_t k = k0; k < c.plan.steps.size(); ++k) {
    const fd::Step& st = c.plan.steps[k];
    fd::PushBoundStep b;
    b.transfer_time = st.transfer_time;
    b.swing_time = st.swing_time;
    b.reach = reach(st.side);
    b.cop = sole(st.side);
    if (c.icp() && c.icp()->step_adjustment == wbc::StepAdjustmentMode::none)
      b.fixed_offset = rt * (st.position.head<2>() - previous);
    previous = st.position.head<2>();
    p.steps.push_back(b);
  }
  p.validate();
  return p;
}

namespace {

// Key of a problem: every number in shortest round-trip form.
std::string problem_key(const dynamics::PushBoundProblem& p) {
  std::string k;
  const auto add = [&](double v) { k += shortest_number(v) + ","; };
  const auto add_box = [&](const dynamics::Box2& b) {
    add(b.lo.x()), add(b.lo.y()), add(b.hi.x()), add(b.hi.y());
  };
  add(p.omega), add(p.mass), add(p.direction.x()), add(p.direction.y()), add(p.duration);
  add(p.icp.x()), add(p.icp.y()), add_box(p.stance_cop);
  add(p.touchdown_min), add(p.touchdown_max), add(p.touchdown_grid);
  for (const dynamics::PushBoundStep& s : p.steps) {
    add(s.transfer_time), add(s.swing_time), add_box(s.reach), add_box(s.cop);
    k += s.fixed_offset ? shortest_number(s.fixed_offset->x()) + ":" +
                              shortest_number(s.fixed_offset->y()) + ";"
                        : std::string("free;");
  }
  return k;
}

// The bound fields: capture_bound_push_n for the run's remaining steps (the pushed
// one and every later one of the plan: the run takes them all), capture_bound_push_N_n for the
// first N = 1, 2, 3 of them (how the bound converges as steps are added), the pushed swing's
// duration at the best touchdown, the step count and the LP count. A bisection runs ~13 cases
// with the same problem, so results are cached (the bound does not depend on the magnitude).
void add_capture_bound(const ClosedLoopConfig& c, const YAML::Node& cfg, SweepSummary& s) {
  std::size_t k0 = 0;
  std::optional<dynamics::PushBoundProblem> p;
  std::string why;
  try {
    const std::optional<double> dir = push_direction(cfg);
    if (dir) p = capture_bound_problem(c, *dir, &k0);
  } catch (const std::invalid_argument& e) {
    why = e.what();
  }
  const std::vector<std::string> names{"capture_bound_push_n",   "capture_bound_push_1_n",
                                       "capture_bound_push_2_n", "capture_bound_push_3_n",
                                       "capture_bound_steps",    "capture_bound_swing_time_s",
                                       "capture_bound_lp_solves"};
  if (!p) {
    for (const std::string& n : names) s.push_back({n, SweepValue()});
    return;
  }
  static std::mutex mutex;
  static std::map<std::string, SweepSummary> cache;
  const std::string key = problem_key(*p);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache.find(key);
    if (it != cache.end()) {
      s.insert(s.end(), it->second.begin(), it->second.end());
      return;
    }
  }
  const int n_run = static_cast<int>(p->steps.size());
  SweepSummary out;
  std::int64_t solves = 0;
  const auto bound = [&](int n) {
    const dynamics::PushBound b = dynamics::max_capturable_push(*p, n);
    solves += b.lp_solves;
    return b;
  };
  const dynamics::PushBound run = bound(n_run);
  const double swing_elapsed = c.plan.steps[k0].swing_time - p->touchdown_max;
  out.push_back({"capture_bound_push_n", run.capturable ? SweepValue(run.force) : SweepValue()});
  for (int n = 1; n <= 3; ++n) {
    SweepValue v;
    if (n <= n_run) {
      const dynamics::PushBound b = n == n_run ? run : bound(n);
      if (b.capturable) v = b.force;
    }
    out.push_back({names[static_cast<std::size_t>(n)], v});
  }
  out.push_back({"capture_bound_steps", static_cast<std::int64_t>(n_run)});
  out.push_back({"capture_bound_swing_time_s",
                 run.capturable ? SweepValue(swing_elapsed + run.touchdown) : SweepValue()});
  out.push_back({"capture_bound_lp_solves", solves});
  {
    const std::lock_guard<std::mutex> lock(mutex);
    cache.emplace(key, out);
  }
  s.insert(s.end(), out.begin(), out.end());
}

SweepSummary run_case(const SweepCaseInput& in) {
  const ClosedLoopConfig c = case_config(in);
  const ClosedLoopSummary r = run_closed_loop_summary(c);
  SweepSummary s;
  s.push_back({"controller", r.controller});
  s.push_back({"fell", r.fell});
  s.push_back({"fall_time_s", r.fall_time_s ? SweepValue(*r.fall_time_s) : SweepValue()});
  s.push_back({"fall_reason", r.fall_reason});
  const auto landed =
      std::count_if(r.steps.begin(), r.steps.end(), [](const StepRecord& st) { return st.landed; });
  s.push_back({"steps_landed", static_cast<std::int64_t>(landed)});
  s.push_back({"steps_planned", static_cast<std::int64_t>(r.steps.size())});
  s.push_back({"max_step_adjustment_m", r.max_step_adjustment_m});
  s.push_back({"solves", static_cast<std::int64_t>(r.solves)});
  s.push_back({"failed_solves", static_cast<std::int64_t>(r.failed_solves)});
  // Not measured on the rigid body (NaN there): an empty field.
  s.push_back({"max_cmp_outside_support_m", std::isfinite(r.max_cmp_outside_support_m)
                                                ? SweepValue(r.max_cmp_outside_support_m)
                                                : SweepValue()});
  s.push_back({"simulated_time_s", r.simulated_time_s});
  if (r.wbc) {
    // The full body's simulated numbers behind its fall criteria (never the measured times,
    // which would break the sweep's bit-identity).
    const WbcRunSummary& w = *r.wbc;
    s.push_back({"simulator", r.simulator});
    s.push_back({"max_stance_slip_m", w.max_stance_slip_m});
    s.push_back({"min_base_height_m", w.min_base_height_m});
    s.push_back({"standing_base_height_m", w.standing_base_height_m});
    s.push_back({"max_foothold_error_m", w.max_foothold_error_m});
    s.push_back({"qp_failed", static_cast<std::int64_t>(w.qp_failed)});
    s.push_back({"torque_clamped_ticks", static_cast<std::int64_t>(w.torque_clamped_ticks)});
  }
  add_capture_bound(c, in.config, s);
  return s;
}

}  // namespace

void register_closed_loop_case(SweepCaseRegistry& registry) {
  registry.add(SweepCaseKind{
      "closed_loop",
      "one closed-loop run (fmpc sim configuration: robot, plan, controller, simulator, "
      "pushes; or one `push` mapping to sweep/bisect, e.g. push.magnitude); fields: fell, "
      "fall_time_s, steps, step adjustment, solves, CMP use, capturability bound",
      [](const SweepCaseInput& in) { case_config(in); }, run_case});
}

}  // namespace fmpc::experiments
