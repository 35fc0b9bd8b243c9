#pragma once
/// @file experiments_facade.hpp
/// The one place where the Python module reaches into the experiments library: plan, simulate
/// and sweep run the same code as `fmpc plan`, `fmpc sim` and `fmpc sweep` (the command
/// functions themselves, with their output folder) and hand back the JSON documents and the
/// CSV tables they wrote. No Python types here.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace fmpc::python {

/// A CSV table by columns: a column of integers without empty cells is int64 (uint64 when
/// its values need it, e.g. case seeds), one whose every non-empty cell reads as a number is
/// double (empty cells NaN), one of only "true"/"false" is boolean, any other is text.
struct Column {
  std::string name;
  std::variant<std::vector<double>, std::vector<std::int64_t>, std::vector<std::uint64_t>,
               std::vector<bool>, std::vector<std::string>>
      values;
};
using Table = std::vector<Column>;

/// Parses CSV text (a header line, quoted cells as the sweep engine writes them).
Table parse_csv(const std::string& text);

/// What one command run returns.
struct CommandRun {
  nlohmann::json document;  ///< plan.json / summary.json / the sweep's manifest.json
  Table table;              ///< plan trajectories / timeseries.csv / results.csv
  nlohmann::json timings;   ///< timings.json (measured, never part of a result)
  std::string log;          ///< what the command printed
};

/// Errors of the commands' inputs: the command's message without its "fmpc CMD: " prefix
/// ("FILE:LINE: KEY: ..." for configs).
class CommandError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// `fmpc plan CONFIG --out DIR --no-plot`; the table holds the plan's trajectories (t, dcm_x,
/// dcm_y, dcm_velocity_x, ..., com_y) when the solve produced them.
CommandRun run_plan(const std::string& config_path, const std::string& out_dir);

/// `fmpc sim CONFIG --out DIR --no-plot`: summary.json, timeseries.csv and timings.json.
CommandRun run_simulation(const std::string& config_path, const std::string& out_dir);

/// `fmpc sweep SPEC --out DIR --jobs N [--shard K/N|slurm] [--resume]`; the table is
/// results.csv (empty when the shard is incomplete), the document manifest.json.
CommandRun run_sweep(const std::string& spec_path, const std::string& out_dir, int jobs,
                     const std::optional<std::string>& shard, bool resume);

}  // namespace fmpc::python
