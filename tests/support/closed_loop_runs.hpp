#pragma once
/// @file closed_loop_runs.hpp
/// The shipped closed-loop configs (data/sims/) for the tests that run them, and one run per
/// config and test program, kept for every test that looks at it: the rigid-body walks take
/// seconds each, and several tests check the same run. FMPC_SOURCE_DIR is set by
/// tests/CMakeLists.txt.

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

}  // namespace fmpc_test
