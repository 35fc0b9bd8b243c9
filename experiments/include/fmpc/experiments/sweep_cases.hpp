#pragma once
/// @file sweep_cases.hpp
/// Case kinds of the sweep engine: a registry from a name to a function that runs one case from
/// its configuration (the spec's base scenario with the case's parameters set) and returns its
/// summary fields. A kind must be deterministic: the same configuration and case seed give the
/// same summary, whatever the thread, and it must never read the wall clock.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fmpc/dynamics/capturability_push_bound.hpp"
#include "fmpc/experiments/closed_loop.hpp"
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

/// The CMP bound [m] outside the soles that the capturability bound of a closed-loop config
/// allows: the controller's (ICP: 0 without angular momentum, else cmp_expand or the robot's
/// margin for the variant; MPC: its cmp_margin, the robot's when negative), never more than the
/// simulator's clipping.
double capture_cmp_margin(const ClosedLoopConfig& config);

/// The capturability LP's problem (docs/capturability_push_bound.md) of a config with exactly
/// one push during a swing (on the rigid body: one pure horizontal force on the base), for a
/// force in direction `direction` [rad, world frame] with the push's start and duration, for the
/// reduced model the controller plans with (on the rigid body `reduced_model:` with the URDF's
/// mass and standing CoM height) and the reduced-order simulator's default limits: the controller's
/// CMP bound, the reach box, the steps fixed at the plan when an ICP controller does not adjust
/// them, the speed-up's earliest touchdown. nullopt when there is no single push during a swing or
/// the remaining feet do not share a yaw. `pushed_step`, when given, receives the index of the
/// pushed swing's step. The ICP at the push start is `dcm_at_push` (world frame, e.g. measured in
/// an unpushed run of the same controller) when given, else the ICP planner's reference, which the
/// ICP controllers track.
std::optional<dynamics::PushBoundProblem> capture_bound_problem(
    const ClosedLoopConfig& config, double direction, std::size_t* pushed_step = nullptr,
    const std::optional<Eigen::Vector2d>& dcm_at_push = std::nullopt);

}  // namespace fmpc::experiments
