#include "fmpc/experiments/sweep_spec.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "fmpc/experiments/yaml_util.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing";
  if (node.IsNull()) return "null";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a sequence";
  return "a mapping";
}

// A non-negative integer key.
long long integer(YamlMap& m, const std::string& key, long long min_value) {
  const YAML::Node n = m.node()[key];
  const double v = m.number(key);
  if (v != std::floor(v) || v < static_cast<double>(min_value) || v > 1e15)
    m.fail(n, m.path(key),
           "expected an integer >= " + std::to_string(min_value) + ", got " + describe(n));
  return static_cast<long long>(v);
}

SweepValue scalar_value(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n.IsScalar())
    throw ConfigError(file, yaml_line(n), key, "expected a scalar value, got " + describe(n));
  return sweep_value_of_scalar(n.Scalar());
}

// A dotted path of identifiers.
void check_path(const std::string& path, const YAML::Node& at, const std::string& file,
                const std::string& key) {
  bool ok = !path.empty() && path.front() != '.' && path.back() != '.' &&
            path.find("..") == std::string::npos;
  for (char ch : path)
    ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.');
  if (!ok)
    throw ConfigError(file, yaml_line(at), key,
                      "expected a dotted path of names (letters, digits, _), got '" + path + "'");
}

SweepParameter parse_parameter(const std::string& name, const YAML::Node& node,
                               const std::string& file, const std::string& key) {
  SweepParameter p;
  p.name = name;
  p.line = yaml_line(node);
  if (node.IsSequence()) {
    if (node.size() == 0)
      throw ConfigError(file, yaml_line(node), key, "expected at least one value, got []");
    for (std::size_t i = 0; i < node.size(); ++i) {
      p.values.push_back(scalar_value(node[i], file, key + "[" + std::to_string(i) + "]"));
      p.nodes.push_back(node[i]);
    }
    return p;
  }
  YamlMap m(node, file, key);
  if (m.has("variants")) {
    YamlMap v = m.map("variants");
    for (const auto& kv : v.node()) {
      const std::string label = kv.first.Scalar();
      const std::string vkey = v.path(label);
      if (!kv.second.IsMap())
        throw ConfigError(file, yaml_line(kv.second), vkey,
                          "expected a mapping of scenario keys, got " + describe(kv.second));
      p.values.emplace_back(label);
      p.nodes.emplace_back(label);
      p.overrides.push_back(kv.second);
      v.has(label);
    }
    if (p.values.empty())
      v.fail(v.node(), m.path("variants"), "expected at least one variant, got {}");
    v.finish();
    m.finish();
    return p;
  }
  if (m.has("values")) {
    const YAML::Node seq = m.sequence("values");
    p = parse_parameter(name, seq, file, m.path("values"));
    p.line = yaml_line(node);
  } else {
    const double from = m.number("from");
    const double to = m.number("to");
    const bool has_count = m.has("count");
    const bool has_step = m.has("step");
    if (has_count == has_step)
      m.fail(node, key,
             "expected exactly one of 'count' or 'step', got " +
                 std::string(has_count ? "both" : "neither"));
    long long count = 0;
    if (has_count) {
      count = integer(m, "count", 1);
      if (count == 1 && from != to)
        m.fail(m.node()["count"], m.path("count"), "expected count >= 2 when from != to, got 1");
    } else {
      const double step = m.positive("step");
      const double n = (to - from) / step;
      if (n < -1e-9)
        m.fail(m.node()["to"], m.path("to"),
               "expected to >= from with a step, got " + exact_number(to) + " < " +
                   exact_number(from));
      // Points from + i step up to `to` (included when it is within 1e-9 steps of the grid).
      count = static_cast<long long>(std::floor(n + 1e-9)) + 1;
      if (count > 1000000) m.fail(node, key, "expected at most 1e6 values, got more");
      for (long long i = 0; i < count; ++i) {
        const double v = from + static_cast<double>(i) * step;
        p.values.emplace_back(v);
      }
    }
    if (has_count) {
      if (count > 1000000) m.fail(node, key, "expected at most 1e6 values, got more");
      for (long long i = 0; i < count; ++i) {
        // Linear interpolation that hits both ends exactly.
        const double t = count == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(count - 1);
        const double v = i == count - 1 ? to : from + (to - from) * t;
        p.values.emplace_back(v);
      }
    }
    for (const SweepValue& v : p.values) p.nodes.emplace_back(exact_number(std::get<double>(v)));
  }
  m.finish();
  return p;
}

SweepPredicate parse_predicate(YamlMap m, const std::string& key) {
  SweepPredicate pred;
  pred.field = m.string("field");
  static const std::array<std::pair<const char*, SweepPredicate::Op>, 6> ops{{
      {"equals", SweepPredicate::Op::equals},
      {"not_equals", SweepPredicate::Op::not_equals},
      {"less_than", SweepPredicate::Op::less_than},
      {"at_most", SweepPredicate::Op::at_most},
      {"greater_than", SweepPredicate::Op::greater_than},
      {"at_least", SweepPredicate::Op::at_least},
  }};
  int found = 0;
  for (const auto& [name, op] : ops) {
    if (!m.has(name)) continue;
    ++found;
    pred.op = op;
    const YAML::Node n = m.node()[name];
    if (op == SweepPredicate::Op::equals || op == SweepPredicate::Op::not_equals) {
      pred.value = scalar_value(n, m.file(), m.path(name));
    } else {
      pred.value = m.number(name);
    }
  }
  if (found != 1)
    m.fail(m.node(), key,
           "expected exactly one of equals, not_equals, less_than, at_most, greater_than, "
           "at_least, got " +
               std::to_string(found));
  m.finish();
  return pred;
}

// Merges mapping `over` into mapping `into`: mappings key by key, anything else replaces.
void deep_merge(YAML::Node into, const YAML::Node& over) {
  for (const auto& kv : over) {
    const std::string key = kv.first.Scalar();
    YAML::Node existing = into[key];
    if (kv.second.IsMap() && existing.IsMap()) {
      deep_merge(existing, kv.second);
    } else {
      into[key] = YAML::Clone(kv.second);
    }
  }
}

// Sets `value` at a dotted path of `root`, creating mappings on the way.
void set_path(YAML::Node root, const std::string& path, const YAML::Node& value) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (!next.IsMap()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next = chain.back()[parts[i]];
    }
    chain.push_back(next);
  }
  chain.back()[parts.back()] = value;
}

}  // namespace

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

const SweepValue* find_field(const SweepSummary& summary, const std::string& name) {
  for (const SweepField& f : summary)
    if (f.name == name) return &f.value;
  return nullptr;
}

std::string sweep_value_text(const SweepValue& value) {
  struct Visitor {
    std::string operator()(std::monostate) const { return ""; }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return shortest_number(d); }
    std::string operator()(const std::string& s) const { return s; }
  };
  return std::visit(Visitor{}, value);
}

std::optional<double> sweep_value_number(const SweepValue& value) {
  if (const auto* b = std::get_if<bool>(&value)) return *b ? 1.0 : 0.0;
  if (const auto* i = std::get_if<std::int64_t>(&value)) return static_cast<double>(*i);
  if (const auto* d = std::get_if<double>(&value)) return *d;
  return std::nullopt;
}

SweepValue sweep_value_of_scalar(const std::string& text) {
  if (text == "true") return true;
  if (text == "false") return false;
  {
    std::int64_t i = 0;
    const char* end = text.data() + text.size();
    const auto res = std::from_chars(text.data(), end, i);
    if (res.ec == std::errc() && res.ptr == end && !text.empty()) return i;
  }
  {
    double d = 0.0;
    const char* begin = text.data();
    if (!text.empty() && text.front() == '+') ++begin;
    const char* end = text.data() + text.size();
    const auto res = std::from_chars(begin, end, d);
    if (res.ec == std::errc() && res.ptr == end && begin != end && std::isfinite(d)) return d;
  }
  return text;
}

bool SweepPredicate::holds(const SweepSummary& summary) const {
  const SweepValue* v = find_field(summary, field);
  if (v == nullptr || std::holds_alternative<std::monostate>(*v)) return false;
  if (op == Op::equals || op == Op::not_equals) {
    bool eq = false;
    const auto a = sweep_value_number(*v), b = sweep_value_number(value);
    if (std::holds_alternative<std::string>(*v) || std::holds_alternative<std::string>(value))
      eq = sweep_value_text(*v) == sweep_value_text(value);
    else if (std::holds_alternative<bool>(*v) != std::holds_alternative<bool>(value))
      eq = false;
    else
      eq = a && b && *a == *b;
    return op == Op::equals ? eq : !eq;
  }
  const auto a = sweep_value_number(*v), b = sweep_value_number(value);
  if (!a || !b || std::isnan(*a)) return false;
  switch (op) {
    case Op::less_than:
      return *a < *b;
    case Op::at_most:
      return *a <= *b;
    case Op::greater_than:
      return *a > *b;
    case Op::at_least:
      return *a >= *b;
    default:
      return false;
  }
}

std::size_t SweepSpec::case_count() const {
  std::size_t n = seeds.size();
  for (const SweepParameter& p : parameters) n *= p.values.size();
  return n;
}

SweepSpec load_sweep_spec(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, "", "expected a readable file, got none");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_sweep_spec(text.str(), path);
}

SweepSpec parse_sweep_spec(const std::string& text, const std::string& file) {
  SweepSpec spec;
  spec.file = file;
  spec.text = text;
  const YAML::Node root = load_yaml_string(text, file);
  YamlMap m(root, file, "");
  std::string hashed = text;
  spec.name = m.has("name") ? m.string("name") : fs::path(file).stem().string();
  spec.kind = m.string("kind");
  spec.base_file = file;
  const bool has_base = m.has("base");
  const bool has_base_file = m.has("base_file");
  if (has_base && has_base_file)
    m.fail(root["base_file"], "base_file", "expected either base or base_file, got both");
  if (has_base) {
    spec.base = m.map("base").node();  // kept with its marks (never modified)
  } else if (has_base_file) {
    fs::path p = m.string("base_file");
    if (p.is_relative()) p = fs::path(file).parent_path() / p;
    spec.base_file = p.string();
    spec.base = load_yaml_file(spec.base_file);
    YamlMap check(spec.base, spec.base_file, "");  // must be a mapping
    std::ifstream in(spec.base_file, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    hashed += '\0' + bytes.str();  // the scenario is part of what the results depend on
  } else {
    spec.base = YAML::Node(YAML::NodeType::Map);
  }

  std::set<std::string> names;
  if (m.has("parameters")) {
    const YAML::Node params = m.map("parameters").node();
    for (const auto& kv : params) {
      const std::string name = kv.first.Scalar();
      const std::string key = "parameters." + name;
      check_path(name, kv.first, file, key);
      for (const std::string& other : names)
        if (name.rfind(other + ".", 0) == 0 || other.rfind(name + ".", 0) == 0)
          throw ConfigError(
              file, yaml_line(kv.first), key,
              "expected a parameter that does not nest inside '" + other + "', got one that does");
      names.insert(name);
      spec.parameters.push_back(parse_parameter(name, kv.second, file, key));
    }
  }

  if (m.has("seeds")) {
    const YAML::Node s = m.node()["seeds"];
    if (s.IsSequence()) {
      if (s.size() == 0) m.fail(s, "seeds", "expected at least one seed, got []");
      std::set<std::int64_t> seen;
      for (std::size_t i = 0; i < s.size(); ++i) {
        const std::string key = "seeds[" + std::to_string(i) + "]";
        const SweepValue v = scalar_value(s[i], file, key);
        const auto* seed = std::get_if<std::int64_t>(&v);
        if (seed == nullptr || *seed < 0)
          throw ConfigError(file, yaml_line(s[i]), key,
                            "expected a non-negative integer, got " + describe(s[i]));
        if (!seen.insert(*seed).second)
          throw ConfigError(file, yaml_line(s[i]), key, "expected distinct seeds, got a repeat");
        spec.seeds.push_back(*seed);
      }
    } else {
      YamlMap sm = m.map("seeds");
      const long long first = integer(sm, "first", 0);
      const long long count = integer(sm, "count", 1);
      sm.finish();
      for (long long i = 0; i < count; ++i) spec.seeds.push_back(first + i);
    }
  } else {
    spec.seeds.push_back(0);
  }

  if (m.has("bisection")) {
    YamlMap b = m.map("bisection");
    SweepBisection bis;
    bis.line = yaml_line(b.node());
    bis.name = b.string("name");
    check_path(bis.name, b.node()["name"], file, b.path("name"));
    bis.parameter = b.string("parameter");
    check_path(bis.parameter, b.node()["parameter"], file, b.path("parameter"));
    for (const std::string& other : names)
      if (bis.parameter == other || bis.parameter.rfind(other + ".", 0) == 0 ||
          other.rfind(bis.parameter + ".", 0) == 0)
        b.fail(b.node()["parameter"], b.path("parameter"),
               "expected a parameter that is not swept, got '" + bis.parameter + "' (swept as '" +
                   other + "')");
    bis.low = b.number("low");
    bis.high = b.number("high");
    if (!(bis.high > bis.low))
      b.fail(b.node()["high"], b.path("high"),
             "expected high > low (" + exact_number(bis.low) + "), got " + exact_number(bis.high));
    bis.tolerance = b.positive("tolerance");
    bis.success = parse_predicate(b.map("success"), b.path("success"));
    if (b.has("fraction_of")) bis.fraction_of = b.string("fraction_of");
    if (b.has("verify")) {
      // A count (spacing: the tolerance) or {count, spacing}.
      const YAML::Node v = b.node()["verify"];
      const std::string key = b.path("verify");
      long long count = 0;
      if (v.IsMap()) {
        YamlMap vm = b.map("verify");
        count = integer(vm, "count", 1);
        bis.verify_spacing = vm.has("spacing") ? vm.positive("spacing") : bis.tolerance;
        vm.finish();
      } else {
        count = integer(b, "verify", 1);
        bis.verify_spacing = bis.tolerance;
      }
      if (count > 1000)
        throw ConfigError(
            file, yaml_line(v), key,
            "expected at most 1000 verification values, got " + std::to_string(count));
      bis.verify_count = static_cast<int>(count);
    }
    b.finish();
    spec.bisection = bis;
  }
  m.finish();
  std::array<char, 17> hex{};
  std::snprintf(hex.data(), hex.size(), "%016llx",
                static_cast<unsigned long long>(fnv1a64(hashed)));
  spec.hash = std::string("fnv1a64:") + hex.data();
  if (spec.case_count() > 100000000)
    m.fail(root, "parameters", "expected at most 1e8 cases, got more");
  return spec;
}

SweepCase sweep_case(const SweepSpec& spec, std::size_t index) {
  SweepCase c;
  c.index = index;
  std::size_t rest = index;
  c.seed = spec.seeds[rest % spec.seeds.size()];
  rest /= spec.seeds.size();
  c.choice.assign(spec.parameters.size(), 0);
  for (std::size_t k = spec.parameters.size(); k-- > 0;) {
    const std::size_t n = spec.parameters[k].values.size();
    c.choice[k] = rest % n;
    rest /= n;
  }
  // The case seed depends on the parameter values and the replicate seed only: never on the
  // case's position, the shard or the thread that runs it.
  std::string key;
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    const SweepValue& v = spec.parameters[k].values[c.choice[k]];
    c.parameters.push_back({spec.parameters[k].name, v});
    key += spec.parameters[k].name + "=" + sweep_value_text(v) + ";";
  }
  key += "seed=" + std::to_string(c.seed);
  c.case_seed = splitmix64(fnv1a64(key));
  return c;
}

YAML::Node sweep_case_config(const SweepSpec& spec, const SweepCase& c,
                             std::optional<double> bisection_value) {
  YAML::Node config = YAML::Clone(spec.base);
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    const SweepParameter& p = spec.parameters[k];
    if (!p.overrides.empty())
      deep_merge(config, p.overrides[c.choice[k]]);
    else
      set_path(config, p.name, YAML::Clone(p.nodes[c.choice[k]]));
  }
  if (bisection_value && spec.bisection)
    set_path(config, spec.bisection->parameter, YAML::Node(exact_number(*bisection_value)));
  return config;
}

}  // namespace fmpc::experiments
