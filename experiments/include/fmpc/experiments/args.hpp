#pragma once
/// @file args.hpp
/// A small, strict command-line option parser: every option is declared, unknown ones are
/// refused with a message, values are parsed with range checks.

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fmpc::experiments {

/// Thrown for a usage error; the CLI prints it with the subcommand's usage and exits with 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Declared options of one subcommand and what was given.
class Args {
 public:
  /// Declares `--name VALUE` (takes_value) or the flag `--name`.
  Args& option(const std::string& name, bool takes_value, const std::string& help);
  /// Parses args (options anywhere, the rest positional). Throws UsageError.
  void parse(const std::vector<std::string>& args);

  bool has(const std::string& name) const;
  std::string get(const std::string& name, const std::string& fallback) const;
  double get_double(const std::string& name, double fallback) const;
  int get_int(const std::string& name, int fallback) const;
  const std::vector<std::string>& positional() const { return positional_; }
  /// "  --name VALUE   help" lines for the usage text.
  std::string describe() const;

 private:
  struct Spec {
    bool takes_value;
    std::string help;
  };
  std::vector<std::pair<std::string, Spec>> specs_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
};

/// True when the arguments ask for help (--help or -h anywhere).
bool wants_help(const std::vector<std::string>& args);

}  // namespace fmpc::experiments
