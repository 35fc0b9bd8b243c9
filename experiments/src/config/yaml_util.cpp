#include "fmpc/experiments/yaml_util.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace fmpc::experiments {
namespace {

std::string locate(const std::string& file, int line, const std::string& key,
                   const std::string& message) {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ":" << line;
  os << ": ";
  if (!key.empty()) os << key << ": ";
  os << message;
  return os.str();
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Undefined:
      return "nothing";
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Map:
      return "a mapping";
  }
  return "?";
}

YAML::Node parse(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    throw ConfigError(file, line, "", "malformed YAML: " + e.msg);
  }
}

}  // namespace

ConfigError::ConfigError(const std::string& file, int line, const std::string& key,
                         const std::string& message)
    : std::invalid_argument(locate(file, line, key, message)),
      file_(file),
      line_(line),
      key_(key) {}

YAML::Node load_yaml_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, "", "expected a readable file, got none");
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

YAML::Node load_yaml_string(const std::string& text, const std::string& file) {
  return parse(text, file);
}

int yaml_line(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark m = node.Mark();
  return m.is_null() ? 0 : m.line + 1;
}

double yaml_number(const YAML::Node& node, const std::string& file, const std::string& key) {
  if (!node.IsScalar())
    throw ConfigError(file, yaml_line(node), key, "expected a number, got " + describe(node));
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw ConfigError(file, yaml_line(node), key, "expected a number, got " + describe(node));
  }
  if (!std::isfinite(v))
    throw ConfigError(file, yaml_line(node), key,
                      "expected a finite number, got " + describe(node));
  return v;
}

std::string shortest_number(double value) {
  if (std::isnan(value)) return "nan";
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return std::string(buf.data(), res.ptr);
}

std::string exact_number(double value) {
  std::string s = shortest_number(value);
  // Keep the text a YAML float (1 -> 1.0) so a reader sees the intended type.
  if (std::isfinite(value) && s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

YamlMap::YamlMap(const YAML::Node& node, std::string file, std::string key)
    : node_(node), file_(std::move(file)), key_(std::move(key)) {
  if (!node_.IsMap())
    throw ConfigError(file_, yaml_line(node_), key_, "expected a mapping, got " + describe(node_));
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : describe(kv.first);
    if (!seen.insert(name).second)
      throw ConfigError(file_, yaml_line(kv.first), path(name),
                        "expected a unique key, got it twice");
  }
}

std::string YamlMap::path(const std::string& name) const {
  return key_.empty() ? name : key_ + "." + name;
}

std::string YamlMap::path(const std::string& name, std::size_t i) const {
  return path(name) + "[" + std::to_string(i) + "]";
}

void YamlMap::fail(const YAML::Node& at, const std::string& key, const std::string& message) const {
  throw ConfigError(file_, yaml_line(at), key, message);
}

bool YamlMap::has(const std::string& name) {
  used_.insert(name);
  const YAML::Node& n = node_;
  return n[name].IsDefined();
}

YAML::Node YamlMap::required(const std::string& name) {
  used_.insert(name);
  const YAML::Node& n = node_;
  YAML::Node child = n[name];
  // A missing key is reported at the mapping that should hold it.
  if (!child.IsDefined()) fail(node_, path(name), "expected this key, got nothing (missing key)");
  return child;
}

double YamlMap::number(const std::string& name) {
  return yaml_number(required(name), file_, path(name));
}

double YamlMap::number_or(const std::string& name, double fallback) {
  return has(name) ? number(name) : fallback;
}

double YamlMap::positive(const std::string& name) {
  const YAML::Node n = required(name);
  const double v = yaml_number(n, file_, path(name));
  if (!(v > 0.0)) fail(n, path(name), "expected a positive number, got " + describe(n));
  return v;
}

int YamlMap::count(const std::string& name) {
  const double v = positive(name);
  if (v != std::floor(v))
    fail(node_[name], path(name), "expected a whole number, got " + std::to_string(v));
  return static_cast<int>(v);
}

double YamlMap::non_negative(const std::string& name) {
  const YAML::Node n = required(name);
  const double v = yaml_number(n, file_, path(name));
  if (!(v >= 0.0)) fail(n, path(name), "expected a non-negative number, got " + describe(n));
  return v;
}

double YamlMap::non_negative_or(const std::string& name, double fallback) {
  return has(name) ? non_negative(name) : fallback;
}

std::string YamlMap::string(const std::string& name) {
  const YAML::Node n = required(name);
  if (!n.IsScalar()) fail(n, path(name), "expected a string, got " + describe(n));
  return n.Scalar();
}

std::string YamlMap::choice(const std::string& name, const std::set<std::string>& allowed) {
  const YAML::Node n = required(name);
  const std::string v = n.IsScalar() ? n.Scalar() : std::string();
  if (!n.IsScalar() || allowed.count(v) == 0) {
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : " or ") + a;
    fail(n, path(name), "expected " + list + ", got " + describe(n));
  }
  return v;
}

Eigen::Vector2d YamlMap::vector2(const std::string& name) {
  const YAML::Node n = required(name);
  if (!n.IsSequence() || n.size() != 2)
    fail(n, path(name),
         "expected a sequence of 2 numbers, got " + describe(n) +
             (n.IsSequence() ? " of " + std::to_string(n.size()) : ""));
  return {yaml_number(n[0], file_, path(name, 0)), yaml_number(n[1], file_, path(name, 1))};
}

Eigen::Vector3d YamlMap::vector3(const std::string& name) {
  const YAML::Node n = required(name);
  if (!n.IsSequence() || n.size() != 3)
    fail(n, path(name),
         "expected a sequence of 3 numbers, got " + describe(n) +
             (n.IsSequence() ? " of " + std::to_string(n.size()) : ""));
  return {yaml_number(n[0], file_, path(name, 0)), yaml_number(n[1], file_, path(name, 1)),
          yaml_number(n[2], file_, path(name, 2))};
}

YamlMap YamlMap::map(const std::string& name) { return YamlMap(required(name), file_, path(name)); }

YAML::Node YamlMap::sequence(const std::string& name) {
  const YAML::Node n = required(name);
  if (!n.IsSequence()) fail(n, path(name), "expected a sequence, got " + describe(n));
  return n;
}

void YamlMap::finish() const {
  for (const auto& kv : node_) {
    const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : describe(kv.first);
    if (used_.count(name) != 0) continue;
    std::string known;
    for (const std::string& k : used_) known += (known.empty() ? "" : ", ") + k;
    fail(kv.first, path(name), "unknown key (expected one of: " + known + ")");
  }
}

}  // namespace fmpc::experiments
