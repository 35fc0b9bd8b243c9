/// @file experiments_facade.cpp
/// plan / simulate / sweep of the Python module through the `fmpc` command functions
/// (experiments_facade.hpp). This is the only file of the module that includes experiments/.
#include "experiments_facade.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"

namespace fmpc::python {
namespace {

namespace fs = std::filesystem;
using CommandFn = int (*)(const std::vector<std::string>&, std::ostream&, std::ostream&);

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json read_json(const fs::path& p) {
  if (!fs::exists(p)) return nullptr;
  return nlohmann::json::parse(read_file(p));
}

// Runs a command; exit code 2 (bad input) and usage errors become CommandError carrying the
// command's message, other nonzero codes are returned for the caller to judge.
int run_command(CommandFn fn, const std::string& name, const std::vector<std::string>& args,
                std::string& log) {
  std::ostringstream out, err;
  int rc = 0;
  try {
    rc = fn(args, out, err);
  } catch (const experiments::UsageError& e) {
    throw CommandError(e.what());
  }
  log = out.str() + err.str();
  if (rc == 2) {
    std::string message = err.str();
    const std::string prefix = "fmpc " + name + ": ";
    if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
    while (!message.empty() && message.back() == '\n') message.pop_back();
    throw CommandError(message.empty() ? "fmpc " + name + " refused its input" : message);
  }
  return rc;
}

bool read_number(const std::string& s, double& v) {
  if (s == "inf" || s == "+inf") {
    v = INFINITY;
    return true;
  }
  if (s == "-inf") {
    v = -INFINITY;
    return true;
  }
  if (s == "nan") {
    v = NAN;
    return true;
  }
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, v);
  return r.ec == std::errc() && r.ptr == end;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      row.push_back(std::move(cell));
      cell.clear();
      any = true;
    } else if (c == '\n') {
      row.push_back(std::move(cell));
      cell.clear();
      rows.push_back(std::move(row));
      row.clear();
      any = false;
    } else if (c != '\r') {
      cell += c;
      any = true;
    }
  }
  if (any) {
    row.push_back(std::move(cell));
    rows.push_back(std::move(row));
  }
  return rows;
}

// plan.json's trajectories ({t, x, y} objects on one time grid) as columns.
Table plan_table(const nlohmann::json& plan) {
  Table t;
  if (!plan.contains("dcm")) return t;
  t.push_back({"t", plan["dcm"]["t"].get<std::vector<double>>()});
  for (const char* key : {"dcm", "dcm_velocity", "vrp", "vrp_reference", "dcm_reference", "com"}) {
    if (!plan.contains(key)) continue;
    for (const char* axis : {"x", "y"})
      t.push_back({std::string(key) + "_" + axis, plan[key][axis].get<std::vector<double>>()});
  }
  return t;
}

}  // namespace

Table parse_csv(const std::string& text) {
  const std::vector<std::vector<std::string>> rows = csv_rows(text);
  Table table;
  if (rows.empty()) return table;
  const std::vector<std::string>& header = rows[0];
  for (std::size_t c = 0; c < header.size(); ++c) {
    std::vector<std::string> cells;
    for (std::size_t r = 1; r < rows.size(); ++r)
      cells.push_back(c < rows[r].size() ? rows[r][c] : std::string());
    const bool any = !cells.empty();
    bool numeric = true, boolean = any, signed_int = any, unsigned_int = any;
    std::vector<double> numbers;
    std::vector<std::int64_t> ints;
    std::vector<std::uint64_t> uints;
    for (const std::string& cell : cells) {
      double v = NAN;
      if (!cell.empty() && !read_number(cell, v)) numeric = false;
      numbers.push_back(v);
      if (cell != "true" && cell != "false") boolean = false;
      std::int64_t i = 0;
      std::uint64_t u = 0;
      const char* end = cell.data() + cell.size();
      const auto ri = std::from_chars(cell.data(), end, i);
      const auto ru = std::from_chars(cell.data(), end, u);
      signed_int = signed_int && !cell.empty() && ri.ec == std::errc() && ri.ptr == end;
      unsigned_int = unsigned_int && !cell.empty() && ru.ec == std::errc() && ru.ptr == end;
      ints.push_back(i);
      uints.push_back(u);
    }
    if (signed_int) {
      table.push_back({header[c], std::move(ints)});
    } else if (unsigned_int) {
      table.push_back({header[c], std::move(uints)});
    } else if (numeric) {
      table.push_back({header[c], std::move(numbers)});
    } else if (boolean) {
      std::vector<bool> flags;
      for (const std::string& cell : cells) flags.push_back(cell == "true");
      table.push_back({header[c], std::move(flags)});
    } else {
      table.push_back({header[c], std::move(cells)});
    }
  }
  return table;
}

CommandRun run_plan(const std::string& config_path, const std::string& out_dir) {
  CommandRun run;
  run_command(&experiments::cmd_plan, "plan", {config_path, "--out", out_dir, "--no-plot"},
              run.log);
  // Exit code 1 is a solve that was not optimal: plan.json says so in solver.status.
  run.document = read_json(fs::path(out_dir) / "plan.json");
  if (run.document.is_null()) throw std::runtime_error("fmpc plan wrote no plan.json: " + run.log);
  run.table = plan_table(run.document);
  return run;
}

CommandRun run_simulation(const std::string& config_path, const std::string& out_dir) {
  CommandRun run;
  const int rc = run_command(&experiments::cmd_sim, "sim",
                             {config_path, "--out", out_dir, "--no-plot"}, run.log);
  if (rc != 0)
    throw std::runtime_error("fmpc sim failed (exit code " + std::to_string(rc) + "): " + run.log);
  const fs::path dir(out_dir);
  run.document = read_json(dir / "summary.json");
  if (fs::exists(dir / "timeseries.csv")) run.table = parse_csv(read_file(dir / "timeseries.csv"));
  run.timings = read_json(dir / "timings.json");
  return run;
}

CommandRun run_sweep(const std::string& spec_path, const std::string& out_dir, int jobs,
                     const std::optional<std::string>& shard, bool resume) {
  std::vector<std::string> args = {spec_path,    "--out", out_dir, "--jobs", std::to_string(jobs),
                                   "--progress", "lines"};
  if (shard) {
    args.push_back("--shard");
    args.push_back(*shard);
  }
  if (resume) args.push_back("--resume");
  CommandRun run;
  const int rc = run_command(&experiments::cmd_sweep, "sweep", args, run.log);
  if (rc != 0)
    throw std::runtime_error("fmpc sweep failed (exit code " + std::to_string(rc) +
                             "): " + run.log);
  const fs::path dir(out_dir);
  run.document = read_json(dir / "manifest.json");
  if (fs::exists(dir / "results.csv")) run.table = parse_csv(read_file(dir / "results.csv"));
  run.timings = read_json(dir / "timings.json");
  return run;
}

}  // namespace fmpc::python
