#pragma once
/// @file sweep_spec.hpp
/// A sweep specification (YAML): a case kind, a base scenario, parameters with grids or value
/// lists, seeds and an optional bisection target. Every key is validated; every error is a
/// ConfigError naming the file, line and key. The cases are the Cartesian product of the
/// parameter values (first parameter slowest) times the seeds (fastest), numbered from 0.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace fmpc::experiments {

/// One value in a sweep row: null, bool, integer, double or string.
using SweepValue = std::variant<std::monostate, bool, std::int64_t, double, std::string>;

/// A named value (a parameter, a summary field).
struct SweepField {
  std::string name;
  SweepValue value;
};

/// A case's summary: fields in the order the case kind writes them.
using SweepSummary = std::vector<SweepField>;

/// The field of `summary` called `name`, or nullptr.
const SweepValue* find_field(const SweepSummary& summary, const std::string& name);

/// Text of a value for CSV and messages: null -> "", bools true/false, doubles as the shortest
/// decimal that reads back exactly (nan, inf, -inf for non-finite ones).
std::string sweep_value_text(const SweepValue& value);

/// A number from a value (bool as 0/1); nullopt for null and strings.
std::optional<double> sweep_value_number(const SweepValue& value);

/// The typed value of a YAML scalar: true/false -> bool, an integer text -> int64, a number ->
/// double, anything else -> string.
SweepValue sweep_value_of_scalar(const std::string& text);

/// One swept parameter: a dotted path into the base scenario and its values, or (variants) a
/// label whose values name mappings merged into the base scenario.
struct SweepParameter {
  std::string name;                ///< dotted path, e.g. "push.direction_deg"; a label for variants
  std::vector<SweepValue> values;  ///< typed values (variant names), in sweep order
  std::vector<YAML::Node> nodes;   ///< the same values as YAML nodes (list items keep marks)
  /// Variants only: per value, the mapping deep-merged into the base scenario (mappings merge
  /// key by key, anything else replaces). Empty for a path parameter.
  std::vector<YAML::Node> overrides;
  int line = 0;  ///< line of the parameter in the spec
};

/// Success predicate on a case's summary: `field OP value`.
struct SweepPredicate {
  enum class Op { equals, not_equals, less_than, at_most, greater_than, at_least };
  std::string field;
  Op op = Op::equals;
  SweepValue value;
  /// True when the summary satisfies the predicate; false when the field is missing or null.
  bool holds(const SweepSummary& summary) const;
};

/// Largest value of `parameter` in [low, high] whose case satisfies `success`, by bisection to
/// `tolerance`. Bisection assumes success is monotone (it holds below the threshold, fails
/// above); with `verify_count` > 0 the result is checked on that many values below it, spaced by
/// `verify_spacing` (bisection.hpp), and the row says whether a lower value failed.
struct SweepBisection {
  std::string name;       ///< output column, e.g. "max_push_n"
  std::string parameter;  ///< dotted path into the base scenario
  double low = 0.0;
  double high = 0.0;
  double tolerance = 0.0;
  SweepPredicate success;
  /// Optional summary field F: adds the column NAME_fraction = NAME / F (F of the run at NAME;
  /// empty unless both are numbers and F > 0), e.g. the maximum push over its bound.
  std::string fraction_of;
  /// `verify: N` or `verify: {count: N, spacing: S}` (S defaults to the tolerance); 0: no check,
  /// and the row has the plain bisection's columns only.
  int verify_count = 0;
  double verify_spacing = 0.0;
  int line = 0;
};

/// A parsed, validated sweep spec.
struct SweepSpec {
  std::string file;       ///< path of the spec (for messages)
  std::string text;       ///< its bytes
  std::string hash;       ///< "fnv1a64:<16 hex digits>" of the bytes
  std::string name;       ///< spec name (default: the file stem)
  std::string kind;       ///< case kind (see sweep_cases.hpp)
  YAML::Node base;        ///< base scenario (a mapping; may be empty)
  std::string base_file;  ///< file the base scenario came from (the spec itself unless base_file:)
  std::vector<SweepParameter> parameters;
  std::vector<std::int64_t> seeds;
  std::optional<SweepBisection> bisection;

  /// Number of cases: product of the parameter value counts times the seed count.
  std::size_t case_count() const;
};

/// One case of a sweep.
struct SweepCase {
  std::size_t index = 0;            ///< 0-based, in spec order
  std::vector<std::size_t> choice;  ///< value index per parameter
  std::int64_t seed = 0;            ///< the spec's replicate seed
  std::uint64_t case_seed = 0;      ///< derived from the parameter values and the seed
  SweepSummary parameters;          ///< name -> value, in spec order
};

/// Reads and validates a spec file (ConfigError with file, line and key on any problem).
SweepSpec load_sweep_spec(const std::string& path);
/// Parses spec text; `file` names it in messages and resolves a relative `base_file`.
SweepSpec parse_sweep_spec(const std::string& text, const std::string& file);

/// Case `index` (< spec.case_count()).
SweepCase sweep_case(const SweepSpec& spec, std::size_t index);

/// The base scenario with the case's parameter values set at their dotted paths, and the
/// bisection parameter set to `bisection_value` when given. A deep copy: the spec is unchanged.
YAML::Node sweep_case_config(const SweepSpec& spec, const SweepCase& c,
                             std::optional<double> bisection_value = std::nullopt);

/// 64-bit FNV-1a of bytes.
std::uint64_t fnv1a64(const std::string& bytes);
/// SplitMix64 finalizer (a bijective mix of 64 bits).
std::uint64_t splitmix64(std::uint64_t x);

}  // namespace fmpc::experiments
