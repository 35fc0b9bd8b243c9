#pragma once
/// @file sweep_cases.hpp
/// Case kinds of the sweep engine: a registry from a name to a function that runs one case from
/// its configuration (the spec's base scenario with the case's parameters set) and returns its
/// summary fields. A kind must be deterministic: the same configuration and case seed give the
/// same summary, whatever the thread, and it must never read the wall clock.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "fmpc/experiments/sweep_spec.hpp"

namespace fmpc::experiments {

/// What a case kind gets.
struct SweepCaseInput {
  const YAML::Node& config;  ///< base scenario with the case's parameter values
  const std::string& file;   ///< file to name in ConfigErrors (the base scenario's)
  std::uint64_t seed;        ///< the case seed (derived from the spec, never the clock)
};

/// A registered case kind.
struct SweepCaseKind {
  std::string name;
  std::string description;
  /// Reads and checks the configuration without running it (throws ConfigError); cheap: the
  /// engine calls it for every case before the sweep starts.
  std::function<void(const SweepCaseInput&)> validate;
  /// Runs the case. Fields come in a fixed order for a given configuration.
  std::function<SweepSummary(const SweepCaseInput&)> run;
};

/// Name -> case kind.
class SweepCaseRegistry {
 public:
  /// Adds a kind; throws std::invalid_argument if the name is taken or a function is empty.
  void add(SweepCaseKind kind);
  /// The kind called `name`, or nullptr.
  const SweepCaseKind* find(const std::string& name) const;
  /// Registered names, sorted.
  std::vector<std::string> names() const;
  /// The registry with the toolkit's kinds (capturability, and closed_loop when built).
  static const SweepCaseRegistry& builtin();

 private:
  std::vector<SweepCaseKind> kinds_;
};

/// `capturability`: the N-step capture margins of the LIPM (dynamics/capturability.hpp) for a
/// step time, reach, foot radius and CMP margin; optionally the steps needed for an ICP offset
/// and a seeded Monte Carlo estimate of the capturable fraction of a disk of ICP offsets.
void register_capturability_case(SweepCaseRegistry& registry);

/// `closed_loop`: one closed-loop run (closed_loop.hpp) from a `fmpc sim` configuration, with an
/// optional single `push` mapping (the keys of a `pushes` element) that a sweep can vary and
/// bisect on; fields: the run's summary and the capturability bound of its robot and gait.
void register_closed_loop_case(SweepCaseRegistry& registry);

}  // namespace fmpc::experiments
