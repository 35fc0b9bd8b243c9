#pragma once
/// @file yaml_util.hpp
/// Strict YAML reading for every configuration file: each key is validated, unknown keys are
/// refused, and every error names the file, the 1-based line and the key (its dotted path).

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

namespace fmpc::experiments {

/// A configuration error: "FILE:LINE: KEY: expected ..., got ...". It is an
/// std::invalid_argument so callers that only know the toolkit's convention can catch it.
class ConfigError : public std::invalid_argument {
 public:
  ConfigError(const std::string& file, int line, const std::string& key,
              const std::string& message);
  /// The file the error is in.
  const std::string& file() const { return file_; }
  /// 1-based line of the offending node (0 when unknown).
  int line() const { return line_; }
  /// Dotted path of the offending key, e.g. "steps[2].yaw" (empty for the whole document).
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

/// Parses a YAML file; throws ConfigError when it cannot be read or is not valid YAML.
YAML::Node load_yaml_file(const std::string& path);

/// Parses YAML text, reporting errors against the name `file`.
YAML::Node load_yaml_string(const std::string& text, const std::string& file);

/// 1-based line of a node (yaml-cpp marks are 0-based; 0 when the node has no mark).
int yaml_line(const YAML::Node& node);

/// Reads one YAML mapping strictly: each getter marks its key as used, finish() refuses the
/// keys nobody asked for. Values are type- and range-checked; errors are ConfigError.
class YamlMap {
 public:
  /// `node` must be a mapping (else ConfigError); `key` is its dotted path ("" for the root).
  YamlMap(const YAML::Node& node, std::string file, std::string key);

  /// True when the key is present (and marks it as used).
  bool has(const std::string& name);
  /// A finite number.
  double number(const std::string& name);
  /// A finite number, or `fallback` when the key is absent.
  double number_or(const std::string& name, double fallback);
  /// A finite number > 0.
  double positive(const std::string& name);
  /// A whole number > 0 (a count: steps, iterations).
  int count(const std::string& name);
  /// A finite number >= 0.
  double non_negative(const std::string& name);
  /// A finite number >= 0, or `fallback` when absent.
  double non_negative_or(const std::string& name, double fallback);
  /// A string scalar.
  std::string string(const std::string& name);
  /// A string scalar, one of `allowed`.
  std::string choice(const std::string& name, const std::set<std::string>& allowed);
  /// A sequence of exactly 2 (3) finite numbers.
  Eigen::Vector2d vector2(const std::string& name);
  Eigen::Vector3d vector3(const std::string& name);
  /// A nested mapping.
  YamlMap map(const std::string& name);
  /// A sequence node (any length; elements are read by the caller).
  YAML::Node sequence(const std::string& name);
  /// Refuses keys that were never asked for (the first one in document order).
  void finish() const;

  /// The dotted path of a child key.
  std::string path(const std::string& name) const;
  /// The dotted path of element i of a child sequence.
  std::string path(const std::string& name, std::size_t i) const;
  const std::string& file() const { return file_; }
  const YAML::Node& node() const { return node_; }
  /// Throws a ConfigError at `at` for the given child key path.
  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& message) const;

 private:
  YAML::Node required(const std::string& name);

  YAML::Node node_;
  std::string file_;
  std::string key_;
  std::set<std::string> used_;
};

/// A finite number read from a scalar node (`key` for the message).
double yaml_number(const YAML::Node& node, const std::string& file, const std::string& key);

/// The shortest decimal text that reads back as exactly `value` (std::to_chars), "nan" for any
/// NaN, "inf" / "-inf": the one number writer of the CSV, YAML and key texts.
std::string shortest_number(double value);
/// shortest_number kept a YAML float (1 -> "1.0") so that a reader sees the intended type.
std::string exact_number(double value);

}  // namespace fmpc::experiments
