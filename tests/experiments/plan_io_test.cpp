// YAML load and save of footstep plans and robot descriptions: every error names the file, the
// line and the key; save -> load gives back the same plan bit for bit; the committed plans in
// data/plans/ are the generators' plans and the robot files in data/robots/ are the presets.
#include "fmpc/experiments/plan_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;
namespace fs = std::filesystem;

// 1-based line of the first line of `text` that contains `needle` (0 if none).
int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  if (pos == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

const std::string kPlan =
    "# a two-step plan\n"
    "initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}\n"
    "initial_right:\n"
    "  position: [0.0, -0.125, 0.0]\n"
    "  yaw: 0.0\n"
    "final_transfer_time: 0.3\n"
    "steps:\n"
    "  - {side: left, position: [0.2, 0.125, 0.0], yaw: 0.1, swing_time: 0.5, "
    "transfer_time: 0.25}\n"
    "  - side: right\n"
    "    position: [0.4, -0.125, 0.0]\n"
    "    yaw: 0.0\n";

// Replaces the first occurrence of `from` in kPlan.
std::string edited(const std::string& from, const std::string& to) {
  std::string s = kPlan;
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

// The ConfigError parse_plan throws for `text` (fails the test when none is thrown).
ConfigError plan_error(const std::string& text) {
  try {
    parse_plan(text, "plan.yaml");
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError for:\n" << text;
  return ConfigError("", 0, "", "");
}

void expect_error(const ConfigError& e, int line, const std::string& key,
                  const std::string& fragment) {
  EXPECT_EQ(e.file(), "plan.yaml");
  EXPECT_EQ(e.line(), line) << e.what();
  EXPECT_EQ(e.key(), key) << e.what();
  EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  // The message itself carries all three, for the user who only sees what().
  EXPECT_EQ(std::string(e.what()).rfind("plan.yaml:" + std::to_string(line) + ": " + key, 0), 0u)
      << e.what();
}

TEST(PlanYaml, ReadsTheExampleWithDefaults) {
  const fd::FootstepPlan p = parse_plan(kPlan, "plan.yaml");
  ASSERT_EQ(p.steps.size(), 2u);
  EXPECT_EQ(p.steps[0].side, fd::Side::left);
  EXPECT_EQ(p.steps[0].swing_time, 0.5);
  EXPECT_EQ(p.steps[0].transfer_time, 0.25);
  EXPECT_EQ(p.steps[0].yaw, 0.1);
  EXPECT_EQ(p.steps[1].side, fd::Side::right);
  EXPECT_EQ(p.steps[1].position, Eigen::Vector3d(0.4, -0.125, 0.0));
  // Omitted times take the Step defaults.
  EXPECT_EQ(p.steps[1].swing_time, fd::Step{}.swing_time);
  EXPECT_EQ(p.steps[1].transfer_time, fd::Step{}.transfer_time);
  EXPECT_EQ(p.final_transfer_time, 0.3);
}

TEST(PlanYaml, TopLevelTimesAreTheStepDefaults) {
  const std::string text =
      "swing_time: 0.7\ntransfer_time: 0.15\n" + edited("final_transfer_time: 0.3\n", "");
  const fd::FootstepPlan p = parse_plan(text, "plan.yaml");
  EXPECT_EQ(p.steps[1].swing_time, 0.7);
  EXPECT_EQ(p.steps[1].transfer_time, 0.15);
  EXPECT_EQ(p.steps[0].swing_time, 0.5);  // given explicitly
  EXPECT_EQ(p.final_transfer_time, 0.15);
}

TEST(PlanYaml, MalformedYamlNamesFileAndLine) {
  const std::string text = edited("  yaw: 0.0\nfinal", "   yaw: 0.0\nfinal");
  const ConfigError e = plan_error(text);
  EXPECT_EQ(e.file(), "plan.yaml");
  EXPECT_EQ(e.line(), line_of(text, "   yaw: 0.0")) << e.what();
  EXPECT_NE(std::string(e.what()).find("malformed YAML"), std::string::npos) << e.what();
}

TEST(PlanYaml, WrongTypeNamesKeyAndLine) {
  const std::string text = edited("    yaw: 0.0", "    yaw: quarter");
  expect_error(plan_error(text), line_of(text, "quarter"), "steps[1].yaw", "expected a number");
}

TEST(PlanYaml, WrongSequenceLengthNamesKey) {
  const std::string text = edited("[0.4, -0.125, 0.0]", "[0.4, -0.125]");
  expect_error(plan_error(text), line_of(text, "[0.4, -0.125]"), "steps[1].position",
               "sequence of 3 numbers");
}

TEST(PlanYaml, UnknownKeyIsAnError) {
  const std::string text = edited("    yaw: 0.0", "    yaw: 0.0\n    swing: 0.4");
  expect_error(plan_error(text), line_of(text, "swing: 0.4"), "steps[1].swing", "unknown key");
  const std::string top = kPlan + "comment: hello\n";
  expect_error(plan_error(top), line_of(top, "comment"), "comment", "unknown key");
}

TEST(PlanYaml, MissingKeyNamesTheMappingThatShouldHoldIt) {
  const std::string text = edited("    position: [0.4, -0.125, 0.0]\n", "");
  expect_error(plan_error(text), line_of(text, "- side: right"), "steps[1].position",
               "missing key");
  const std::string no_steps = kPlan.substr(0, kPlan.find("steps:"));
  expect_error(plan_error(no_steps), 2, "steps", "missing key");
}

TEST(PlanYaml, NonFiniteNumbersAreRefused) {
  for (const std::string bad : {".nan", ".inf", "-.inf"}) {
    const std::string text = edited("    yaw: 0.0", "    yaw: " + bad);
    expect_error(plan_error(text), line_of(text, "yaw: " + bad), "steps[1].yaw", "finite");
  }
  const std::string text = edited("0.125, 0.0], yaw: 0.1", "0.125, .nan], yaw: 0.1");
  expect_error(plan_error(text), line_of(text, ".nan"), "steps[0].position[2]", "finite");
}

TEST(PlanYaml, RangeAndChoiceErrorsNameKey) {
  std::string text = edited("swing_time: 0.5", "swing_time: 0");
  expect_error(plan_error(text), line_of(text, "swing_time: 0,"), "steps[0].swing_time",
               "positive");
  text = edited("transfer_time: 0.25", "transfer_time: -0.1");
  expect_error(plan_error(text), line_of(text, "transfer_time: -0.1"), "steps[0].transfer_time",
               "non-negative");
  text = edited("side: right", "side: middle");
  expect_error(plan_error(text), line_of(text, "middle"), "steps[1].side", "left or right");
  text = edited("final_transfer_time: 0.3", "final_transfer_time: [0.3]");
  expect_error(plan_error(text), line_of(text, "final_transfer_time"), "final_transfer_time",
               "expected a number");
}

TEST(PlanYaml, DuplicateKeyIsAnError) {
  const std::string text = edited("    yaw: 0.0", "    yaw: 0.0\n    yaw: 0.1");
  expect_error(plan_error(text), line_of(text, "    yaw: 0.1"), "steps[1].yaw", "twice");
}

TEST(PlanYaml, UnreadableFileNamesIt) {
  try {
    load_plan("/nonexistent/plan.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/plan.yaml");
    EXPECT_NE(std::string(e.what()).find("/nonexistent/plan.yaml"), std::string::npos);
  }
}

// A seeded random plan whose numbers have no short decimal form.
fd::FootstepPlan random_plan(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> pos(-3.0, 3.0), yaw(-M_PI, M_PI), time(0.05, 1.5);
  fd::FootstepPlan p;
  p.initial_left.position = Eigen::Vector3d(pos(rng), pos(rng), pos(rng));
  p.initial_left.yaw = yaw(rng);
  p.initial_right.position = Eigen::Vector3d(pos(rng), pos(rng), pos(rng));
  p.initial_right.yaw = yaw(rng);
  p.final_transfer_time = time(rng);
  for (int i = 0; i < n; ++i) {
    fd::Step s;
    s.side = (rng() % 2) ? fd::Side::left : fd::Side::right;
    s.position = Eigen::Vector3d(pos(rng), pos(rng), 1e-7 * pos(rng));
    s.yaw = yaw(rng);
    s.swing_time = time(rng);
    s.transfer_time = i == 1 ? 0.0 : time(rng);
    p.steps.push_back(s);
  }
  return p;
}

void expect_same_plan(const fd::FootstepPlan& a, const fd::FootstepPlan& b) {
  EXPECT_EQ(a.initial_left.position, b.initial_left.position);
  EXPECT_EQ(a.initial_left.yaw, b.initial_left.yaw);
  EXPECT_EQ(a.initial_right.position, b.initial_right.position);
  EXPECT_EQ(a.initial_right.yaw, b.initial_right.yaw);
  EXPECT_EQ(a.final_transfer_time, b.final_transfer_time);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(a.steps[i].side, b.steps[i].side) << i;
    EXPECT_EQ(a.steps[i].position, b.steps[i].position) << i;
    EXPECT_EQ(a.steps[i].yaw, b.steps[i].yaw) << i;
    EXPECT_EQ(a.steps[i].swing_time, b.steps[i].swing_time) << i;
    EXPECT_EQ(a.steps[i].transfer_time, b.steps[i].transfer_time) << i;
  }
}

TEST(PlanYaml, RoundTripIsExact) {
  std::mt19937 rng(20240604);
  for (int n : {0, 1, 5, 17}) {
    const fd::FootstepPlan p = random_plan(rng, n);
    expect_same_plan(p, parse_plan(plan_to_yaml(p, "header line\n\nsecond"), "rt.yaml"));
  }
}

TEST(PlanYaml, SaveThenLoadFileIsExact) {
  std::mt19937 rng(7);
  const fd::FootstepPlan p = random_plan(rng, 6);
  const fs::path file =
      fs::temp_directory_path() / ("fmpc_plan_io_" + std::to_string(::getpid()) + ".yaml");
  save_plan(p, file.string(), "saved by plan_io_test");
  expect_same_plan(p, load_plan(file.string()));
  fs::remove(file);
}

// ------------------------------------------------------------------ committed plans

std::string data(const std::string& rel) { return std::string(FMPC_SOURCE_DIR) + "/data/" + rel; }

TEST(CommittedPlans, AreTheGeneratorsPlans) {
  // The parameters each file's header names.
  const std::pair<const char*, fd::FootstepPlan> cases[] = {
      {"plans/straight_4x0.2m.yaml", fd::straight_walking(4, 0.2, 0.25)},
      {"plans/turning_8x0.2rad.yaml", fd::turning_walking(8, 0.2, 0.25, 0.2)},
      {"plans/stairs_3x0.3m.yaml", fd::stairs(3, 0.3, 0.25)},
      {"plans/cinder_blocks_8.yaml",
       fd::cinder_blocks({0.15, 0.15, 0.3, 0.3, 0.15, 0.15, 0.0, 0.0}, 0.3, 0.25)},
  };
  for (const auto& [file, expected] : cases) {
    SCOPED_TRACE(file);
    const fd::FootstepPlan p = load_plan(data(file));
    EXPECT_NO_THROW(p.validate());
    expect_same_plan(expected, p);
  }
}

TEST(CommittedPlans, EveryFileInDataPlansLoads) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(data("plans"))) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(load_plan(entry.path().string()).validate());
    ++n;
  }
  EXPECT_GE(n, 4);
}

TEST(CommittedPlans, TurningPlanTurnsPointTwoRadPerStep) {
  const fd::FootstepPlan p = load_plan(data("plans/turning_8x0.2rad.yaml"));
  ASSERT_EQ(p.steps.size(), 8u);
  for (std::size_t i = 0; i < p.steps.size(); ++i) {
    EXPECT_NEAR(p.steps[i].yaw, 0.2 * static_cast<double>(i + 1), 1e-12) << i;
  }
}

// ------------------------------------------------------------------ robots

TEST(RobotYaml, DataRobotsAgreeWithThePresets) {
  const std::pair<const char*, fd::RobotDescription> cases[] = {
      {"robots/escher.yaml", fd::escher_like()}, {"robots/atlas.yaml", fd::atlas_like()}};
  for (const auto& [file, preset] : cases) {
    SCOPED_TRACE(file);
    const RobotFile rf = load_robot(data(file));
    EXPECT_EQ(compare_robots(rf.robot, preset), "");
    EXPECT_EQ(rf.robot.has_leg_geometry(), preset.has_leg_geometry());
    EXPECT_EQ(rf.gravity, fd::kGravity);
    // Toe-off point at the front middle of the sole.
    EXPECT_NEAR(rf.toe_point.x(), preset.sole_x_max, 1e-12);
    EXPECT_NEAR(rf.toe_point.y(), preset.sole_center_y(), 1e-12);
  }
}

TEST(RobotYaml, CompareRobotsFindsADifference) {
  fd::RobotDescription a = fd::atlas_like();
  a.reach_x_max += 1e-9;
  EXPECT_NE(compare_robots(a, fd::atlas_like()).find("reach_x_max"), std::string::npos);
}

TEST(RobotYaml, RoundTripIsExact) {
  for (const fd::RobotDescription& preset : {fd::escher_like(), fd::atlas_like()}) {
    RobotFile rf;
    rf.robot = preset;
    rf.toe_point = Eigen::Vector2d(preset.sole_x_max, 0.001);
    const RobotFile back = parse_robot(robot_to_yaml(rf, "round trip"), "robot.yaml");
    EXPECT_EQ(compare_robots(back.robot, preset, 0.0), "");
    EXPECT_EQ(back.robot.name, preset.name);
    EXPECT_EQ(back.toe_point, rf.toe_point);
  }
}

std::string atlas_text() {
  std::ifstream in(data("robots/atlas.yaml"));
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

ConfigError robot_error(const std::string& text) {
  try {
    parse_robot(text, "robot.yaml");
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError";
  return ConfigError("", 0, "", "");
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(RobotYaml, ErrorsNameFileLineAndKey) {
  struct Case {
    std::string from, to, key, fragment;
  };
  const Case cases[] = {
      {"mass: 156.0", "mass: heavy", "mass", "expected a number"},
      {"mass: 156.0", "mass: -1", "mass", "positive"},
      {"gravity: 9.81", "gravity: 9.80665", "gravity", "kGravity"},
      {"  thigh: 0.374", "  thigh: 0.374\n  femur: 0.4", "leg.femur", "unknown key"},
      {"  y: [0.15, 0.55]", "  y: [0.15]", "reach.y", "sequence of 2"},
      {"  toe_point: [0.173, 0.0]", "  toe_point: [0.3, 0.0]", "foot.toe_point", "on the sole"},
      // Caught by RobotDescription::validate and mapped back to the node of its field.
      {"sole_x: [-0.088, 0.173]", "sole_x: [0.173, -0.088]", "robot.sole_x_min", "below"},
      {"  x: [-0.30, 0.70]", "  x: [0.70, -0.30]", "robot.reach_x_min", "below"},
      {"max_outside_support: 0.06 ", "max_outside_support: .nan ", "cmp.max_outside_support",
       "finite"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    const std::string text = replaced(atlas_text(), c.from, c.to);
    const ConfigError e = robot_error(text);
    EXPECT_EQ(e.file(), "robot.yaml");
    const std::string needle = c.key == "leg.femur" ? "femur" : c.to.substr(0, c.to.find('\n'));
    EXPECT_EQ(e.line(), line_of(text, needle)) << e.what();
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos) << e.what();
  }
}

TEST(RobotYaml, MissingBlockIsNamed) {
  const std::string text = replaced(atlas_text(), "reach:\n  x: [-0.30, 0.70]", "reach:\n  z: 1");
  const ConfigError e = robot_error(text);
  EXPECT_EQ(e.key(), "reach.x") << e.what();
  EXPECT_EQ(e.line(), line_of(text, "  z: 1")) << e.what();
}

// The plan reader of every config: the generator mapping gives the dynamics generator's plan;
// the old spelling `straight` gives the same plan and says on stderr that it is deprecated.
TEST(ConfigPlan, OldGeneratorSpellingIsAcceptedWithADeprecationMessage) {
  const std::string keys =
      ", steps: 3, step_length: 0.25, step_width: 0.2, swing_time: 0.8, transfer_time: 0.2, "
      "final_transfer_time: 0.5}\n";
  const YAML::Node now = load_yaml_string("plan: {generator: straight_walking" + keys, "a.yaml");
  const YAML::Node old = load_yaml_string("plan: {generator: straight" + keys, "b.yaml");
  YamlMap a(now, "a.yaml", ""), b(old, "b.yaml", "");
  std::ostringstream captured;
  std::streambuf* saved = std::cerr.rdbuf(captured.rdbuf());
  const fd::FootstepPlan p = read_plan(a, "plan", ".");
  const std::string quiet = captured.str();
  const fd::FootstepPlan q = read_plan(b, "plan", ".");
  std::cerr.rdbuf(saved);
  EXPECT_EQ(quiet, "");
  EXPECT_NE(captured.str().find("b.yaml:1: plan.generator: 'straight' is deprecated"),
            std::string::npos)
      << captured.str();
  fd::GaitTiming g;
  g.swing_time = 0.8;
  g.transfer_time = 0.2;
  g.final_transfer_time = 0.5;
  const fd::FootstepPlan ref = fd::straight_walking(3, 0.25, 0.2, g);
  EXPECT_EQ(plan_to_yaml(p), plan_to_yaml(ref));
  EXPECT_EQ(plan_to_yaml(q), plan_to_yaml(ref));
}

// A config in the working directory has an empty base directory: a data/ path is still found
// by walking up from the working directory, and not found gives the path back (no exception).
TEST(ResolveConfigPath, EmptyBaseDirectoryWalksUpFromTheWorkingDirectory) {
  namespace fs = std::filesystem;
  const fs::path old = fs::current_path();
  fs::current_path(fs::path(FMPC_SOURCE_DIR) / "data" / "sims");
  const std::string found = resolve_config_path("data/robots/atlas.urdf", "");
  fs::current_path(fs::temp_directory_path());
  const std::string missing = resolve_config_path("data/robots/no_such_robot.urdf", "");
  fs::current_path(old);
  EXPECT_TRUE(fs::equivalent(found, fs::path(FMPC_SOURCE_DIR) / "data/robots/atlas.urdf"));
  EXPECT_EQ(missing, "data/robots/no_such_robot.urdf");
}

}  // namespace
}  // namespace fmpc::experiments
