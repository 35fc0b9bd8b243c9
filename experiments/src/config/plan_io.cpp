#include "fmpc/experiments/plan_io.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;

// ------------------------------------------------------------------------------ reading

fd::FootPose read_pose(YamlMap m) {
  fd::FootPose p;
  p.position = m.vector3("position");
  p.yaw = m.number_or("yaw", 0.0);
  m.finish();
  return p;
}

fd::Step read_step(YamlMap m, double swing_time, double transfer_time) {
  fd::Step s;
  s.side = m.choice("side", {"left", "right"}) == "left" ? fd::Side::left : fd::Side::right;
  s.position = m.vector3("position");
  s.yaw = m.number_or("yaw", 0.0);
  s.swing_time = m.has("swing_time") ? m.positive("swing_time") : swing_time;
  s.transfer_time = m.non_negative_or("transfer_time", transfer_time);
  // Shares of T_iniDS and T_iniSS (4.14) in the step's transfer and swing; checked here so an
  // error names the key's line.
  if (m.has("transfer_split")) {
    s.transfer_split = m.number("transfer_split");
    if (!(s.transfer_split >= 0.0 && s.transfer_split <= 1.0))
      m.fail(m.node()["transfer_split"], m.path("transfer_split"),
             "expected a fraction in [0, 1], got " + shortest_number(s.transfer_split));
  }
  if (m.has("swing_split")) {
    s.swing_split = m.number("swing_split");
    if (!(s.swing_split > 0.0 && s.swing_split < 1.0))
      m.fail(m.node()["swing_split"], m.path("swing_split"),
             "expected a fraction in (0, 1), got " + shortest_number(s.swing_split));
  }
  m.finish();
  return s;
}

// Runs a dynamics validate() and turns its std::invalid_argument into a ConfigError that
// points at the node of the field it names (the text before the first ':').
template <typename Validate>
void validate_at(Validate&& validate, const std::map<std::string, YAML::Node>& nodes,
                 const YAML::Node& root, const std::string& file) {
  try {
    validate();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    const std::string field = msg.substr(0, msg.find(':'));
    const auto it = nodes.find(field);
    const std::string rest =
        msg.find(": ") == std::string::npos ? msg : msg.substr(msg.find(": ") + 2);
    throw ConfigError(file, yaml_line(it == nodes.end() ? root : it->second), field, rest);
  }
}

// ------------------------------------------------------------------------------ writing

std::string num(double v) { return exact_number(v); }

std::string vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

std::string comment_block(const std::string& header) {
  if (header.empty()) return "";
  std::string out;
  std::istringstream in(header);
  for (std::string line; std::getline(in, line);) out += line.empty() ? "#\n" : "# " + line + "\n";
  return out;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::string pose_yaml(const fd::FootPose& p) {
  return "{position: " + vec(p.position) + ", yaw: " + num(p.yaw) + "}";
}

// ------------------------------------------------------------------------------ config pieces

fd::GaitTiming read_timing(YamlMap& m) {
  fd::GaitTiming g;
  g.swing_time = m.has("swing_time") ? m.positive("swing_time") : g.swing_time;
  g.transfer_time = m.non_negative_or("transfer_time", g.transfer_time);
  g.final_transfer_time =
      m.has("final_transfer_time") ? m.positive("final_transfer_time") : g.final_transfer_time;
  if (m.has("first_side"))
    g.first_side =
        m.choice("first_side", {"left", "right"}) == "left" ? fd::Side::left : fd::Side::right;
  return g;
}

}  // namespace

std::string resolve_config_path(const std::string& path, const std::string& base_dir) {
  namespace fs = std::filesystem;
  const fs::path p(path), base(base_dir);
  if (p.is_absolute()) return path;
  if (fs::exists(base / p)) return (base / p).string();
  if (path.rfind("data/", 0) == 0) {
    // A config in the working directory has an empty base, which fs::absolute refuses.
    for (fs::path d = base.empty() ? fs::current_path() : fs::absolute(base); !d.empty();
         d = d.parent_path()) {
      if (fs::exists(d / p)) return (d / p).string();
      if (d == d.parent_path()) break;
    }
  }
  return (base / p).string();
}

fd::RobotDescription read_robot(const std::string& spec, const std::string& base_dir) {
  if (spec == "atlas" || spec == "atlas_like") return fd::atlas_like();
  if (spec == "escher" || spec == "escher_like") return fd::escher_like();
  return load_robot(resolve_config_path(spec, base_dir)).robot;
}

fd::FootstepPlan read_plan(YamlMap& root, const std::string& key, const std::string& base_dir) {
  fd::FootstepPlan plan;
  const YAML::Node node = root.node()[key];
  if (node && node.IsScalar()) {
    plan = load_plan(resolve_config_path(root.string(key), base_dir));
  } else {
    YamlMap m = root.map(key);
    if (m.has("file")) {
      plan = load_plan(resolve_config_path(m.string("file"), base_dir));
    } else {
      std::string g = m.has("generator") ? m.string("generator") : "";
      if (g == "straight" || g == "turning") {
        // The spelling of the first `fmpc plan` configs, kept for one release.
        std::cerr << m.file() << ":" << yaml_line(m.node()["generator"]) << ": "
                  << m.path("generator") << ": '" << g << "' is deprecated, write '" << g
                  << "_walking'\n";
        g += "_walking";
      } else {
        g = m.choice("generator",
                     {"straight_walking", "stepping_in_place", "turning_walking", "cinder_blocks"});
      }
      const fd::GaitTiming timing = read_timing(m);
      const double width = m.positive("step_width");
      if (g == "straight_walking") {
        plan = fd::straight_walking(m.count("steps"), m.number("step_length"), width, timing);
      } else if (g == "stepping_in_place") {
        plan = fd::stepping_in_place(m.count("steps"), width, timing);
      } else if (g == "turning_walking") {
        plan = fd::turning_walking(m.count("steps"), m.number("step_length"), width,
                                   m.number("yaw_per_step"), timing);
      } else {
        const YAML::Node h = m.sequence("heights");
        std::vector<double> heights;
        for (std::size_t i = 0; i < h.size(); ++i)
          heights.push_back(yaml_number(h[i], m.file(), m.path("heights", i)));
        plan = fd::cinder_blocks(heights, m.number("step_length"), width, timing);
      }
    }
    m.finish();
  }
  try {
    plan.validate();
  } catch (const std::invalid_argument& e) {
    root.fail(node, root.path(key), e.what());
  }
  return plan;
}

// ------------------------------------------------------------------------------ plans

fd::FootstepPlan parse_plan(const std::string& text, const std::string& file) {
  const YAML::Node root = load_yaml_string(text, file);
  YamlMap m(root, file, "");
  fd::FootstepPlan plan;
  std::map<std::string, YAML::Node> nodes;
  plan.initial_left = read_pose(m.map("initial_left"));
  plan.initial_right = read_pose(m.map("initial_right"));
  const fd::Step defaults;
  const double swing_time = m.has("swing_time") ? m.positive("swing_time") : defaults.swing_time;
  const double transfer_time = m.non_negative_or("transfer_time", defaults.transfer_time);
  plan.final_transfer_time =
      m.has("final_transfer_time") ? m.positive("final_transfer_time") : transfer_time;
  if (m.has("final_transfer_split")) {
    plan.final_transfer_split = m.number("final_transfer_split");
    if (!(plan.final_transfer_split >= 0.0 && plan.final_transfer_split <= 1.0))
      m.fail(root["final_transfer_split"], m.path("final_transfer_split"),
             "expected a fraction in [0, 1], got " + shortest_number(plan.final_transfer_split));
  }
  const YAML::Node steps = m.sequence("steps");
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string key = m.path("steps", i);
    nodes[key] = steps[i];
    plan.steps.push_back(read_step(YamlMap(steps[i], file, key), swing_time, transfer_time));
  }
  m.finish();
  validate_at([&] { plan.validate(); }, nodes, root, file);
  return plan;
}

fd::FootstepPlan load_plan(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, "", "expected a readable file, got none");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_plan(text.str(), path);
}

std::string plan_to_yaml(const fd::FootstepPlan& plan, const std::string& header) {
  std::ostringstream os;
  os << comment_block(header);
  os << "initial_left: " << pose_yaml(plan.initial_left) << "\n";
  os << "initial_right: " << pose_yaml(plan.initial_right) << "\n";
  os << "final_transfer_time: " << num(plan.final_transfer_time) << "\n";
  if (!std::isnan(plan.final_transfer_split))
    os << "final_transfer_split: " << num(plan.final_transfer_split) << "\n";
  if (plan.steps.empty()) {
    os << "steps: []\n";
    return os.str();
  }
  os << "steps:\n";
  for (const fd::Step& s : plan.steps) {
    os << "  - {side: " << fd::to_string(s.side) << ", position: " << vec(s.position)
       << ", yaw: " << num(s.yaw) << ", swing_time: " << num(s.swing_time)
       << ", transfer_time: " << num(s.transfer_time);
    if (!std::isnan(s.transfer_split)) os << ", transfer_split: " << num(s.transfer_split);
    if (!std::isnan(s.swing_split)) os << ", swing_split: " << num(s.swing_split);
    os << "}\n";
  }
  return os.str();
}

void save_plan(const fd::FootstepPlan& plan, const std::string& path, const std::string& header) {
  write_file(path, plan_to_yaml(plan, header));
}

// ------------------------------------------------------------------------------ robots

RobotFile parse_robot(const std::string& text, const std::string& file) {
  const YAML::Node root = load_yaml_string(text, file);
  YamlMap m(root, file, "");
  RobotFile rf;
  fd::RobotDescription& r = rf.robot;
  std::map<std::string, YAML::Node> nodes;  // description field -> its YAML node
  const YAML::Node& croot = root;
  r.name = m.string("name");
  r.mass = m.positive("mass");
  nodes["robot.mass"] = croot["mass"];
  r.com_height = m.positive("com_height");
  nodes["robot.com_height"] = croot["com_height"];
  if (m.has("gravity")) {
    rf.gravity = m.positive("gravity");
    // The walking models use one gravity constant; a file that disagrees would be misread.
    if (std::abs(rf.gravity - fd::kGravity) > 1e-12)
      m.fail(croot["gravity"], "gravity",
             "expected " + num(fd::kGravity) + " (dynamics::kGravity), got " + num(rf.gravity));
  }

  YamlMap foot = m.map("foot");
  const YAML::Node& cfoot = croot["foot"];
  r.foot_length = foot.positive("length");
  r.foot_width = foot.positive("width");
  nodes["robot.foot_length"] = cfoot["length"];
  nodes["robot.foot_width"] = cfoot["width"];
  const Eigen::Vector2d sole_x = foot.vector2("sole_x");
  const Eigen::Vector2d sole_y = foot.vector2("sole_y");
  r.sole_x_min = sole_x[0];
  r.sole_x_max = sole_x[1];
  r.sole_y_min = sole_y[0];
  r.sole_y_max = sole_y[1];
  for (const char* f : {"robot.sole_x_min", "robot.sole_x_max"}) nodes[f] = cfoot["sole_x"];
  for (const char* f : {"robot.sole_y_min", "robot.sole_y_max"}) nodes[f] = cfoot["sole_y"];
  if (foot.has("toe_point")) {
    rf.toe_point = foot.vector2("toe_point");
    const bool inside = rf.toe_point.x() >= sole_x[0] && rf.toe_point.x() <= sole_x[1] &&
                        rf.toe_point.y() >= sole_y[0] && rf.toe_point.y() <= sole_y[1];
    // (A reversed sole is reported by validate() below, at the sole's own line.)
    const bool ordered = sole_x[0] < sole_x[1] && sole_y[0] < sole_y[1];
    if (ordered && !inside)
      foot.fail(cfoot["toe_point"], foot.path("toe_point"),
                "expected a point on the sole, got " + vec(rf.toe_point));
  } else {
    rf.toe_point = Eigen::Vector2d(sole_x[1], 0.5 * (sole_y[0] + sole_y[1]));
  }
  foot.finish();

  if (m.has("leg")) {
    YamlMap leg = m.map("leg");
    const YAML::Node& cleg = croot["leg"];
    r.thigh_length = leg.positive("thigh");
    r.shank_length = leg.positive("shank");
    r.ankle_height = leg.positive("ankle_height");
    r.hip_half_width = leg.non_negative("hip_half_width");
    nodes["robot.thigh_length"] = cleg["thigh"];
    nodes["robot.shank_length"] = cleg["shank"];
    nodes["robot.ankle_height"] = cleg["ankle_height"];
    nodes["robot.hip_half_width"] = cleg["hip_half_width"];
    leg.finish();
  }

  YamlMap reach = m.map("reach");
  const Eigen::Vector2d rx = reach.vector2("x");
  const Eigen::Vector2d ry = reach.vector2("y");
  r.reach_x_min = rx[0];
  r.reach_x_max = rx[1];
  r.reach_y_min = ry[0];
  r.reach_y_max = ry[1];
  for (const char* f : {"robot.reach_x_min", "robot.reach_x_max"}) nodes[f] = croot["reach"]["x"];
  for (const char* f : {"robot.reach_y_min", "robot.reach_y_max"}) nodes[f] = croot["reach"]["y"];
  reach.finish();

  YamlMap cmp = m.map("cmp");
  r.cmp_margin = cmp.non_negative("max_outside_support");
  // A robot without a separate plan-inversion margin uses the one margin for both variants.
  r.cmp_margin_plan_inversion =
      cmp.non_negative_or("max_outside_support_plan_inversion", r.cmp_margin);
  cmp.finish();
  m.finish();

  validate_at([&] { r.validate(); }, nodes, root, file);
  return rf;
}

RobotFile load_robot(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, "", "expected a readable file, got none");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_robot(text.str(), path);
}

std::string robot_to_yaml(const RobotFile& rf, const std::string& header) {
  const fd::RobotDescription& r = rf.robot;
  std::ostringstream os;
  os << comment_block(header);
  os << "name: " << r.name << "\n"
     << "mass: " << num(r.mass) << "\n"
     << "com_height: " << num(r.com_height) << "\n"
     << "gravity: " << num(rf.gravity) << "\n"
     << "foot:\n"
     << "  length: " << num(r.foot_length) << "\n"
     << "  width: " << num(r.foot_width) << "\n"
     << "  sole_x: " << vec(Eigen::Vector2d(r.sole_x_min, r.sole_x_max)) << "\n"
     << "  sole_y: " << vec(Eigen::Vector2d(r.sole_y_min, r.sole_y_max)) << "\n"
     << "  toe_point: " << vec(rf.toe_point) << "\n";
  if (r.has_leg_geometry()) {
    os << "leg:\n"
       << "  thigh: " << num(r.thigh_length) << "\n"
       << "  shank: " << num(r.shank_length) << "\n"
       << "  ankle_height: " << num(r.ankle_height) << "\n"
       << "  hip_half_width: " << num(r.hip_half_width) << "\n";
  }
  os << "reach:\n"
     << "  x: " << vec(Eigen::Vector2d(r.reach_x_min, r.reach_x_max)) << "\n"
     << "  y: " << vec(Eigen::Vector2d(r.reach_y_min, r.reach_y_max)) << "\n"
     << "cmp:\n"
     << "  max_outside_support: " << num(r.cmp_margin) << "\n"
     << "  max_outside_support_plan_inversion: " << num(r.cmp_margin_plan_inversion) << "\n";
  return os.str();
}

void save_robot(const RobotFile& robot, const std::string& path, const std::string& header) {
  write_file(path, robot_to_yaml(robot, header));
}

std::string compare_robots(const fd::RobotDescription& a, const fd::RobotDescription& b,
                           double tol) {
  const std::pair<const char*, double fd::RobotDescription::*> fields[] = {
      {"mass", &fd::RobotDescription::mass},
      {"com_height", &fd::RobotDescription::com_height},
      {"foot_length", &fd::RobotDescription::foot_length},
      {"foot_width", &fd::RobotDescription::foot_width},
      {"sole_x_min", &fd::RobotDescription::sole_x_min},
      {"sole_x_max", &fd::RobotDescription::sole_x_max},
      {"sole_y_min", &fd::RobotDescription::sole_y_min},
      {"sole_y_max", &fd::RobotDescription::sole_y_max},
      {"reach_x_min", &fd::RobotDescription::reach_x_min},
      {"reach_x_max", &fd::RobotDescription::reach_x_max},
      {"reach_y_min", &fd::RobotDescription::reach_y_min},
      {"reach_y_max", &fd::RobotDescription::reach_y_max},
      {"thigh_length", &fd::RobotDescription::thigh_length},
      {"shank_length", &fd::RobotDescription::shank_length},
      {"ankle_height", &fd::RobotDescription::ankle_height},
      {"hip_half_width", &fd::RobotDescription::hip_half_width},
      {"cmp_margin", &fd::RobotDescription::cmp_margin},
      {"cmp_margin_plan_inversion", &fd::RobotDescription::cmp_margin_plan_inversion},
  };
  for (const auto& [name, member] : fields) {
    if (!(std::abs(a.*member - b.*member) <= tol))
      return std::string(name) + ": " + num(a.*member) + " vs " + num(b.*member);
  }
  return "";
}

}  // namespace fmpc::experiments
