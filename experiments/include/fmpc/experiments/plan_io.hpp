#pragma once
/// @file plan_io.hpp
/// YAML load and save of footstep plans (dynamics::FootstepPlan) and of the reduced-order robot
/// descriptions in data/robots/ (dynamics::RobotDescription). Loading validates every key;
/// errors are ConfigError ("FILE:LINE: KEY: expected ..., got ..."). The formats are described
/// in docs/experiments.md.

#include <Eigen/Core>
#include <string>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/experiments/yaml_util.hpp"

namespace fmpc::experiments {

/// Reads a footstep plan from YAML text (`file` names it in errors); validates it.
dynamics::FootstepPlan parse_plan(const std::string& text, const std::string& file);
/// Reads a footstep plan from a YAML file; validates it.
dynamics::FootstepPlan load_plan(const std::string& path);
/// The YAML text of a plan; `header` (may be empty) becomes leading comment lines. Numbers are
/// written as the shortest text that reads back exactly, so load(save(p)) == p.
std::string plan_to_yaml(const dynamics::FootstepPlan& plan, const std::string& header = "");
/// Writes plan_to_yaml to a file; throws std::runtime_error when it cannot be written.
void save_plan(const dynamics::FootstepPlan& plan, const std::string& path,
               const std::string& header = "");

/// A robot file: the description plus the file-only fields.
struct RobotFile {
  dynamics::RobotDescription robot;
  double gravity = dynamics::kGravity;                  ///< must equal dynamics::kGravity
  Eigen::Vector2d toe_point = Eigen::Vector2d::Zero();  ///< toe-off point, foot frame
};

/// Reads a robot description from YAML text; validates it.
RobotFile parse_robot(const std::string& text, const std::string& file);
/// Reads a robot description from a YAML file (e.g. data/robots/atlas.yaml); validates it.
RobotFile load_robot(const std::string& path);
/// The YAML text of a robot file (leg block only when has_leg_geometry()).
std::string robot_to_yaml(const RobotFile& robot, const std::string& header = "");
/// Writes robot_to_yaml to a file; throws std::runtime_error when it cannot be written.
void save_robot(const RobotFile& robot, const std::string& path, const std::string& header = "");

/// A path named in a config file: an absolute path as it is; a relative one next to the config
/// (`base_dir`), or, for "data/...", under the nearest ancestor of `base_dir` that holds it (the
/// repository's data/). The one resolver of every config reader.
std::string resolve_config_path(const std::string& path, const std::string& base_dir);

/// The robot a config names: "atlas" / "atlas_like", "escher" / "escher_like" (the built-in
/// descriptions, equal to data/robots/*.yaml) or a robot file (resolve_config_path). The one
/// robot reader of every config and command.
dynamics::RobotDescription read_robot(const std::string& spec, const std::string& base_dir);

/// The plan under `key` of a config mapping: a plan file (`plan: FILE` or `plan: {file: FILE}`)
/// or a generator (`plan: {generator: straight_walking | stepping_in_place | turning_walking |
/// cinder_blocks, steps, step_length, step_width, yaw_per_step, heights, swing_time,
/// transfer_time, final_transfer_time, first_side}`); validated. The old generator names
/// `straight` and `turning` are still accepted, with a deprecation message on stderr.
dynamics::FootstepPlan read_plan(YamlMap& parent, const std::string& key,
                                 const std::string& base_dir);

/// Field-by-field comparison of two descriptions (name excluded): the empty string when every
/// number agrees within `tol`, else "field: a vs b" for the first that differs.
std::string compare_robots(const dynamics::RobotDescription& a, const dynamics::RobotDescription& b,
                           double tol = 1e-12);

}  // namespace fmpc::experiments
