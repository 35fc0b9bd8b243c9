// The `closed_loop` sweep case kind: one closed-loop run (closed_loop.hpp) from a `fmpc sim`
// configuration, with an optional single `push` mapping that the sweep can vary (and bisect on).
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "fmpc/dynamics/capturability.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/sweep_cases.hpp"
#include "fmpc/experiments/yaml_util.hpp"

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
    return parse_closed_loop_config(YAML::Dump(cfg), in.file, base_dir.empty() ? "." : base_dir);
  } catch (const ConfigError& e) {
    // The lines are those of the re-emitted text: drop them (the engine finds the key's line in
    // the spec) and name the push by the key the sweep uses.
    std::string key = e.key();
    if (has_push && key.rfind("pushes[0]", 0) == 0) key = "push" + key.substr(9);
    std::string what = e.what();
    const std::string prefix = e.key() + ": ";
    const std::size_t at = what.find(prefix);
    throw ConfigError(in.file, 0, key,
                      at == std::string::npos ? what : what.substr(at + prefix.size()));
  }
}

// The capturability bound for the run's robot and gait (issue 6): the CoP disk is the sole's
// inscribed circle about the ankle grown by the CMP margin when angular momentum is on, the reach
// is the robot's forward reach, the step time the swing time of the pushed step (the minimum
// swing time when a speed-up may shorten it). The push bound converts the margin into the force
// of a push of the configured duration that moves the ICP by d_inf from the ankle (impulse
// approximation: dxi = F dt / (m omega)), a bound that ignores where the ICP was.
void add_capture_bound(const ClosedLoopConfig& c, SweepSummary& s) {
  const dynamics::RobotDescription& r = c.robot;
  dynamics::CaptureLimits lim;
  lim.omega = std::sqrt(dynamics::kGravity / r.com_height);
  const double inscribed =
      std::max(0.0, std::min({-r.sole_x_min, r.sole_x_max, -r.sole_y_min, r.sole_y_max}));
  double margin = 0.0;
  if (c.controller == "icp" && c.icp.angular_momentum)
    margin = c.icp.cmp_expand >= 0.0 ? c.icp.cmp_expand
             : c.icp.step_adjustment == StepAdjustmentMode::plan_inversion
                 ? r.cmp_margin_plan_inversion
                 : r.cmp_margin;
  lim.cop_radius = inscribed + margin;
  lim.max_step_length = r.reach_x_max;
  std::size_t step = 0;
  double duration = 0.1;
  if (!c.pushes.empty()) {
    duration = c.pushes.front().duration;
    for (std::size_t k = 0; k < c.plan.steps.size(); ++k)
      if (push_start_time(c.plan, k, "swing_start") <= c.pushes.front().start) step = k;
  }
  double swing = c.plan.steps.empty() ? 0.6 : c.plan.steps[step].swing_time;
  if (c.controller == "icp" && c.icp.speed_up != SpeedUpMode::none)
    swing = std::min(swing, c.icp.min_swing_time);
  lim.min_step_time = swing;
  const double d_inf = dynamics::capture_margin_infinite(lim);
  s.push_back({"capture_margin_1_m", dynamics::capture_margin(lim, 1)});
  s.push_back({"capture_margin_inf_m", d_inf});
  s.push_back({"capture_push_estimate_n", r.mass * lim.omega * d_inf / duration});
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
  s.push_back({"max_cmp_outside_support_m", r.max_cmp_outside_support_m});
  s.push_back({"simulated_time_s", r.simulated_time_s});
  add_capture_bound(c, s);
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
