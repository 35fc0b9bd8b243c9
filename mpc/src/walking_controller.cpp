/// @file mpc_controller.cpp
/// The chapter 2 DCM MPC as a closed-loop WalkingController (docs/closed_loop.md, docs/mpc.md).
#include "fmpc/experiments/mpc_controller.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "fmpc/experiments/yaml_util.hpp"

namespace fmpc::experiments {

MpcControllerOptions parse_mpc_controller_options(const YAML::Node& node, const std::string& file) {
  MpcControllerOptions o;
  if (!node || node.IsNull() || node.IsScalar()) return o;  // `controller: mpc`: defaults
  YamlMap m(node, file, "controller");
  if (m.has("type")) m.string("type");
  mpc::RecedingHorizonSettings& s = o.settings;
  if (m.has("weights")) {
    const std::string w = m.string("weights");
    if (w == "table_2_2") {
      s.weights = mpc::table_2_2();
    } else if (w.rfind("table_2_1:", 0) == 0 && w.size() == 11 && w[10] >= '1' && w[10] <= '3') {
      s.weights = mpc::table_2_1(w[10] - '0');
    } else {
      m.fail(m.node()["weights"], m.path("weights"),
             "expected table_2_2 or table_2_1:1|2|3, got " + w);
    }
  }
  mpc::MpcWeights& w = s.weights;
  w.q_xi = m.non_negative_or("q_xi", w.q_xi);
  w.q_f = m.non_negative_or("q_f", w.q_f);
  w.q_v = m.non_negative_or("q_v", w.q_v);
  w.q_fp = m.non_negative_or("q_fp", w.q_fp);
  w.r_xi = m.non_negative_or("r_xi", w.r_xi);
  w.r_f = m.non_negative_or("r_f", w.r_f);
  w.r_theta = m.non_negative_or("r_theta", w.r_theta);
  auto integer = [&](const std::string& key, long fallback, long lo, long hi) {
    if (!m.has(key)) return fallback;
    const double v = m.number(key);
    if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
      m.fail(m.node()[key], m.path(key),
             "expected an integer >= " + std::to_string(lo) + ", got " + exact_number(v));
    }
    return static_cast<long>(v);
  };
  auto flag = [&](const std::string& key, bool fallback) {
    if (!m.has(key)) return fallback;
    const std::string v = m.string(key);
    if (v == "true") return true;
    if (v == "false") return false;
    m.fail(m.node()[key], m.path(key), "expected true or false, got " + v);
  };
  w.steps = static_cast<int>(integer("steps", w.steps, 1, 20));
  if (m.has("dt")) s.options.dt = m.positive("dt");
  s.options.cop_inward_offset = m.non_negative_or("cop_inward_offset", s.options.cop_inward_offset);
  s.options.yaw_segments = static_cast<int>(integer("yaw_segments", s.options.yaw_segments, 1, 64));
  s.options.integral_weights = flag("integral_weights", s.options.integral_weights);
  if (m.has("yaw_half_range")) s.options.yaw_half_range = m.positive("yaw_half_range");
  if (m.has("solve_period")) s.solve_period = m.positive("solve_period");
  s.solve_latency = m.non_negative_or("solve_latency", s.solve_latency);
  s.dcm_prediction = flag("dcm_prediction", s.dcm_prediction);
  s.freeze_before_touchdown =
      m.non_negative_or("freeze_before_touchdown", s.freeze_before_touchdown);
  s.gains.kp = m.non_negative_or("kp", s.gains.kp);
  s.gains.ki = m.non_negative_or("ki", s.gains.ki);
  s.bnb.node_limit = integer("node_limit", s.bnb.node_limit, 1, 100000000);
  s.warm_start = flag("warm_start", s.warm_start);
  o.terrain_regions = flag("terrain_regions", o.terrain_regions);
  o.region_margin = m.non_negative_or("region_margin", o.region_margin);
  if (m.has("export_cbf")) o.export_cbf_dir = m.string("export_cbf");
  m.finish();
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(file, yaml_line(node), "controller", e.what());
  }
  return o;
}

MpcWalkingController::MpcWalkingController(MpcControllerOptions options)
    : options_(std::move(options)) {
  options_.settings.validate();
}

void MpcWalkingController::set_observer(mpc::RecedingHorizonController::SolveObserver observer) {
  observer_ = std::move(observer);
}

std::vector<std::string> MpcWalkingController::extra_columns() const {
  return {"mpc_dcm_initial_x", "mpc_dcm_initial_y", "mpc_nodes", "mpc_failed"};
}

void MpcWalkingController::reset(const ControllerContext& context) {
  mpc::RecedingHorizonSettings s = options_.settings;
  if (options_.terrain_regions && context.terrain) {
    // Each step stays on the region under its nominal position (free to move on it).
    for (std::size_t i = 0; i < context.plan.steps.size(); ++i) {
      const Eigen::Vector2d p = context.plan.steps[i].position.head<2>();
      const std::optional<int> r = context.terrain->region_at(p);
      if (!r) continue;
      s.step_regions.push_back({i,
                                context.terrain->regions()[static_cast<std::size_t>(*r)].footprint,
                                options_.region_margin});
    }
  }
  controller_ =
      std::make_unique<mpc::RecedingHorizonController>(context.plan, context.robot, s, nullptr);
  phases_ = dynamics::timeline(context.plan);
  cbf_count_ = 0;
  if (!options_.export_cbf_dir.empty())
    std::filesystem::create_directories(options_.export_cbf_dir);
  controller_->set_observer(
      [this](const mpc::MpcProblem& p, const mpc::MpcSolution& sol, const mpc::SolveRecord& rec) {
        if (!options_.export_cbf_dir.empty()) {
          char name[64];
          std::snprintf(name, sizeof(name), "mpc_%05ld.cbf", cbf_count_);
          mpc::export_cbf(p, (std::filesystem::path(options_.export_cbf_dir) / name).string());
        }
        ++cbf_count_;
        if (observer_) observer_(p, sol, rec);
      });
}

dynamics::WalkingCommand MpcWalkingController::tick(const dynamics::WalkingObservation& obs) {
  if (!controller_) throw std::invalid_argument("controller: expected reset() before tick()");
  const std::size_t before = controller_->records().size();
  const mpc::ControllerCommand c = controller_->update(obs.time, obs.com, obs.com_velocity);
  dynamics::WalkingCommand cmd;
  cmd.cop = c.vrp;  // the simulator clips the CoP to the support; the CMP may leave it (2.6.3)
  cmd.cmp = c.vrp;
  cmd.dcm_ref = c.dcm_reference;
  cmd.vrp_ref = c.vrp_reference;
  const auto& recs = controller_->records();
  cmd.solved = recs.size() > before;
  cmd.solve_failed = cmd.solved && !recs.back().accepted;
  const dynamics::FootstepPlan& plan = controller_->plan();
  const std::size_t i = obs.steps_completed;
  if (i < plan.steps.size()) {
    cmd.step.active = true;
    cmd.step.index = i;
    cmd.step.side = plan.steps[i].side;
    cmd.step.target.position = plan.steps[i].position;
    cmd.step.target.yaw = plan.steps[i].yaw;
    for (const dynamics::Phase& ph : phases_) {
      if (ph.kind == dynamics::PhaseKind::swing && ph.step_index == i) {
        cmd.step.lift_off_time = ph.t_begin;
        cmd.step.touchdown_time = ph.t_end;
      }
    }
  }
  if (recs.empty()) {
    cmd.extras = {obs.dcm.x(), obs.dcm.y(), 0.0, 0.0};
  } else {
    const mpc::SolveRecord& r = recs.back();
    cmd.extras = {r.dcm_initial.x(), r.dcm_initial.y(), static_cast<double>(r.nodes),
                  r.accepted ? 0.0 : 1.0};
  }
  return cmd;
}

std::unique_ptr<WalkingController> make_mpc_controller(const ClosedLoopConfig& config) {
  return std::make_unique<MpcWalkingController>(
      parse_mpc_controller_options(config.controller_options, config.config_file));
}

}  // namespace fmpc::experiments
