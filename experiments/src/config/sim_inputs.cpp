#include "fmpc/experiments/sim_inputs.hpp"

#include <numbers>
#include <stdexcept>

#include "fmpc/experiments/closed_loop.hpp"

namespace fmpc::experiments {

reachability::Terrain TerrainConfig::footholds() const {
  if (type == "stairs") return reachability::stairs(stairs);
  if (type == "cinder_blocks") return reachability::cinder_blocks(blocks);
  return reachability::flat_ground(x_min, x_max, y_min, y_max, z);
}

sim::ContactTerrain TerrainConfig::solids() const {
  if (type == "stairs") return sim::ContactTerrain::stairs(stairs);
  if (type == "cinder_blocks") return sim::ContactTerrain::cinder_blocks(blocks);
  return sim::ContactTerrain::flat(z);
}

std::string to_string(SimulatorKind kind) {
  return kind == SimulatorKind::reduced ? "reduced" : "rigid_body";
}

TerrainConfig read_terrain(YamlMap& root, SimulatorKind simulator) {
  YamlMap m = root.map("terrain");
  TerrainConfig t;
  t.type = m.choice("type", {"flat", "stairs", "cinder_blocks"});
  if (t.type == "flat") {
    t.x_min = m.number_or("x_min", t.x_min);
    t.x_max = m.number_or("x_max", t.x_max);
    t.y_min = m.number_or("y_min", t.y_min);
    t.y_max = m.number_or("y_max", t.y_max);
    t.z = m.number_or("z", t.z);
  } else if (t.type == "stairs") {
    reachability::StairsSpec& s = t.stairs;
    s.x_start = m.number_or("x_start", s.x_start);
    s.approach = m.non_negative_or("approach", s.approach);
    if (m.has("tread")) s.tread = m.positive("tread");
    if (m.has("rise")) s.rise = m.positive("rise");
    if (m.has("steps_up")) s.steps_up = static_cast<int>(m.non_negative("steps_up"));
    s.landing = m.non_negative_or("landing", s.landing);
    if (m.has("steps_down")) s.steps_down = static_cast<int>(m.non_negative("steps_down"));
    s.y_min = m.number_or("y_min", s.y_min);
    s.y_max = m.number_or("y_max", s.y_max);
  } else {
    reachability::CinderBlockSpec& s = t.blocks;
    s.x_start = m.number_or("x_start", s.x_start);
    s.approach = m.non_negative_or("approach", s.approach);
    if (m.has("block_length")) s.block_length = m.positive("block_length");
    if (m.has("height_changes")) {
      const YAML::Node h = m.sequence("height_changes");
      s.height_changes.clear();
      for (std::size_t i = 0; i < h.size(); ++i)
        s.height_changes.push_back(yaml_number(h[i], m.file(), m.path("height_changes", i)));
    }
    s.y_min = m.number_or("y_min", s.y_min);
    s.y_max = m.number_or("y_max", s.y_max);
  }
  m.finish();
  // The simulator's form is built once here, so that a geometry it does not accept is refused
  // at the terrain's line rather than when a run starts.
  try {
    if (simulator == SimulatorKind::reduced)
      (void)t.footholds();
    else
      (void)t.solids();
  } catch (const std::invalid_argument& e) {
    m.fail(m.node(), root.path("terrain"), e.what());
  }
  return t;
}

sim::Push PushConfig::reduced() const { return sim::Push{force.head<2>(), start, duration}; }

sim::WrenchPush PushConfig::wrench() const {
  sim::WrenchPush p;
  p.start = start;
  p.duration = duration;
  p.force = force;
  p.torque = torque;
  return p;
}

std::vector<PushConfig> read_pushes(YamlMap& root, const dynamics::FootstepPlan* plan,
                                    SimulatorKind simulator) {
  std::vector<PushConfig> out;
  if (!root.has("pushes")) return out;
  const bool rigid = simulator == SimulatorKind::rigid_body;
  const YAML::Node seq = root.sequence("pushes");
  for (std::size_t i = 0; i < seq.size(); ++i) {
    YamlMap m(seq[i], root.file(), root.path("pushes", i));
    const auto rigid_only = [&](const std::string& key, const std::string& what) {
      if (!rigid && m.has(key))
        m.fail(m.node()[key], m.path(key),
               "expected no " + what +
                   " on the reduced-order simulator (it takes a horizontal "
                   "force on the CoM), got one");
    };
    PushConfig p;
    if (m.has("duration")) p.duration = m.positive("duration");
    if (m.has("step")) {
      if (!plan)
        m.fail(m.node()["step"], m.path("step"),
               "expected a start time (start:): this run has no footstep plan, got a step");
      const int k = static_cast<int>(m.non_negative("step"));
      if (k < 0 || static_cast<std::size_t>(k) >= plan->steps.size())
        m.fail(m.node()["step"], m.path("step"),
               "expected a step index below " + std::to_string(plan->steps.size()) + ", got " +
                   std::to_string(k));
      const std::string at = m.has("at")
                                 ? m.choice("at", {"mid_swing", "swing_start", "transfer_start"})
                                 : "mid_swing";
      p.start =
          push_start_time(*plan, static_cast<std::size_t>(k), at) + m.number_or("offset", 0.0);
    } else {
      p.start = m.number("start");
    }
    rigid_only("torque", "torque");
    rigid_only("direction", "3-D direction");
    if (m.has("force")) {
      const YAML::Node f = m.node()["force"];
      if (rigid && f.IsSequence() && f.size() == 3) {
        p.force = m.vector3("force");
      } else {
        p.force.head<2>() = m.vector2("force");
      }
    } else if (m.has("magnitude") || !m.has("torque")) {
      const double magnitude = m.non_negative("magnitude");
      if (m.has("direction")) {
        const Eigen::Vector3d dir = m.vector3("direction");
        if (!(dir.norm() > 0.0))
          m.fail(m.node()["direction"], m.path("direction"), "expected a non-zero vector, got 0");
        p.force = magnitude * dir.normalized();
      } else {
        // The same arithmetic as sim::Push::from_polar, so that both simulators see one force.
        p.force.head<2>() =
            sim::Push::from_polar(magnitude, m.number("direction_deg") * std::numbers::pi / 180.0,
                                  p.start, p.duration)
                .force;
      }
    }
    if (m.has("torque")) p.torque = m.vector3("torque");
    m.finish();
    out.push_back(p);
  }
  return out;
}

}  // namespace fmpc::experiments
