/// @file cmd_sweep.cpp
/// `fmpc sweep SPEC.yaml --out DIR [--jobs N] [--shard K/N] [--resume]`, `fmpc sweep merge
/// --out DIR SHARD_DIR...` and `fmpc sweep kinds`: the front of the sweep engine (sweep.hpp).
#include <unistd.h>

#include <charconv>
#include <cstdlib>
#include <iostream>
#include <ostream>
#include <thread>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/sweep.hpp"
#include "fmpc/experiments/yaml_util.hpp"

namespace fmpc::experiments {
namespace {

const char* kSweepUsage =
    "usage: fmpc sweep SPEC.yaml --out DIR [--jobs N] [--shard K/N|slurm] [--resume] [--progress "
    "auto|bar|lines]\n"
    "       fmpc sweep merge --out DIR SHARD_DIR...\n"
    "       fmpc sweep kinds\n"
    "Runs the cases of a sweep spec (base scenario x parameter grids x seeds, optional bisection\n"
    "with a check of monotonicity below its result) on N threads. Each finished case is appended "
    "to DIR/journal.jsonl and fsynced, so a run\n"
    "killed at any moment continues with --resume without recomputing finished cases.\n"
    "--shard K/N runs cases K-1, K-1+N, K-1+2N, ... (K = 1..N); --shard slurm takes K and N from\n"
    "the Slurm job array (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT); `merge` joins the shard\n"
    "folders into one results.csv identical to a single run's. Writes into DIR:\n"
    "  results.csv    one row per case (parameters, seed, bisection columns, summary fields),\n"
    "                 sorted by case; bitwise identical across reruns, threads and shards\n"
    "  manifest.json  spec hash, cases, shard, parameters, seeds, revision, machine\n"
    "  journal.jsonl  the durable per-case log; spec.yaml  the spec's bytes\n"
    "  timings.jsonl, timings.json  measured times (not results)\n"
    "Spec format and recipes (Slurm job arrays, GNU parallel): docs/sweeps.md.\n"
    "Exit code 0 when the shard ran to completion, 2 for usage errors or an invalid spec\n"
    "(the message names the file, line and key), 1 for other failures.\n";

Args sweep_args() {
  Args a;
  a.option("out", true, "output folder (created if missing); required")
      .option("jobs", true, "worker threads (default: hardware threads)")
      .option("shard", true,
              "K/N: run the K-th of N deterministic slices (default 1/1); slurm: K and N of "
              "the Slurm job array task (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT)")
      .option("resume", false, "continue the run in --out (recomputes nothing finished)")
      .option("progress", true, "auto (bar on a terminal, else lines), bar or lines")
      .option("max-cases", true, "stop after computing this many cases (for tests)")
      .option("help", false, "show this help");
  return a;
}

void parse_shard(const std::string& text, int& k, int& n) {
  const std::size_t slash = text.find('/');
  auto parse = [&](const std::string& s, int& v) {
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    return res.ec == std::errc() && res.ptr == s.data() + s.size();
  };
  if (slash == std::string::npos || !parse(text.substr(0, slash), k) ||
      !parse(text.substr(slash + 1), n) || n < 1 || k < 1 || k > n)
    throw UsageError("option --shard: expected K/N with 1 <= K <= N, got '" + text + "'");
}

// `--shard slurm`: the task of a job array submitted with --array=FIRST-LAST (no step), so
// that K = SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1 runs from 1 to
// N = SLURM_ARRAY_TASK_COUNT whatever the first index is (1-16 or 0-15).
void slurm_shard(int& k, int& n) {
  auto env = [](const char* name, bool required, int fallback) {
    const char* v = std::getenv(name);
    if (v == nullptr || *v == '\0') {
      if (!required) return fallback;
      throw UsageError(std::string("option --shard slurm: expected the job array variable ") +
                       name + " in the environment (set by sbatch --array), got none");
    }
    int x = 0;
    const std::string s(v);
    const auto res = std::from_chars(s.data(), s.data() + s.size(), x);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size())
      throw UsageError(std::string("option --shard slurm: expected an integer in ") + name +
                       ", got '" + s + "'");
    return x;
  };
  const int id = env("SLURM_ARRAY_TASK_ID", true, 0);
  n = env("SLURM_ARRAY_TASK_COUNT", true, 0);
  const int first = env("SLURM_ARRAY_TASK_MIN", false, 1);
  const int last = env("SLURM_ARRAY_TASK_MAX", false, first + n - 1);
  if (last - first + 1 != n)
    throw UsageError(
        "option --shard slurm: expected a job array without steps or gaps "
        "(SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1 = SLURM_ARRAY_TASK_COUNT), "
        "got " +
        std::to_string(first) + "-" + std::to_string(last) + " with " + std::to_string(n) +
        " tasks");
  k = id - first + 1;
  if (n < 1 || k < 1 || k > n)
    throw UsageError("option --shard slurm: expected SLURM_ARRAY_TASK_ID in " +
                     std::to_string(first) + ".." + std::to_string(last) + ", got " +
                     std::to_string(id));
}

int merge_command(const CommandArgs& args, std::ostream& out, std::ostream& err) {
  Args a;
  a.option("out", true, "output folder; required").option("help", false, "show this help");
  a.parse(args);
  if (!a.has("out")) throw UsageError("merge: --out DIR is required");
  if (a.positional().empty()) throw UsageError("merge: expected shard folders, got none");
  try {
    merge_sweep(a.positional(), a.get("out", ""), out);
  } catch (const std::invalid_argument& e) {
    err << "fmpc sweep merge: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace

int cmd_sweep(const CommandArgs& args, std::ostream& out, std::ostream& err) {
  if (wants_help(args)) {
    out << kSweepUsage << sweep_args().describe();
    return 0;
  }
  if (!args.empty() && args[0] == "merge")
    return merge_command(CommandArgs(args.begin() + 1, args.end()), out, err);
  if (!args.empty() && args[0] == "kinds") {
    const SweepCaseRegistry& reg = SweepCaseRegistry::builtin();
    for (const std::string& name : reg.names())
      out << name << ": " << reg.find(name)->description << "\n";
    return 0;
  }
  Args a = sweep_args();
  a.parse(args);
  if (a.positional().size() != 1) throw UsageError("expected one SPEC.yaml");
  if (!a.has("out")) throw UsageError("--out DIR is required");
  SweepOptions options;
  options.out_dir = a.get("out", "");
  const int hw = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  options.jobs = a.get_int("jobs", hw);
  if (options.jobs < 1) throw UsageError("option --jobs: expected >= 1");
  if (a.has("shard")) {
    const std::string shard = a.get("shard", "");
    if (shard == "slurm") {
      slurm_shard(options.shard, options.shards);
    } else {
      parse_shard(shard, options.shard, options.shards);
    }
  }
  options.resume = a.has("resume");
  options.max_cases = a.get_int("max-cases", -1);
  const std::string progress = a.get("progress", "auto");
  if (progress == "auto") {
    options.progress_bar = &err == &std::cerr && ::isatty(STDERR_FILENO) == 1;
  } else if (progress == "bar" || progress == "lines") {
    options.progress_bar = progress == "bar";
  } else {
    throw UsageError("option --progress: expected auto, bar or lines, got '" + progress + "'");
  }
  SweepReport report;
  bool verified = false;
  try {
    const SweepSpec spec = load_sweep_spec(a.positional()[0]);
    verified = spec.bisection && spec.bisection->verify_count > 0;
    report = run_sweep(spec, SweepCaseRegistry::builtin(), options, err);
  } catch (const std::invalid_argument& e) {  // ConfigError included
    err << "fmpc sweep: " << e.what() << "\n";
    return 2;
  }
  out << "sweep: " << report.computed << " cases computed, " << report.resumed << " resumed, "
      << report.errors << " with errors, " << report.wall_seconds << " s";
  if (report.wall_seconds > 0 && report.computed > 0)
    out << " (" << static_cast<double>(report.computed) / report.wall_seconds << " cases/s)";
  if (verified) out << "; " << report.not_monotone << " of the computed cases not monotone";
  out << "\n";
  if (report.complete) {
    out << "results: " << options.out_dir << "/results.csv\n";
    return 0;
  }
  out << "incomplete: " << (report.shard_cases - report.resumed - report.computed)
      << " cases left; continue with --resume\n";
  return 0;
}

}  // namespace fmpc::experiments
