// The terrain and push reader shared by the walking and the rigid-body configs: the same block
// gives the same values to both simulators, each refuses what it cannot take at the key's line,
// and the forces are the ones the simulators' own constructors compute.
#include "fmpc/experiments/sim_inputs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/yaml_util.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fe = fmpc::experiments;

std::vector<fe::PushConfig> pushes(const std::string& text, const fd::FootstepPlan* plan,
                                   fe::SimulatorKind kind) {
  const YAML::Node doc = fe::load_yaml_string(text, "p.yaml");
  fe::YamlMap root(doc, "p.yaml", "");
  return fe::read_pushes(root, plan, kind);
}

fe::TerrainConfig terrain(const std::string& text, fe::SimulatorKind kind) {
  const YAML::Node doc = fe::load_yaml_string(text, "t.yaml");
  fe::YamlMap root(doc, "t.yaml", "");
  return fe::read_terrain(root, kind);
}

void expect_error(const std::function<void()>& f, int line, const std::string& key) {
  try {
    f();
    ADD_FAILURE() << "accepted; expected an error at " << key;
  } catch (const fe::ConfigError& e) {
    EXPECT_FALSE(e.file().empty());
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
  }
}

TEST(SimInputs, PolarPushIsTheReducedSimulatorsOwnForce) {
  const auto p = pushes("pushes:\n  - {magnitude: 300, direction_deg: 30, start: 1.5}\n", nullptr,
                        fe::SimulatorKind::reduced);
  ASSERT_EQ(p.size(), 1u);
  const fmpc::sim::Push ref =
      fmpc::sim::Push::from_polar(300, 30 * std::numbers::pi / 180, 1.5, 0.1);
  const fmpc::sim::Push got = p[0].reduced();
  EXPECT_EQ(got.force.x(), ref.force.x());  // bit for bit: results must not move
  EXPECT_EQ(got.force.y(), ref.force.y());
  EXPECT_EQ(got.start, 1.5);
  EXPECT_EQ(got.duration, 0.1);
}

TEST(SimInputs, StepRelativeStartUsesThePlansTimeline) {
  const fd::FootstepPlan plan = fd::straight_walking(4, 0.2, 0.25);
  const auto p = pushes("pushes:\n  - {force: [0, 100], step: 2, at: swing_start, offset: 0.05}\n",
                        &plan, fe::SimulatorKind::reduced);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_DOUBLE_EQ(p[0].start, fe::push_start_time(plan, 2, "swing_start") + 0.05);
  // Without a plan only times are accepted.
  expect_error(
      [] {
        pushes("pushes:\n  - {force: [0, 100], step: 2}\n", nullptr, fe::SimulatorKind::rigid_body);
      },
      2, "pushes[0].step");
}

TEST(SimInputs, WrenchPushOnTheRigidBody) {
  const auto p = pushes(
      "pushes:\n  - {start: 0.2, duration: 0.05, magnitude: 200, direction: [3, 4, 0],\n"
      "     torque: [0, 0, 10]}\n  - {start: 0.4, force: [1, 2, 3]}\n",
      nullptr, fe::SimulatorKind::rigid_body);
  ASSERT_EQ(p.size(), 2u);
  const fmpc::sim::WrenchPush w = p[0].wrench();
  EXPECT_DOUBLE_EQ(w.force.x(), 120.0);
  EXPECT_DOUBLE_EQ(w.force.y(), 160.0);
  EXPECT_EQ(w.force.z(), 0.0);
  EXPECT_EQ(w.torque, Eigen::Vector3d(0, 0, 10));
  EXPECT_EQ(w.duration, 0.05);
  EXPECT_EQ(p[1].wrench().force, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(p[1].wrench().duration, 0.1);
}

TEST(SimInputs, ReducedSimulatorRefusesWhatOnlyTheRigidBodyTakes) {
  const std::string torque = "pushes:\n  - start: 1.0\n    force: [10, 0]\n    torque: [0, 0, 1]\n";
  expect_error([&] { pushes(torque, nullptr, fe::SimulatorKind::reduced); }, 4, "pushes[0].torque");
  const std::string vertical = "pushes:\n  - start: 1.0\n    force: [10, 0, 5]\n";
  expect_error([&] { pushes(vertical, nullptr, fe::SimulatorKind::reduced); }, 3,
               "pushes[0].force");
  EXPECT_NO_THROW(pushes(torque, nullptr, fe::SimulatorKind::rigid_body));
}

TEST(SimInputs, OneTerrainBlockForBothSimulators) {
  const std::string stairs =
      "terrain: {type: stairs, x_start: 0.3, tread: 0.3, steps_up: 2,\n"
      "          steps_down: 0}\n";
  const fe::TerrainConfig r = terrain(stairs, fe::SimulatorKind::reduced);
  const fe::TerrainConfig b = terrain(stairs, fe::SimulatorKind::rigid_body);
  EXPECT_EQ(r.type, "stairs");
  EXPECT_EQ(r.stairs.steps_up, 2);
  EXPECT_EQ(b.stairs.tread, 0.3);
  // The footholds and the solids describe the same surface: on the first tread both give its
  // height (the solids as the depth of a point just below the top).
  const double x = 0.3 + 0.15, top = r.stairs.rise;
  EXPECT_NEAR(r.footholds().height_at(Eigen::Vector2d(x, 0.0)).value(), top, 1e-12);
  fmpc::sim::TerrainContact tc;
  ASSERT_TRUE(b.solids().query(Eigen::Vector3d(x, 0.0, top - 1e-3), tc));
  EXPECT_NEAR(tc.depth, 1e-3, 1e-9);
  expect_error(
      [] { terrain("terrain:\n  type: stairs\n  bogus: 1\n", fe::SimulatorKind::reduced); }, 3,
      "terrain.bogus");
}

}  // namespace
