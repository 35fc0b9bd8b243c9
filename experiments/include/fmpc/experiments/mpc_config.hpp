#pragma once
/// @file mpc_config.hpp
/// Reading the MPC controller's options (mpc::MpcControllerOptions) from the `controller:`
/// mapping of a `fmpc sim` config or the `mpc:` mapping of a `fmpc plan` config (docs/mpc.md
/// lists the keys).

#include <string>

#include <yaml-cpp/yaml.h>

#include "fmpc/mpc/walking_controller.hpp"

namespace fmpc::experiments {

/// Reads the `controller:` mapping (keys: type, weights (table_2_1:N | table_2_2), q_xi, q_f,
/// q_v, q_fp, r_xi, r_f, r_theta, steps, dt, cop_inward_offset, yaw_segments, yaw_half_range,
/// integral_weights, solve_period, solve_latency, dcm_prediction, freeze_before_touchdown, kp,
/// ki, node_limit, warm_start, terrain_regions, region_margin, export_cbf). A null or scalar
/// node gives the defaults (Table 2.2). Errors: ConfigError naming file, line and key.
mpc::MpcControllerOptions parse_mpc_controller_options(const YAML::Node& node,
                                                       const std::string& file);

}  // namespace fmpc::experiments
