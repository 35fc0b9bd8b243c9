#include "fmpc/experiments/args.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace fmpc::experiments {

Args& Args::option(const std::string& name, bool takes_value, const std::string& help) {
  specs_.emplace_back(name, Spec{takes_value, help});
  return *this;
}

void Args::parse(const std::vector<std::string>& args) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() > 2 && a.rfind("--", 0) == 0) {
      std::string name = a.substr(2), value;
      const auto eq = name.find('=');
      bool inline_value = false;
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      const auto it = std::find_if(specs_.begin(), specs_.end(),
                                   [&](const auto& s) { return s.first == name; });
      if (it == specs_.end()) throw UsageError("unknown option --" + name);
      if (it->second.takes_value) {
        if (!inline_value) {
          if (i + 1 >= args.size()) throw UsageError("option --" + name + " expects a value");
          value = args[++i];
        }
      } else if (inline_value) {
        throw UsageError("option --" + name + " takes no value");
      }
      values_[name] = value;
    } else {
      positional_.push_back(a);
    }
  }
}

bool Args::has(const std::string& name) const { return values_.count(name) != 0; }

std::string Args::get(const std::string& name, const std::string& fallback) const {
  const auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

double Args::get_double(const std::string& name, double fallback) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    throw UsageError("option --" + name + ": expected a finite number, got '" + it->second + "'");
  return v;
}

int Args::get_int(const std::string& name, int fallback) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(it->second.c_str(), &end, 10);
  if (it->second.empty() || *end != '\0' || errno == ERANGE || v < -2147483647L || v > 2147483647L)
    throw UsageError("option --" + name + ": expected an integer, got '" + it->second + "'");
  return static_cast<int>(v);
}

std::string Args::describe() const {
  std::ostringstream os;
  for (const auto& [name, spec] : specs_) {
    std::string left = "  --" + name + (spec.takes_value ? " VALUE" : "");
    if (left.size() < 24) left.resize(24, ' ');
    os << left << " " << spec.help << "\n";
  }
  return os.str();
}

bool wants_help(const std::vector<std::string>& args) {
  return std::any_of(args.begin(), args.end(),
                     [](const std::string& a) { return a == "--help" || a == "-h"; });
}

}  // namespace fmpc::experiments
