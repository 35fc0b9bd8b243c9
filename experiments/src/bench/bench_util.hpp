#pragma once
/// @file bench_util.hpp
/// Small helpers shared by the `fmpc bench` tables and the Google Benchmark programs: the
/// clocks they read, order statistics of the per-call times, the machine's load average, the
/// options every bench command reads the same way and the `--peers` list option. Internal to
/// experiments/ (not installed).
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "fmpc/experiments/args.hpp"

namespace fmpc::experiments::bench {

using Clock = std::chrono::steady_clock;

/// CPU time of the calling thread [s]: per-call times on a shared machine, where a wall clock
/// would count other processes' time slices.
inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// CPU time of the whole process [s] (all its threads).
inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Wall time from a to b [s].
inline double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// The q-quantile (0 <= q <= 1) of v, linearly interpolated between order statistics; NaN for
/// an empty v.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

/// The largest entry of v; NaN for an empty v.
inline double max_of(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
}

/// The 1, 5 and 15 minute load averages from /proc/loadavg ("" where unavailable): the machine
/// is shared, so a timing is only meaningful next to the load it was taken under.
inline std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  if (!(f >> a >> b >> c)) return "";
  return a + " " + b + " " + c;
}

/// Parses the options of a `fmpc bench` command, which takes no positional argument; false when
/// help was asked for, after printing `usage` and the options to `out` (nothing is parsed then).
inline bool parse_bench_options(Args& args, const std::vector<std::string>& argv, const char* usage,
                                std::ostream& out) {
  if (wants_help(argv)) {
    out << usage << "options:\n" << args.describe();
    return false;
  }
  args.parse(argv);
  if (!args.positional().empty())
    throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  return true;
}

/// The integer option `--name` (`fallback` when it is not given); a given value below `min` is
/// refused with a UsageError.
inline int int_option(const Args& args, const std::string& name, int fallback, int min) {
  const int v = args.get_int(name, fallback);
  if (args.has(name) && v < min)
    throw UsageError("--" + name + ": expected >= " + std::to_string(min) + ", got " +
                     args.get(name, ""));
  return v;
}

/// Writes a bench table's JSON to `file` (`indent` as in nlohmann::json::dump); false, with
/// "WHO: cannot write FILE" on `err`, when the file cannot be opened.
inline bool write_json_file(const std::string& file, const nlohmann::json& doc, int indent,
                            const std::string& who, std::ostream& err) {
  std::ofstream f(file);
  if (!f) {
    err << who << ": cannot write " << file << "\n";
    return false;
  }
  f << doc.dump(indent) << "\n";
  return true;
}

/// The comma list of option `--peers`: which of `names` it selects (all of them when the option
/// is absent; `none` selects none). Throws UsageError for any other item.
inline std::map<std::string, bool> peer_selection(const Args& args,
                                                  std::initializer_list<const char*> names) {
  std::map<std::string, bool> use;
  std::string expected;
  for (const char* n : names) {
    use[n] = !args.has("peers");
    expected += std::string(n) + ", ";
  }
  if (!args.has("peers")) return use;
  std::stringstream ss(args.get("peers", ""));
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (use.count(item)) {
      use[item] = true;
    } else if (item != "none") {
      throw UsageError("--peers: expected " + expected.substr(0, expected.size() - 2) +
                       " or none, got '" + item + "'");
    }
  }
  return use;
}

}  // namespace fmpc::experiments::bench
