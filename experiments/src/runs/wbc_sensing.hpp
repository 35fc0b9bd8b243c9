#pragma once
/// @file wbc_sensing.hpp
/// The simulator's sensor reading as the whole-body controller's input, shared by the full-stack
/// run (rigid_walk.cpp), the recorded walk of the whole-body benchmarks (bench/wbc_walk.cpp) and
/// tests/wbc/wbc_sim_test.cpp, so that all feed the controller the same numbers. It lives here,
/// not in wbc/, because it reads sim::SensorReading and wbc/ may not use sim/
/// (docs/architecture.md). Internal to experiments/ (not installed).
#include <cstddef>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/sim/rigid_sim.hpp"
#include "fmpc/wbc/whole_body_controller.hpp"

namespace fmpc::experiments {

/// Fills `sensed` from a sensor reading: q and v in the model's conventions (base pose and
/// twist through WholeBodyController::state_from_base, then the joint encoders), the reading's
/// time, and per foot (left, right) the normal force and the CoP of its contact group.
inline void wbc_sensed_from_reading(const dynamics::Model& model, const sim::SensorReading& r,
                                    wbc::WbcSensed& sensed) {
  wbc::WholeBodyController::state_from_base(model, r.base_position, r.base_orientation,
                                            r.base_linear_velocity, r.base_angular_velocity,
                                            r.joint_position, r.joint_velocity, sensed.q, sensed.v);
  sensed.time = r.t;
  for (std::size_t f = 0; f < 2; ++f) {
    sensed.foot_normal_force[f] = r.group_wrench[f].force.z();
    sensed.foot_cop[f] = r.group_cop[f];
  }
}

}  // namespace fmpc::experiments
