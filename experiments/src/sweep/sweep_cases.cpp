#include "fmpc/experiments/sweep_cases.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "fmpc/dynamics/capturability.hpp"
#include "fmpc/experiments/yaml_util.hpp"

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;

constexpr double kGravity = 9.81;

int small_integer(YamlMap& m, const std::string& key, int fallback, int lo, int hi) {
  if (!m.has(key)) return fallback;
  const double v = m.number(key);
  if (v != std::floor(v) || v < lo || v > hi)
    m.fail(m.node()[key], m.path(key),
           "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
               exact_number(v));
  return static_cast<int>(v);
}

// ---- capturability ---------------------------------------------------------------------------

struct CapturabilityCase {
  fd::CaptureLimits limits;
  double foot_radius = 0.0;
  double cmp_margin = 0.0;
  int max_steps = 3;
  std::optional<double> icp_offset;
  int samples = 0;
  double sample_radius = 0.0;
};

CapturabilityCase parse_capturability(const SweepCaseInput& in) {
  YamlMap m(in.config, in.file, "");
  CapturabilityCase c;
  const bool has_omega = m.has("omega"), has_height = m.has("com_height");
  if (has_omega == has_height)
    m.fail(in.config, "omega",
           std::string("expected exactly one of omega or com_height, got ") +
               (has_omega ? "both" : "neither"));
  c.limits.omega = has_omega ? m.positive("omega") : std::sqrt(kGravity / m.positive("com_height"));
  c.limits.min_step_time = m.positive("min_step_time");
  c.limits.max_step_length = m.positive("max_step_length");
  c.foot_radius = m.non_negative("foot_radius");
  c.cmp_margin = m.non_negative_or("cmp_margin", 0.0);
  c.limits.cop_radius = c.foot_radius + c.cmp_margin;
  c.max_steps = small_integer(m, "max_steps", 3, 0, 100);
  if (m.has("icp_offset")) c.icp_offset = m.non_negative("icp_offset");
  c.samples = small_integer(m, "samples", 0, 0, 100000000);
  if (c.samples > 0) c.sample_radius = m.positive("sample_radius");
  m.finish();
  try {
    c.limits.validate();
  } catch (const std::invalid_argument& e) {
    // "FIELD: expected ..." from dynamics, named by the key it came from.
    const std::string what = e.what();
    const std::size_t colon = what.find(": ");
    std::string key = colon == std::string::npos ? "" : what.substr(0, colon);
    if (key == "cop_radius") key = "foot_radius";
    throw ConfigError(in.file, 0, key, colon == std::string::npos ? what : what.substr(colon + 2));
  }
  return c;
}

// Uniform double in [0, 1) from 53 random bits.
double unit(std::uint64_t& state) {
  state = splitmix64(state);
  return static_cast<double>(state >> 11) * 0x1.0p-53;
}

SweepSummary run_capturability(const SweepCaseInput& in) {
  const CapturabilityCase c = parse_capturability(in);
  SweepSummary s;
  s.push_back({"omega", c.limits.omega});
  s.push_back({"capture_radius_m", c.limits.cop_radius});
  std::vector<double> margins;
  for (int n = 0; n <= c.max_steps; ++n) {
    margins.push_back(fd::capture_margin(c.limits, n));
    s.push_back({"margin_" + std::to_string(n) + "_m", margins.back()});
  }
  s.push_back({"margin_inf_m", fd::capture_margin_infinite(c.limits)});
  if (c.icp_offset) {
    // The ICP at the offset straight ahead of the ankle (the margins are radial, so the
    // direction does not matter).
    const std::optional<int> n = fd::steps_to_capture(
        Eigen::Vector2d(*c.icp_offset, 0.0), Eigen::Vector2d::Zero(), c.limits, c.max_steps);
    s.push_back({"steps_to_capture", n ? std::int64_t{*n} : std::int64_t{-1}});
    s.push_back({"captured", n.has_value()});
  }
  if (c.samples > 0) {
    // ICP offsets uniform on the disk of sample_radius about the ankle, drawn from the case
    // seed; the capturable fraction within max_steps against its closed form (d_N / R)^2.
    std::uint64_t state = in.seed;
    std::int64_t captured = 0;
    for (int i = 0; i < c.samples; ++i) {
      const double r = c.sample_radius * std::sqrt(unit(state));
      const double phi = 2.0 * std::numbers::pi * unit(state);
      const Eigen::Vector2d icp(r * std::cos(phi), r * std::sin(phi));
      if (fd::steps_to_capture(icp, Eigen::Vector2d::Zero(), c.limits, c.max_steps)) ++captured;
    }
    const double ratio = std::min(1.0, margins.back() / c.sample_radius);
    s.push_back({"sampled_capturable_fraction",
                 static_cast<double>(captured) / static_cast<double>(c.samples)});
    s.push_back({"capturable_fraction", ratio * ratio});
  }
  return s;
}

}  // namespace

void SweepCaseRegistry::add(SweepCaseKind kind) {
  if (kind.name.empty() || !kind.validate || !kind.run)
    throw std::invalid_argument("case kind: expected a name, validate and run, got '" + kind.name +
                                "' with a missing part");
  if (find(kind.name) != nullptr)
    throw std::invalid_argument("case kind: expected a new name, got '" + kind.name + "' twice");
  kinds_.push_back(std::move(kind));
}

const SweepCaseKind* SweepCaseRegistry::find(const std::string& name) const {
  for (const SweepCaseKind& k : kinds_)
    if (k.name == name) return &k;
  return nullptr;
}

std::vector<std::string> SweepCaseRegistry::names() const {
  std::vector<std::string> n;
  for (const SweepCaseKind& k : kinds_) n.push_back(k.name);
  std::sort(n.begin(), n.end());
  return n;
}

const SweepCaseRegistry& SweepCaseRegistry::builtin() {
  // Registered explicitly (not by static initializers, which a static library may drop).
  static const SweepCaseRegistry registry = [] {
    SweepCaseRegistry r;
    register_capturability_case(r);
    register_closed_loop_case(r);
    return r;
  }();
  return registry;
}

void register_capturability_case(SweepCaseRegistry& registry) {
  registry.add(SweepCaseKind{
      "capturability",
      "N-step capture margins of the LIPM (Koolen et al. 2012) for omega or com_height, "
      "min_step_time, max_step_length, foot_radius, cmp_margin, max_steps; optional icp_offset "
      "(steps needed) and samples/sample_radius (seeded Monte Carlo capturable fraction)",
      [](const SweepCaseInput& in) { parse_capturability(in); }, run_capturability});
}

}  // namespace fmpc::experiments
