#pragma once
/// @file sweep.hpp
/// The sweep engine: runs the cases of a spec (sweep_spec.hpp) on a thread pool, writes each
/// finished case durably, resumes an interrupted run, runs deterministic shards and merges them.
///
/// Output folder of a run (or of one shard):
///   manifest.json   spec hash, name, kind, case count, shard, parameters, seeds, bisection,
///                   project revision, machine (written before the first case)
///   spec.yaml       the spec's bytes
///   journal.jsonl   one line per finished case, appended, flushed and fsynced (the durable log;
///                   its order depends on the threads)
///   timings.jsonl   measured seconds per case (not a result; never compared)
///   timings.json    wall time, cases per second, thread count of the last invocation
///   results.csv     every case of the shard sorted by case index: case, parameters, seed,
///                   case_seed, bisection columns, summary fields (written when the shard is
///                   complete, by atomic rename)
/// results.csv is bitwise identical across reruns, thread counts and shardings (after merge).

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include "fmpc/experiments/sweep_cases.hpp"
#include "fmpc/experiments/sweep_spec.hpp"

namespace fmpc::experiments {

/// How to run a sweep.
struct SweepOptions {
  std::string out_dir;
  int jobs = 1;               ///< worker threads (>= 1)
  int shard = 1;              ///< K of K/N (1-based)
  int shards = 1;             ///< N of K/N
  bool resume = false;        ///< continue a run in out_dir (else out_dir must hold no journal)
  bool progress_bar = false;  ///< redraw one line (a terminal); else plain lines
  int max_cases = -1;         ///< stop after computing this many cases (tests; -1: all)
};

/// What a run did.
struct SweepReport {
  std::size_t total_cases = 0;  ///< in the whole spec
  std::size_t shard_cases = 0;  ///< in this shard
  std::size_t resumed = 0;      ///< found finished in the journal
  std::size_t computed = 0;     ///< computed by this invocation
  std::size_t errors = 0;       ///< cases whose kind threw (their row has an `error` field)
  /// Computed cases whose bisection check found a failure below a success (`NAME_monotone`
  /// false; only with `bisection.verify`).
  std::size_t not_monotone = 0;
  double wall_seconds = 0.0;
  bool complete = false;  ///< every case of the shard is in the journal (results.csv written)
};

/// One finished case as it appears in the journal.
struct SweepRow {
  std::size_t index = 0;
  SweepSummary fields;  ///< parameters, seed, case_seed, bisection columns, summary fields
};

/// Checks that every case of the spec is valid for its kind (ConfigError naming the spec's or the
/// base file's line and key). Throws ConfigError if the kind is unknown.
void validate_sweep(const SweepSpec& spec, const SweepCaseRegistry& registry);

/// Runs one case (with its bisection, if any) and returns its row; a kind's exception becomes an
/// `error` field.
SweepRow run_sweep_case(const SweepSpec& spec, const SweepCaseKind& kind, std::size_t index);

/// Runs (or resumes) the spec's shard into options.out_dir; progress goes to `log`. Throws
/// std::invalid_argument for an out_dir that holds another sweep or for bad options.
SweepReport run_sweep(const SweepSpec& spec, const SweepCaseRegistry& registry,
                      const SweepOptions& options, std::ostream& log);

/// Joins the folders of shards 1..N of one spec (any order) into out_dir: results.csv identical to
/// a single run's, a manifest and the shards' timings. Throws std::invalid_argument when the
/// shards are not one complete set of the same spec.
void merge_sweep(const std::vector<std::string>& shard_dirs, const std::string& out_dir,
                 std::ostream& log);

/// Reads the complete lines of a journal (a trailing partial line is ignored).
std::vector<SweepRow> read_sweep_journal(const std::string& path);

/// The results table of rows (sorted by case index, columns by first appearance).
std::string sweep_results_csv(std::vector<SweepRow> rows);

}  // namespace fmpc::experiments
