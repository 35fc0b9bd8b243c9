#include "fmpc/experiments/sweep.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "fmpc/experiments/bisection.hpp"
#include "fmpc/experiments/yaml_util.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr const char* kFormat = "fmpc-sweep-1";

// yaml-cpp nodes are not safe to read from several threads at once (shared memory holders), so
// every copy of the spec's base scenario is made under this lock; a case then owns its copy.
std::mutex& yaml_mutex() {
  static std::mutex m;
  return m;
}

ojson to_json(const SweepValue& v) {
  struct Visitor {
    ojson operator()(std::monostate) const { return nullptr; }
    ojson operator()(bool b) const { return b; }
    ojson operator()(std::int64_t i) const { return i; }
    ojson operator()(double d) const {
      if (std::isfinite(d)) return d;
      return sweep_value_text(d);  // JSON has no nan/inf: keep them as text
    }
    ojson operator()(const std::string& s) const { return s; }
  };
  return std::visit(Visitor{}, v);
}

SweepValue from_json(const ojson& j) {
  if (j.is_null()) return std::monostate{};
  if (j.is_boolean()) return j.get<bool>();
  if (j.is_number_integer()) return j.get<std::int64_t>();
  if (j.is_number_float()) return j.get<double>();
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "nan") return std::nan("");
    if (s == "inf") return HUGE_VAL;
    if (s == "-inf") return -HUGE_VAL;
    return s;
  }
  throw std::invalid_argument("journal: expected a scalar value, got " + j.dump());
}

std::string row_line(const SweepRow& row) {
  ojson fields = ojson::object();
  for (const SweepField& f : row.fields) fields[f.name] = to_json(f.value);
  ojson j = ojson::object();
  j["case"] = row.index;
  j["fields"] = std::move(fields);
  return j.dump() + "\n";
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path.string() + ": expected a readable file, got none");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void fsync_path(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// Writes a file by rename of a fsynced temporary: readers see the old or the new bytes.
void write_atomic(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << bytes;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fsync_path(tmp, false);
  fs::rename(tmp, path);
  fsync_path(path.parent_path().empty() ? fs::path(".") : path.parent_path(), true);
}

void write_all(int fd, const std::string& bytes, const std::string& what) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("cannot write " + what + ": " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string run_command(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) out += buf.data();
  ::pclose(p);
  return trim(out);
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The project revision: $FMPC_REVISION, else git in the folder of the running binary (the
// build folder lives in the source tree), else "unknown".
ojson project_revision() {
  ojson r = ojson::object();
  if (const char* env = std::getenv("FMPC_REVISION"); env != nullptr && *env != '\0') {
    r["commit"] = env;
    r["source"] = "FMPC_REVISION";
    return r;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const std::string dir = ec ? std::string(".") : exe.parent_path().string();
  const std::string git = "git -C " + shell_quote(dir) + " ";
  const std::string commit = run_command(git + "rev-parse HEAD 2>/dev/null");
  if (commit.size() != 40) {
    r["commit"] = "unknown";
    r["source"] = "none";
    return r;
  }
  r["commit"] = commit;
  r["source"] = "git";
  r["dirty"] = !run_command(git + "status --porcelain --untracked-files=no 2>/dev/null").empty();
  return r;
}

ojson machine_info() {
  ojson m = ojson::object();
  std::array<char, 256> host{};
  if (::gethostname(host.data(), host.size() - 1) == 0) m["hostname"] = host.data();
  struct utsname u {};
  if (::uname(&u) == 0) {
    m["os"] = std::string(u.sysname) + " " + u.release;
    m["arch"] = u.machine;
  }
  m["hardware_threads"] = std::thread::hardware_concurrency();
  return m;
}

std::string hex64(std::uint64_t v) {
  std::array<char, 17> hex{};
  std::snprintf(hex.data(), hex.size(), "%016llx", static_cast<unsigned long long>(v));
  return hex.data();
}

ojson manifest_json(const SweepSpec& spec, int shard, int shards, std::size_t shard_cases) {
  ojson m = ojson::object();
  m["format"] = kFormat;
  m["spec"] = {{"name", spec.name},
               {"kind", spec.kind},
               {"hash", spec.hash},
               {"file", fs::path(spec.file).filename().string()}};
  m["cases"] = spec.case_count();
  m["shard"] = {{"index", shard}, {"count", shards}};
  m["shard_cases"] = shard_cases;
  ojson params = ojson::array();
  for (const SweepParameter& p : spec.parameters) {
    ojson values = ojson::array();
    for (const SweepValue& v : p.values) values.push_back(to_json(v));
    params.push_back({{"name", p.name}, {"values", values}});
  }
  m["parameters"] = params;
  m["seeds"] = spec.seeds;
  m["seed_derivation"] =
      "case_seed = splitmix64(fnv1a64(\"NAME=VALUE;...seed=SEED\")) over the case's parameters";
  if (spec.bisection) {
    const SweepBisection& b = *spec.bisection;
    m["bisection"] = {
        {"name", b.name}, {"parameter", b.parameter}, {"low", b.low},
        {"high", b.high}, {"tolerance", b.tolerance}, {"success_field", b.success.field}};
    if (!b.fraction_of.empty()) m["bisection"]["fraction_of"] = b.fraction_of;
    if (b.verify_count > 0)
      m["bisection"]["verify"] = {{"count", b.verify_count}, {"spacing", b.verify_spacing}};
  }
  m["revision"] = project_revision();
  m["machine"] = machine_info();
  return m;
}

// Text of a ConfigError without its "FILE:LINE: KEY: " prefix.
std::string bare_message(const ConfigError& e) {
  std::string prefix = e.file();
  if (e.line() > 0) prefix += ":" + std::to_string(e.line());
  prefix += ": ";
  if (!e.key().empty()) prefix += e.key() + ": ";
  const std::string what = e.what();
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

bool path_starts_with(const std::string& key, const std::string& prefix) {
  if (key.rfind(prefix, 0) != 0) return false;
  return key.size() == prefix.size() || key[prefix.size()] == '.' || key[prefix.size()] == '[';
}

// Line of the deepest node of `root` along a dotted key ("a.b[2].c"). `cur` is moved along
// with reset(): a YAML::Node's operator= writes through to the node it refers to, which would
// overwrite `root` (the spec's base scenario) with its own child.
int line_along(const YAML::Node& root, const std::string& key) {
  YAML::Node cur;
  cur.reset(root);
  int line = yaml_line(root);
  std::string token;
  auto descend = [&](const std::string& name) {
    if (!cur.IsMap()) return false;
    const YAML::Node& c = cur;
    YAML::Node next = c[name];
    if (!next.IsDefined()) return false;
    cur.reset(next);
    if (yaml_line(cur) > 0) line = yaml_line(cur);
    return true;
  };
  std::size_t i = 0;
  while (i < key.size()) {
    const std::size_t j = key.find_first_of(".[", i);
    const std::string name = key.substr(i, j == std::string::npos ? std::string::npos : j - i);
    if (!name.empty() && !descend(name)) return line;
    if (j == std::string::npos) break;
    if (key[j] == '[') {
      const std::size_t close = key.find(']', j);
      if (close == std::string::npos) return line;
      const std::size_t idx = std::stoul(key.substr(j + 1, close - j - 1));
      if (!cur.IsSequence() || idx >= cur.size()) return line;
      const YAML::Node& c = cur;
      cur.reset(c[idx]);
      if (yaml_line(cur) > 0) line = yaml_line(cur);
      i = close + 1;
      if (i < key.size() && key[i] == '.') ++i;
    } else {
      i = j + 1;
    }
  }
  return line;
}

// A kind's error on a case's configuration, pointed back at the spec: a swept or bisected
// parameter at its line in the spec, anything else at its line in the base scenario.
[[noreturn]] void relocate(const SweepSpec& spec, const SweepCase& c, const ConfigError& e) {
  std::string where;
  for (const SweepField& p : c.parameters) where += " " + p.name + "=" + sweep_value_text(p.value);
  const std::string msg =
      bare_message(e) +
      (where.empty() ? "" : " (case " + std::to_string(c.index) + ":" + where + ")");
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    const SweepParameter& p = spec.parameters[k];
    if (p.overrides.empty() && path_starts_with(e.key(), p.name))
      throw ConfigError(spec.file, p.line, "parameters." + e.key(), msg);
    if (!p.overrides.empty()) {
      // A key a variant sets: at its line in the variant's mapping.
      const YAML::Node& over = p.overrides[c.choice[k]];
      const std::string top = e.key().substr(0, e.key().find_first_of(".["));
      const YAML::Node& o = over;
      if (o[top].IsDefined())
        throw ConfigError(spec.file, line_along(over, e.key()),
                          "parameters." + p.name + ".variants." +
                              sweep_value_text(p.values[c.choice[k]]) + "." + e.key(),
                          msg);
    }
  }
  if (spec.bisection && path_starts_with(e.key(), spec.bisection->parameter))
    throw ConfigError(spec.file, spec.bisection->line, "bisection.parameter: " + e.key(), msg);
  const int line = line_along(spec.base, e.key());
  const bool in_spec = spec.base_file == spec.file;
  throw ConfigError(spec.base_file, line, in_spec ? "base." + e.key() : e.key(), msg);
}

YAML::Node config_of(const SweepSpec& spec, const SweepCase& c, std::optional<double> bis) {
  std::lock_guard<std::mutex> lock(yaml_mutex());
  return sweep_case_config(spec, c, bis);
}

SweepSummary evaluate(const SweepSpec& spec, const SweepCaseKind& kind, const SweepCase& c,
                      std::optional<double> bis) {
  const YAML::Node config = config_of(spec, c, bis);
  return kind.run(SweepCaseInput{config, spec.base_file, c.case_seed});
}

// Progress on a terminal (one redrawn line) or as plain lines.
class Progress {
 public:
  Progress(std::ostream& log, std::size_t total, std::size_t already, std::size_t to_compute,
           bool bar)
      : log_(log), total_(total), done_(already), to_compute_(to_compute), bar_(bar) {
    start_ = last_ = Clock::now();
  }
  void tick() {
    ++done_;
    ++computed_;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    const bool last = computed_ == to_compute_;
    if (bar_ ? (since < 0.1 && !last) : (since < 5.0 && !last && !step_crossed())) return;
    last_ = now;
    print(now, last);
  }

 private:
  bool step_crossed() {
    // Plain lines: one per 10 % of the work (and at least every 5 s).
    const std::size_t step = std::max<std::size_t>(1, (to_compute_ + 9) / 10);
    return computed_ % step == 0;
  }
  void print(Clock::time_point now, bool last) {
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(computed_) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(to_compute_ - computed_) / rate : 0.0;
    const double frac = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 1;
    std::ostringstream s;
    s << std::fixed;
    if (bar_) {
      constexpr int kWidth = 30;
      const int fill = static_cast<int>(frac * kWidth);
      s << "\r[" << std::string(fill, '#') << std::string(kWidth - fill, '.') << "] ";
    } else {
      s << "sweep: ";
    }
    s << done_ << "/" << total_ << " cases (" << std::setprecision(0) << 100.0 * frac << " %), "
      << std::setprecision(2) << rate << " cases/s, ETA " << std::setprecision(0) << eta << " s";
    if (bar_) s << "   ";
    if (!bar_ || last) s << "\n";
    log_ << s.str() << std::flush;
  }

  std::ostream& log_;
  std::size_t total_, done_, to_compute_, computed_ = 0;
  bool bar_;
  Clock::time_point start_, last_;
};

std::string csv_cell(const SweepValue& v) {
  std::string s = sweep_value_text(v);
  if (std::holds_alternative<std::string>(v) && s.find_first_of(",\"\n\r") != std::string::npos) {
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return s;
}

ojson read_manifest(const fs::path& dir) {
  const fs::path p = dir / "manifest.json";
  try {
    return ojson::parse(read_file(p));
  } catch (const ojson::exception& e) {
    throw std::invalid_argument(p.string() + ": expected a sweep manifest, got invalid JSON (" +
                                e.what() + ")");
  }
}

}  // namespace

std::vector<SweepRow> read_sweep_journal(const std::string& path) {
  std::vector<SweepRow> rows;
  if (!fs::exists(path)) return rows;
  const std::string text = read_file(path);
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // a partial last line: the run was killed mid-write
    ++line_no;
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    try {
      const ojson j = ojson::parse(line);
      SweepRow row;
      row.index = j.at("case").get<std::size_t>();
      for (const auto& [name, value] : j.at("fields").items())
        row.fields.push_back({name, from_json(value)});
      rows.push_back(std::move(row));
    } catch (const std::exception& e) {
      throw std::invalid_argument(path + ":" + std::to_string(line_no) +
                                  ": expected a journal row, got an unreadable line (" + e.what() +
                                  ")");
    }
  }
  return rows;
}

std::string sweep_results_csv(std::vector<SweepRow> rows) {
  std::sort(rows.begin(), rows.end(),
            [](const SweepRow& a, const SweepRow& b) { return a.index < b.index; });
  std::vector<std::string> columns;
  std::set<std::string> seen;
  for (const SweepRow& r : rows)
    for (const SweepField& f : r.fields)
      if (seen.insert(f.name).second) columns.push_back(f.name);
  std::string out = "case";
  for (const std::string& c : columns) out += "," + c;
  out += "\n";
  for (const SweepRow& r : rows) {
    out += std::to_string(r.index);
    for (const std::string& c : columns) {
      out += ",";
      if (const SweepValue* v = find_field(r.fields, c)) out += csv_cell(*v);
    }
    out += "\n";
  }
  return out;
}

void validate_sweep(const SweepSpec& spec, const SweepCaseRegistry& registry) {
  const SweepCaseKind* kind = registry.find(spec.kind);
  if (kind == nullptr) {
    std::string names;
    for (const std::string& n : registry.names()) names += (names.empty() ? "" : ", ") + n;
    const YAML::Node root = load_yaml_string(spec.text, spec.file);
    throw ConfigError(spec.file, yaml_line(root["kind"]), "kind",
                      "expected one of " + names + ", got '" + spec.kind + "'");
  }
  const std::size_t n = spec.case_count();
  for (std::size_t i = 0; i < n; ++i) {
    const SweepCase c = sweep_case(spec, i);
    const std::optional<double> bis =
        spec.bisection ? std::optional<double>(spec.bisection->low) : std::nullopt;
    try {
      const YAML::Node config = config_of(spec, c, bis);
      kind->validate(SweepCaseInput{config, spec.base_file, c.case_seed});
    } catch (const ConfigError& e) {
      relocate(spec, c, e);
    }
  }
}

SweepRow run_sweep_case(const SweepSpec& spec, const SweepCaseKind& kind, std::size_t index) {
  const SweepCase c = sweep_case(spec, index);
  SweepRow row;
  row.index = index;
  row.fields = c.parameters;
  row.fields.push_back({"seed", c.seed});
  row.fields.push_back({"case_seed", hex64(c.case_seed)});
  const std::size_t base_fields = row.fields.size();
  try {
    if (!spec.bisection) {
      SweepSummary s = evaluate(spec, kind, c, std::nullopt);
      row.fields.insert(row.fields.end(), s.begin(), s.end());
    } else {
      // Largest passing value: success at `low` and failure at `high` bracket the threshold,
      // halved until the bracket is within the tolerance, then (verify) checked below.
      // The row keeps the summary of the run at the reported value (of the run at `low` when it
      // fails); without verification that is the last passing run.
      const SweepBisection& b = *spec.bisection;
      std::vector<std::pair<double, SweepSummary>> runs;
      const BisectionVerify verify{b.verify_count, b.verify_spacing};
      const BisectionResult r = bisect_threshold(b.low, b.high, b.tolerance, verify, [&](double x) {
        SweepSummary s = evaluate(spec, kind, c, x);
        const bool pass = b.success.holds(s);
        runs.emplace_back(x, std::move(s));
        return pass;
      });
      const double at = r.outcome == BisectionOutcome::fails_at_low ? b.low : r.pass;
      SweepSummary kept;
      for (auto& [x, s] : runs)
        if (x == at) kept = std::move(s);
      runs.clear();
      const std::int64_t evaluations = r.evaluations;
      SweepValue value, fail;
      std::string status;
      switch (r.outcome) {
        case BisectionOutcome::fails_at_low:
          status = "fails_at_low";
          fail = b.low;
          break;
        case BisectionOutcome::passes_at_high:
          status = "succeeds_at_high";
          value = b.high;
          break;
        case BisectionOutcome::bracketed:
          status = "bracketed";
          value = r.pass;
          fail = r.fail;
          break;
      }
      row.fields.push_back({b.name, value});
      row.fields.push_back({b.name + "_fail", fail});
      row.fields.push_back({b.name + "_status", status});
      row.fields.push_back({b.name + "_evaluations", evaluations});
      if (b.verify_count > 0) {
        // What the check found (columns only when asked for, so that the tables of specs
        // without `verify` keep their bytes).
        const bool passed = r.outcome != BisectionOutcome::fails_at_low;
        row.fields.push_back({b.name + "_monotone", r.monotone});
        row.fields.push_back(
            {b.name + "_largest_success", passed ? SweepValue(r.largest_pass) : SweepValue()});
        row.fields.push_back({b.name + "_verified_from", std::isnan(r.verified_from)
                                                             ? SweepValue()
                                                             : SweepValue(r.verified_from)});
        row.fields.push_back({b.name + "_verify_evaluations", std::int64_t{r.verify_evaluations}});
      }
      if (!b.fraction_of.empty()) {
        const SweepValue* of = find_field(kept, b.fraction_of);
        const double num = sweep_value_number(value).value_or(std::nan(""));
        const double den = of ? sweep_value_number(*of).value_or(std::nan("")) : std::nan("");
        row.fields.push_back(
            {b.name + "_fraction", std::isfinite(num) && std::isfinite(den) && den > 0.0
                                       ? SweepValue(num / den)
                                       : SweepValue()});
      }
      row.fields.insert(row.fields.end(), kept.begin(), kept.end());
    }
    std::set<std::string> names;
    for (const SweepField& f : row.fields)
      if (!names.insert(f.name).second)
        throw std::runtime_error("summary field '" + f.name + "' repeats a column name");
  } catch (const std::exception& e) {
    row.fields.resize(base_fields);
    row.fields.push_back({"error", std::string(e.what())});
  }
  return row;
}

SweepReport run_sweep(const SweepSpec& spec, const SweepCaseRegistry& registry,
                      const SweepOptions& options, std::ostream& log) {
  if (options.jobs < 1)
    throw std::invalid_argument("jobs: expected >= 1, got " + std::to_string(options.jobs));
  if (options.shards < 1 || options.shard < 1 || options.shard > options.shards)
    throw std::invalid_argument("shard: expected K/N with 1 <= K <= N, got " +
                                std::to_string(options.shard) + "/" +
                                std::to_string(options.shards));
  if (options.out_dir.empty()) throw std::invalid_argument("out: expected a folder, got none");
  validate_sweep(spec, registry);
  const SweepCaseKind& kind = *registry.find(spec.kind);

  SweepReport report;
  report.total_cases = spec.case_count();
  std::vector<std::size_t> shard_cases;
  const auto n_shards = static_cast<std::size_t>(options.shards);
  for (std::size_t i = static_cast<std::size_t>(options.shard - 1); i < report.total_cases;
       i += n_shards)
    shard_cases.push_back(i);
  report.shard_cases = shard_cases.size();

  const fs::path dir = options.out_dir;
  fs::create_directories(dir);
  const fs::path journal = dir / "journal.jsonl";
  const fs::path manifest = dir / "manifest.json";
  const bool has_journal = fs::exists(journal) && fs::file_size(journal) > 0;
  if (has_journal && !options.resume)
    throw std::invalid_argument("out: " + dir.string() +
                                " already holds a sweep (journal.jsonl); pass --resume to "
                                "continue it or choose another folder");
  const ojson fresh = manifest_json(spec, options.shard, options.shards, shard_cases.size());
  if (options.resume && fs::exists(manifest)) {
    const ojson old = read_manifest(dir);
    if (old.value("format", "") != kFormat || old["spec"].value("hash", "") != spec.hash ||
        old["shard"] != fresh["shard"])
      throw std::invalid_argument("resume: " + manifest.string() + " is for spec " +
                                  old["spec"].value("hash", "?") + " shard " + old["shard"].dump() +
                                  ", expected " + spec.hash + " shard " + fresh["shard"].dump() +
                                  " (the spec or --shard changed)");
  } else if (has_journal) {
    throw std::invalid_argument("resume: " + dir.string() + " has a journal but no manifest.json");
  } else {
    write_atomic(manifest, fresh.dump(2) + "\n");
    write_atomic(dir / "spec.yaml", spec.text);
  }

  // Finished cases; a partial last line (killed mid-write) is cut off before appending.
  std::set<std::size_t> done;
  if (fs::exists(journal)) {
    const std::string text = read_file(journal);
    const std::size_t keep = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
    if (keep != text.size()) fs::resize_file(journal, keep);
    for (const SweepRow& r : read_sweep_journal(journal.string())) {
      if (r.index >= report.total_cases ||
          r.index % n_shards != static_cast<std::size_t>(options.shard - 1))
        throw std::invalid_argument(journal.string() + ": case " + std::to_string(r.index) +
                                    " does not belong to shard " + fresh["shard"].dump());
      done.insert(r.index);
    }
  }
  report.resumed = done.size();
  std::vector<std::size_t> pending;
  for (std::size_t i : shard_cases)
    if (done.count(i) == 0) pending.push_back(i);
  if (options.max_cases >= 0 && pending.size() > static_cast<std::size_t>(options.max_cases))
    pending.resize(static_cast<std::size_t>(options.max_cases));

  const int jfd = ::open(journal.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (jfd < 0) throw std::runtime_error("cannot open " + journal.string());
  fsync_path(dir, true);  // the journal's directory entry is durable too
  const fs::path timings = dir / "timings.jsonl";
  const int tfd = ::open(timings.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (tfd < 0) {
    ::close(jfd);
    throw std::runtime_error("cannot open " + timings.string());
  }

  log << "sweep " << spec.name << " (" << spec.kind << "): " << report.total_cases
      << " cases, shard " << options.shard << "/" << options.shards << ": " << shard_cases.size()
      << " cases, " << done.size() << " already done, " << pending.size() << " to run on "
      << options.jobs << " thread" << (options.jobs == 1 ? "" : "s") << "\n";
  Progress progress(log, shard_cases.size(), done.size(), pending.size(), options.progress_bar);

  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex write_mutex;
  std::exception_ptr failure;
  std::size_t computed = 0, errors = 0, not_monotone = 0;
  const auto start = Clock::now();
  auto worker = [&] {
    while (!stop.load()) {
      const std::size_t k = next.fetch_add(1);
      if (k >= pending.size()) return;
      const auto t0 = Clock::now();
      SweepRow row = run_sweep_case(spec, kind, pending[k]);
      const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      std::lock_guard<std::mutex> lock(write_mutex);
      try {
        write_all(jfd, row_line(row), journal.string());
        if (::fsync(jfd) != 0)
          throw std::runtime_error("cannot fsync " + journal.string() + ": " +
                                   std::strerror(errno));
        ojson t = ojson::object();
        t["case"] = row.index;
        t["seconds"] = seconds;
        write_all(tfd, t.dump() + "\n", timings.string());
      } catch (...) {
        failure = std::current_exception();
        stop = true;
        return;
      }
      ++computed;
      if (find_field(row.fields, "error") != nullptr) ++errors;
      if (spec.bisection) {
        const SweepValue* m = find_field(row.fields, spec.bisection->name + "_monotone");
        if (m != nullptr && std::holds_alternative<bool>(*m) && !std::get<bool>(*m)) ++not_monotone;
      }
      progress.tick();
    }
  };
  const std::size_t n_threads =
      std::min<std::size_t>(static_cast<std::size_t>(options.jobs), pending.size());
  if (n_threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < n_threads; ++t) threads.emplace_back(worker);
    for (std::thread& t : threads) t.join();
  }
  ::close(jfd);
  ::close(tfd);
  if (failure) std::rethrow_exception(failure);
  report.computed = computed;
  report.errors = errors;
  report.not_monotone = not_monotone;
  report.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();

  const std::vector<SweepRow> rows = read_sweep_journal(journal.string());
  std::set<std::size_t> finished;
  for (const SweepRow& r : rows) finished.insert(r.index);
  report.complete = finished.size() == shard_cases.size();
  if (report.complete) {
    std::vector<SweepRow> unique;
    std::set<std::size_t> taken;
    for (const SweepRow& r : rows)
      if (taken.insert(r.index).second) unique.push_back(r);
    write_atomic(dir / "results.csv", sweep_results_csv(unique));
  }
  ojson t = ojson::object();
  t["jobs"] = options.jobs;
  t["computed_cases"] = computed;
  t["resumed_cases"] = report.resumed;
  t["wall_seconds"] = report.wall_seconds;
  t["cases_per_second"] =
      report.wall_seconds > 0 ? static_cast<double>(computed) / report.wall_seconds : 0.0;
  t["note"] = "measured on this machine; not a result (never compared across runs)";
  write_atomic(dir / "timings.json", t.dump(2) + "\n");
  return report;
}

void merge_sweep(const std::vector<std::string>& shard_dirs, const std::string& out_dir,
                 std::ostream& log) {
  if (shard_dirs.empty()) throw std::invalid_argument("merge: expected shard folders, got none");
  std::map<int, fs::path> by_index;
  ojson first;
  int count = 0;
  std::vector<SweepRow> rows;
  ojson machines = ojson::array();
  std::string timings;
  for (const std::string& d : shard_dirs) {
    const ojson m = read_manifest(d);
    if (m.value("format", "") != kFormat)
      throw std::invalid_argument(d + "/manifest.json: expected format " + kFormat);
    const int k = m["shard"].value("index", 0), n = m["shard"].value("count", 0);
    if (first.is_null()) {
      first = m;
      count = n;
    } else if (m["spec"]["hash"] != first["spec"]["hash"]) {
      throw std::invalid_argument(d + ": spec " + m["spec"]["hash"].get<std::string>() +
                                  " differs from " + first["spec"]["hash"].get<std::string>() +
                                  " of " + shard_dirs.front());
    } else if (n != count) {
      throw std::invalid_argument(d + ": shard count " + std::to_string(n) + " differs from " +
                                  std::to_string(count));
    }
    if (!by_index.emplace(k, d).second)
      throw std::invalid_argument(d + ": shard " + std::to_string(k) + " given twice");
    std::vector<SweepRow> shard_rows = read_sweep_journal((fs::path(d) / "journal.jsonl").string());
    std::set<std::size_t> seen;
    for (SweepRow& r : shard_rows)
      if (seen.insert(r.index).second) rows.push_back(std::move(r));
    if (seen.size() != m.value("shard_cases", std::size_t{0}))
      throw std::invalid_argument(d + ": shard " + std::to_string(k) + "/" + std::to_string(n) +
                                  " is incomplete (" + std::to_string(seen.size()) + " of " +
                                  std::to_string(m.value("shard_cases", 0)) +
                                  " cases); finish it with --resume");
    machines.push_back({{"shard", k}, {"machine", m["machine"]}, {"revision", m["revision"]}});
    if (fs::exists(fs::path(d) / "timings.jsonl"))
      timings += read_file(fs::path(d) / "timings.jsonl");
  }
  for (int k = 1; k <= count; ++k)
    if (by_index.count(k) == 0)
      throw std::invalid_argument("merge: shard " + std::to_string(k) + "/" +
                                  std::to_string(count) + " is missing");
  const std::size_t total = first.value("cases", std::size_t{0});
  if (rows.size() != total)
    throw std::invalid_argument("merge: expected " + std::to_string(total) + " cases, got " +
                                std::to_string(rows.size()));
  const fs::path out = out_dir;
  fs::create_directories(out);
  write_atomic(out / "results.csv", sweep_results_csv(rows));
  ojson m = first;
  m["shard"] = {{"index", 1}, {"count", 1}};
  m["shard_cases"] = total;
  m["merged_shards"] = machines;
  write_atomic(out / "manifest.json", m.dump(2) + "\n");
  write_atomic(out / "spec.yaml", read_file(by_index.begin()->second / "spec.yaml"));
  write_atomic(out / "timings.jsonl", timings);
  log << "merged " << count << " shards, " << total << " cases into "
      << (out / "results.csv").string() << "\n";
}

}  // namespace fmpc::experiments
