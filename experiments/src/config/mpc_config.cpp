/// @file mpc_config.cpp
/// The MPC controller's options from YAML (docs/mpc.md).
#include "fmpc/experiments/mpc_config.hpp"

#include <cmath>
#include <stdexcept>

#include "fmpc/experiments/yaml_util.hpp"

namespace fmpc::experiments {

mpc::MpcControllerOptions parse_mpc_controller_options(const YAML::Node& node,
                                                       const std::string& file) {
  mpc::MpcControllerOptions o;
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
  if (m.has("preview_window")) {
    const std::string v = m.string("preview_window");
    if (v == "fixed_end") {
      s.options.preview_window = mpc::PreviewWindow::fixed_end;
    } else if (v == "sliding") {
      s.options.preview_window = mpc::PreviewWindow::sliding;
    } else {
      m.fail(m.node()["preview_window"], m.path("preview_window"),
             "expected fixed_end or sliding, got " + v);
    }
  }
  if (m.has("sliding_window")) s.options.sliding_window_s = m.positive("sliding_window");
  if (m.has("omega")) {
    const std::string v = m.string("omega");
    if (v == "constant") {
      o.omega_mode = mpc::OmegaMode::constant;
    } else if (v == "time_varying") {
      o.omega_mode = mpc::OmegaMode::time_varying;
    } else {
      m.fail(m.node()["omega"], m.path("omega"), "expected constant or time_varying, got " + v);
    }
  }
  if (m.has("cmp_margin")) {
    const YAML::Node n = m.node()["cmp_margin"];
    if (n.IsScalar() && n.Scalar() == "robot") {
      o.cmp_margin = -1.0;
    } else {
      o.cmp_margin = m.non_negative("cmp_margin");
    }
  }
  m.finish();
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(file, yaml_line(node), "controller", e.what());
  }
  return o;
}

}  // namespace fmpc::experiments
