/// @file cmd_compare.cpp
/// `fmpc compare CONFIG.yaml --out DIR`: the footstep MPC and the ICP feedback QPs (any set of
/// `fmpc sim` configs) on the same scenario and pushes, in the reduced-order simulator. Writes
/// compare.csv (one row per controller and push direction), runs/<name>/ (the closed-loop files
/// of each controller's own run) and report.md with the table.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/process.hpp"
#include "fmpc/experiments/yaml_util.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

const char* kCompareUsage =
    "usage: fmpc compare CONFIG.yaml --out DIR\n"
    "Runs every controller of CONFIG.yaml (each an `fmpc sim` config, e.g. the MPC and the ICP\n"
    "feedback QPs on the same robot and plan) in the reduced-order simulator: once with the\n"
    "config's own pushes (step adjustment, CMP outside the support polygon, solves, falls,\n"
    "measured solve time per tick), and, for each push direction, the largest recoverable\n"
    "push found by bisection on the force. CONFIG.yaml:\n"
    "  controllers:              list of {name: NAME, config: PATH} (paths relative to CONFIG)\n"
    "  push_directions_deg:      list of directions (0 forward, 90 left)\n"
    "  push_step: 2              step whose mid-swing starts the push\n"
    "  push_duration_s: 0.1\n"
    "  max_force_n: 1500         upper end of the bisection bracket\n"
    "  tolerance_n: 2            bracket width at the end\n"
    "Writes DIR/compare.csv, DIR/report.md, DIR/max_push.png/.svg (polar plot, by\n"
    "scripts/plot_push_polar.py with /usr/bin/python3 and python3-matplotlib) and\n"
    "DIR/runs/NAME/{summary.json,timeseries.csv,timings.json}. The simulator is a point-mass\n"
    "model, not a full-body robot. Exit code 0 when everything was written, 1 when only the\n"
    "figure could not be drawn, 2 for usage errors or an invalid config.\n";

struct Entry {
  std::string name;
  std::string config;
};

struct CompareSpec {
  std::vector<Entry> controllers;
  std::vector<double> directions_deg;
  std::size_t push_step = 2;
  double push_duration = 0.1;
  double max_force = 1500.0;
  double tolerance = 2.0;
};

CompareSpec read_spec(const std::string& path) {
  const YAML::Node doc = load_yaml_file(path);
  YamlMap root(doc, path, "");
  CompareSpec s;
  const fs::path dir = fs::path(path).parent_path();
  const YAML::Node ctrl = root.sequence("controllers");
  for (std::size_t i = 0; i < ctrl.size(); ++i) {
    YamlMap m(ctrl[i], path, root.path("controllers", i));
    Entry e;
    e.name = m.string("name");
    const std::string cfg = m.string("config");
    e.config = fs::path(cfg).is_absolute() ? cfg : (dir / cfg).string();
    m.finish();
    for (const Entry& o : s.controllers)
      if (o.name == e.name)
        m.fail(ctrl[i], m.path("name"), "expected a unique name, got " + e.name);
    s.controllers.push_back(e);
  }
  if (s.controllers.empty())
    root.fail(ctrl, "controllers", "expected at least one controller, got none");
  const YAML::Node dirs = root.sequence("push_directions_deg");
  for (std::size_t i = 0; i < dirs.size(); ++i)
    s.directions_deg.push_back(yaml_number(dirs[i], path, root.path("push_directions_deg", i)));
  const double step = root.number_or("push_step", 2.0);
  if (step < 0 || step != std::floor(step))
    root.fail(doc["push_step"], "push_step", "expected a step index >= 0");
  s.push_step = static_cast<std::size_t>(step);
  if (root.has("push_duration_s")) s.push_duration = root.positive("push_duration_s");
  if (root.has("max_force_n")) s.max_force = root.positive("max_force_n");
  if (root.has("tolerance_n")) s.tolerance = root.positive("tolerance_n");
  root.finish();
  return s;
}

/// Quantile q of the measured tick times (nearest rank; 0 when empty).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
}

}  // namespace

int cmd_compare(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  Args args;
  args.option("out", true, "output folder (created if missing); required")
      .option("help", false, "show this help");
  if (wants_help(argv)) {
    out << kCompareUsage << args.describe();
    return 0;
  }
  args.parse(argv);
  if (args.positional().size() != 1) throw UsageError("expected one CONFIG.yaml");
  if (!args.has("out")) throw UsageError("--out DIR is required");
  const fs::path out_dir = args.get("out", "");
  CompareSpec spec;
  std::vector<ClosedLoopConfig> configs;
  try {
    spec = read_spec(args.positional()[0]);
    for (const Entry& e : spec.controllers) configs.push_back(load_closed_loop_config(e.config));
  } catch (const std::invalid_argument& e) {
    err << "fmpc compare: " << e.what() << "\n";
    return 2;
  }
  fs::create_directories(out_dir / "runs");

  std::ostringstream csv, table, pushes;
  csv << "controller,scenario,fell,max_step_adjustment_m,max_cmp_outside_support_m,solves,"
         "failed_solves,tick_median_s,tick_max_s,direction_deg,max_push_n,push_runs\n";
  table
      << "| controller | scenario | fell | max step adjustment [m] | max CMP outside support "
         "[m] | solves (failed) | tick median / p99 / max [ms] |\n|---|---|---|---|---|---|---|\n";
  pushes << "| controller |";
  for (double d : spec.directions_deg) pushes << " " << d << "° |";
  pushes << "\n|---|";
  for (std::size_t i = 0; i < spec.directions_deg.size(); ++i) pushes << "---|";
  pushes << "\n";
  for (std::size_t c = 0; c < configs.size(); ++c) {
    const Entry& e = spec.controllers[c];
    const ClosedLoopResult run = run_closed_loop(configs[c]);
    write_closed_loop(run, (out_dir / "runs" / e.name).string());
    const ClosedLoopSummary& s = run.summary;
    const double tick = quantile(run.timings.tick_seconds, 0.5);
    const double tick99 = quantile(run.timings.tick_seconds, 0.99);
    const double tick_max = quantile(run.timings.tick_seconds, 1.0);
    out << e.name << ": " << (s.fell ? "fell" : "kept walking") << ", max step adjustment "
        << s.max_step_adjustment_m << " m, median tick " << tick * 1e3 << " ms\n";
    table << "| " << e.name << " | " << s.scenario << " | " << (s.fell ? "yes" : "no") << " | "
          << std::setprecision(4) << s.max_step_adjustment_m << " | " << s.max_cmp_outside_support_m
          << " | " << s.solves << " (" << s.failed_solves << ") | " << tick * 1e3 << " / "
          << tick99 * 1e3 << " / " << tick_max * 1e3 << " |\n";
    pushes << "| " << e.name << " |";
    for (double deg : spec.directions_deg) {
      PushSearch search;
      search.direction = deg * M_PI / 180.0;
      search.step_index = spec.push_step;
      search.duration = spec.push_duration;
      search.max_force = spec.max_force;
      search.tolerance = spec.tolerance;
      const PushSearchResult r = max_recoverable_push(configs[c], search);
      csv << e.name << "," << s.scenario << "," << (s.fell ? 1 : 0) << ","
          << exact_number(s.max_step_adjustment_m) << ","
          << exact_number(s.max_cmp_outside_support_m) << "," << s.solves << "," << s.failed_solves
          << "," << exact_number(tick) << "," << exact_number(tick_max) << "," << exact_number(deg)
          << "," << exact_number(r.max_force_n) << "," << r.runs << "\n";
      pushes << " " << std::setprecision(4) << r.max_force_n << (r.recovered_at_max ? "+" : "")
             << " |";
      out << "  push " << deg << " deg: " << r.max_force_n << " N (" << r.runs << " runs)\n";
    }
    pushes << "\n";
  }
  {
    std::ofstream f(out_dir / "compare.csv");
    f << csv.str();
  }
  std::ofstream md(out_dir / "report.md");
  md << "# Controller comparison (reduced-order simulator)\n\n"
     << "Made by `fmpc compare " << args.positional()[0] << " --out " << out_dir.string()
     << "`. The simulator is a point-mass model with the time-varying DCM dynamics, not a\n"
     << "full-body robot: compare these numbers with the dissertation's only as trends.\n\n"
     << "## Each controller's own run (the config's pushes)\n\n"
     << table.str() << "\n## Largest recoverable push [N]\n\n"
     << "A push of " << spec.push_duration << " s at the middle of the swing of step "
     << spec.push_step << ", bisection to " << spec.tolerance << " N up to " << spec.max_force
     << " N (\"+\": recovered even there).\n\n"
     << pushes.str() << "\n![maximum recoverable push](max_push.png)\n\n"
     << "Rows: compare.csv; runs: runs/NAME/. The tick times are measured wall-clock times of\n"
     << "the controller (the MPC solves every 0.05 s of simulated time, between solves it only\n"
     << "tracks); everything else is deterministic.\n";
  if (!md) {
    err << "fmpc compare: cannot write " << (out_dir / "report.md").string() << "\n";
    return 2;
  }
  md.close();
  const int rc =
      run_process({"/usr/bin/python3", (scripts_dir() / "plot_push_polar.py").string(),
                   (out_dir / "compare.csv").string(), (out_dir / "max_push").string(), "--angle",
                   "direction_deg", "--radius", "max_push_n", "--series", "controller", "--panels",
                   "", "--title", "largest recoverable push [N]"},
                  (out_dir / "plot.log").string());
  out << "report: " << (out_dir / "report.md").string() << "\n";
  if (rc != 0) {
    err << "fmpc compare: the figure could not be drawn (see " << (out_dir / "plot.log").string()
        << ")\n";
    return 1;
  }
  out << "figure: " << (out_dir / "max_push.png").string() << "\n";
  return 0;
}

}  // namespace fmpc::experiments
