#pragma once
/// @file closed_loop_runs.hpp
/// The shipped closed-loop configs (data/sims/) for the tests that run them, and one run per
/// config and test program, kept for every test that looks at it: the rigid-body walks take
/// seconds each, and several tests check the same run. And what every shipped rigid-body walk
/// must do. FMPC_SOURCE_DIR is set by tests/CMakeLists.txt.

#include <gtest/gtest.h>

#include <iostream>
#include <map>
#include <string>

#include "fmpc/experiments/closed_loop.hpp"

namespace fmpc_test {

/// Path of a config in data/sims/ of the source tree.
inline std::string sims(const std::string& name) {
  return std::string(FMPC_SOURCE_DIR) + "/data/sims/" + name;
}

/// The run of data/sims/`name` as `fmpc sim` makes it (timeseries recorded, timings measured),
/// computed on the first call and returned from the cache on later ones.
inline const fmpc::experiments::ClosedLoopResult& run_once(const std::string& name) {
  namespace fe = fmpc::experiments;
  static std::map<std::string, fe::ClosedLoopResult> cache;
  auto it = cache.find(name);
  if (it == cache.end())
    it = cache.emplace(name, fe::run_closed_loop(fe::load_closed_loop_config(sims(name)))).first;
  return it->second;
}

/// Prints the figures of the rigid-body walk `name` and checks what every shipped one must do:
/// it ran on the rigid body, did not fall, landed every step within 3 cm of its planned
/// foothold, no stance foot slipped 2 cm, and no whole-body QP failed.
inline void expect_rigid_walk(const std::string& name,
                              const fmpc::experiments::ClosedLoopSummary& s) {
  ASSERT_TRUE(s.wbc.has_value()) << name;
  std::cout << name << ": fell " << s.fell << " (" << s.fall_reason << "), max foothold error "
            << s.wbc->max_foothold_error_m << " m, stance slip " << s.wbc->max_stance_slip_m
            << " m, mean stance knee " << s.wbc->mean_stance_knee_angle_rad << " rad, toe-off "
            << s.wbc->toe_off_fraction << ", QP failed " << s.wbc->qp_failed
            << ", torque-clamped ticks " << s.wbc->torque_clamped_ticks << "\n";
  EXPECT_EQ(s.simulator, "rigid_body") << name;
  EXPECT_FALSE(s.fell) << name << ": " << s.fall_reason << " at " << s.fall_time_s.value_or(-1.0);
  for (const fmpc::experiments::StepRecord& st : s.steps) {
    EXPECT_TRUE(st.landed) << name << " step " << st.index;
    if (!st.landed) continue;
    EXPECT_LT((st.achieved.head<2>() - st.planned.head<2>()).norm(), 0.03)
        << name << " step " << st.index;
  }
  EXPECT_LT(s.wbc->max_stance_slip_m, 0.02) << name;
  EXPECT_EQ(s.wbc->qp_failed, 0) << name;
}

}  // namespace fmpc_test
