#pragma once
/// @file sweep_runs.hpp
/// Sweeps for the tests of the sweep engine and its case kinds: a spec file run in process with
/// the engine's options spelled out and its progress log dropped, and a shipped base scenario
/// turned into a `fmpc sim` config with a single push.

#include <sstream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "fmpc/experiments/sweep.hpp"

namespace fmpc_test {

/// Runs the spec at `spec_path` into `out_dir` with `jobs` threads, shard `shard` of `shards`,
/// resuming from its journal when `resume`, stopping after `max_cases` cases when that is not
/// negative.
inline fmpc::experiments::SweepReport run_sweep_file(
    const fmpc::experiments::SweepCaseRegistry& registry, const std::string& spec_path,
    const std::string& out_dir, int jobs, int shard = 1, int shards = 1, bool resume = false,
    int max_cases = -1) {
  namespace fe = fmpc::experiments;
  fe::SweepOptions o;
  o.out_dir = out_dir;
  o.jobs = jobs;
  o.shard = shard;
  o.shards = shards;
  o.resume = resume;
  o.max_cases = max_cases;
  std::ostringstream log;
  return fe::run_sweep(fe::load_sweep_spec(spec_path), registry, o, log);
}

/// The same with the built-in case kinds.
inline fmpc::experiments::SweepReport run_sweep_file(const std::string& spec_path,
                                                     const std::string& out_dir, int jobs,
                                                     int shard = 1, int shards = 1,
                                                     bool resume = false, int max_cases = -1) {
  return run_sweep_file(fmpc::experiments::SweepCaseRegistry::builtin(), spec_path, out_dir, jobs,
                        shard, shards, resume, max_cases);
}

/// The YAML of the shipped base scenario `file` with its `push` set to `force` N toward `deg`
/// and made the only element of `pushes` (a sweep base has one `push`, a `fmpc sim` config a
/// list).
inline YAML::Node with_single_push(const std::string& file, double force, double deg) {
  YAML::Node c = YAML::Clone(YAML::LoadFile(file));
  YAML::Node push = c["push"];
  push["magnitude"] = force;
  push["direction_deg"] = deg;
  YAML::Node pushes(YAML::NodeType::Sequence);
  pushes.push_back(push);
  c.remove("push");
  c["pushes"] = pushes;
  return c;
}

}  // namespace fmpc_test
