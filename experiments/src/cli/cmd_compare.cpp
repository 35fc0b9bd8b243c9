/// @file cmd_compare.cpp
/// `fmpc compare CONFIG.yaml --out DIR`: the footstep MPC and the ICP feedback QPs (any set of
/// `fmpc sim` configs) on the same scenario and pushes, in the reduced-order simulator. Writes
/// compare.csv (one row per controller and push direction), runs/<name>/ (the closed-loop files
/// of each controller's own run), report.md and report.json: each controller's limits (CMP
/// margin, step adjustment region, swing speed-up, latency, ω mode) and each largest push as a
/// fraction of the capturability bound for those limits (dynamics::max_capturable_push, the LP
/// of docs/capturability_push_bound.md, the same problem the push sweeps' capture_bound_push_n
/// column solves).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>

#include "fmpc/dynamics/capturability_push_bound.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/experiments/process.hpp"
#include "fmpc/experiments/sweep_cases.hpp"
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
    "Writes DIR/compare.csv, DIR/report.md and DIR/report.json (each controller's limits: CMP\n"
    "margin, step adjustment and its region, swing speed-up, latency, omega mode; each largest\n"
    "push as a fraction of the capturability bound for those limits, the LP of\n"
    "docs/capturability_push_bound.md), DIR/max_push.png/.svg (polar plot, by\n"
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

// The limits a controller ran with, as the report lists them; the CMP margin is the one the
// capturability bound allows (capture_cmp_margin), so the report and the bound agree.
struct Limits {
  double cmp_margin_m = 0.0;
  std::string step_adjustment;  ///< how the steps move (or "none": fixed at the plan)
  bool steps_free = true;       ///< the bound lets the footholds move in the step region
  std::string step_region;      ///< where a step may land, from the stance ankle
  std::string speed_up;         ///< swing speed-up mode ("none": the plan's timing)
  std::optional<double> min_swing_time_s;
  double latency_s = 0.0;  ///< command latency of the runner plus the MPC's solve latency
  std::string omega_mode;
};

std::string interval(double lo, double hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}

Limits limits_of(const ClosedLoopConfig& c) {
  const dynamics::RobotDescription& r = c.robot;
  Limits l;
  l.cmp_margin_m = capture_cmp_margin(c);
  l.latency_s = c.latency;
  const std::string box = "reach box x " + interval(r.reach_x_min, r.reach_x_max) + " m, y " +
                          interval(r.reach_y_min, r.reach_y_max) + " m from the stance ankle";
  if (const wbc::IcpControllerOptions* icp = c.icp()) {
    l.step_adjustment = wbc::to_string(icp->step_adjustment);
    l.steps_free = icp->step_adjustment != wbc::StepAdjustmentMode::none;
    l.step_region = l.steps_free ? box : "none (steps fixed at the plan)";
    l.speed_up = wbc::to_string(icp->speed_up);
    if (icp->speed_up != wbc::SpeedUpMode::none) l.min_swing_time_s = icp->min_swing_time;
    l.omega_mode = "constant (LIPM)";
  } else if (const mpc::MpcControllerOptions* m = c.mpc()) {
    std::ostringstream a;
    a << "mpc (window m = " << m->settings.weights.steps << ", R_f = " << m->settings.weights.r_f
      << ")";
    l.step_adjustment = a.str();
    l.step_region = "two-circle lens (2.26-2.31) inside the " + box +
                    (m->terrain_regions ? ", on the terrain region under each step" : "");
    l.speed_up = "none";
    l.latency_s += m->settings.solve_latency;
    l.omega_mode = mpc::to_string(m->omega_mode);
  }
  return l;
}

nlohmann::json limits_json(const Limits& l) {
  return {{"cmp_margin_m", json_number(l.cmp_margin_m)},
          {"step_adjustment", l.step_adjustment},
          {"step_region", l.step_region},
          {"swing_speed_up", l.speed_up},
          {"min_swing_time_s",
           l.min_swing_time_s ? json_number(*l.min_swing_time_s) : nlohmann::json()},
          {"latency_s", json_number(l.latency_s)},
          {"omega_mode", l.omega_mode}};
}

// The DCM [m, world frame] at time t of the config's run without pushes: the state the
// controller is in when a push at t starts (the MPC's own reference differs from the ICP
// planner's, so the bound starts from the measured DCM for every controller).
Eigen::Vector2d unpushed_dcm_at(ClosedLoopConfig c, double t) {
  c.pushes.clear();
  RunOptions o;
  o.measure_timings = false;
  const TimeSeries ts = run_closed_loop(c, o).timeseries;
  const auto col = [&](const std::string& name) {
    const auto it = std::find(ts.columns.begin(), ts.columns.end(), name);
    if (it == ts.columns.end()) throw std::logic_error("timeseries has no column " + name);
    return static_cast<std::size_t>(it - ts.columns.begin());
  };
  const std::size_t ct = col("t"), cx = col("dcm_x"), cy = col("dcm_y"), n = ts.columns.size();
  std::size_t best = 0;
  for (std::size_t r = 0; r < ts.rows(); ++r)
    if (std::abs(ts.values[r * n + ct] - t) < std::abs(ts.values[best * n + ct] - t)) best = r;
  return {ts.values[best * n + cx], ts.values[best * n + cy]};
}

// The capturability bound [N] of a push in `direction` [rad] at the search's start and duration
// under the config's limits, from the DCM `dcm` at the push start; NaN when the LP has no such
// problem (no single push during a swing, feet of different yaws) or nothing is capturable.
double capture_bound(ClosedLoopConfig c, const PushSearch& search, const Eigen::Vector2d& dcm) {
  const double start = push_start_time(c.plan, search.step_index, "mid_swing");
  c.pushes = {sim::Push::from_polar(1.0, search.direction, start, search.duration)};
  const std::optional<dynamics::PushBoundProblem> p =
      capture_bound_problem(c, search.direction, nullptr, dcm);
  if (!p) return std::nan("");
  const dynamics::PushBound b =
      dynamics::max_capturable_push(*p, static_cast<int>(p->steps.size()));
  return b.capturable ? b.force : std::nan("");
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
         "failed_solves,tick_median_s,tick_max_s,direction_deg,max_push_n,push_runs,"
         "capture_bound_push_n,max_push_fraction\n";
  std::ostringstream limits_table, fractions;
  limits_table << "| controller | CMP margin [m] | step adjustment | step region | swing speed-up "
                  "| latency [s] | ω |\n|---|---|---|---|---|---|---|\n";
  fractions << "| controller |";
  for (double d : spec.directions_deg) fractions << " " << d << "° |";
  fractions << "\n|---|";
  for (std::size_t i = 0; i < spec.directions_deg.size(); ++i) fractions << "---|";
  fractions << "\n";
  nlohmann::json report;
  report["config"] = args.positional()[0];
  report["push"] = {{"step", spec.push_step},
                    {"at", "mid_swing"},
                    {"duration_s", json_number(spec.push_duration)},
                    {"max_force_n", json_number(spec.max_force)},
                    {"tolerance_n", json_number(spec.tolerance)}};
  report["controllers"] = nlohmann::json::array();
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
    const Limits lim = limits_of(configs[c]);
    limits_table << "| " << e.name << " | " << lim.cmp_margin_m << " | " << lim.step_adjustment
                 << " | " << lim.step_region << " | " << lim.speed_up;
    if (lim.min_swing_time_s) limits_table << " (swing >= " << *lim.min_swing_time_s << " s)";
    limits_table << " | " << lim.latency_s << " | " << lim.omega_mode << " |\n";
    nlohmann::json entry;
    entry["name"] = e.name;
    entry["config"] = e.config;
    entry["controller"] = s.controller;
    entry["limits"] = limits_json(lim);
    // The LP lets only the pushed swing end early; a speed-up also shortens later swings.
    const bool upper_bound = lim.speed_up == "none";
    entry["bound_is_upper_bound"] = upper_bound;
    entry["run"] = {{"scenario", s.scenario},
                    {"fell", s.fell},
                    {"max_step_adjustment_m", json_number(s.max_step_adjustment_m)},
                    {"max_cmp_outside_support_m", json_number(s.max_cmp_outside_support_m)},
                    {"solves", s.solves},
                    {"failed_solves", s.failed_solves}};
    entry["max_push"] = nlohmann::json::array();
    const Eigen::Vector2d dcm_at_push =
        unpushed_dcm_at(configs[c], push_start_time(configs[c].plan, spec.push_step, "mid_swing"));
    entry["dcm_at_push_m"] = {json_number(dcm_at_push.x()), json_number(dcm_at_push.y())};
    pushes << "| " << e.name << " |";
    fractions << "| " << e.name << (upper_bound ? "" : " †") << " |";
    for (double deg : spec.directions_deg) {
      PushSearch search;
      search.direction = deg * M_PI / 180.0;
      search.step_index = spec.push_step;
      search.duration = spec.push_duration;
      search.max_force = spec.max_force;
      search.tolerance = spec.tolerance;
      const PushSearchResult r = max_recoverable_push(configs[c], search);
      const double bound = capture_bound(configs[c], search, dcm_at_push);
      const bool has_fraction = std::isfinite(bound) && bound > 0.0;
      const double fraction = has_fraction ? r.max_force_n / bound : std::nan("");
      csv << e.name << "," << s.scenario << "," << (s.fell ? 1 : 0) << ","
          << exact_number(s.max_step_adjustment_m) << ","
          << exact_number(s.max_cmp_outside_support_m) << "," << s.solves << "," << s.failed_solves
          << "," << exact_number(tick) << "," << exact_number(tick_max) << "," << exact_number(deg)
          << "," << exact_number(r.max_force_n) << "," << r.runs << ","
          << (std::isfinite(bound) ? exact_number(bound) : "") << ","
          << (has_fraction ? exact_number(fraction) : "") << "\n";
      fractions << " ";
      if (has_fraction)
        fractions << std::setprecision(3) << fraction << " (" << std::setprecision(4) << bound
                  << " N)";
      else
        fractions << "n/a";
      fractions << " |";
      entry["max_push"].push_back(
          {{"direction_deg", json_number(deg)},
           {"max_push_n", json_number(r.max_force_n)},
           {"recovered_at_max", r.recovered_at_max},
           {"runs", r.runs},
           {"capture_bound_push_n", std::isfinite(bound) ? json_number(bound) : nlohmann::json()},
           {"fraction_of_bound", has_fraction ? json_number(fraction) : nlohmann::json()}});
      pushes << " " << std::setprecision(4) << r.max_force_n << (r.recovered_at_max ? "+" : "")
             << " |";
      out << "  push " << deg << " deg: " << r.max_force_n << " N (" << r.runs << " runs)";
      if (has_fraction) out << ", " << fraction << " of the capturability bound " << bound << " N";
      out << "\n";
    }
    pushes << "\n";
    fractions << "\n";
    report["controllers"].push_back(entry);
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
     << "## Limits of each controller\n\n"
     << "CMP margin: how far the CMP may leave the support polygon (angular momentum; 0: the CMP\n"
     << "stays on the CoP), the smaller of the controller's and the simulator's bound. Latency:\n"
     << "the runner's command latency plus the MPC's simulated solve latency.\n\n"
     << limits_table.str() << "\n## Each controller's own run (the config's pushes)\n\n"
     << table.str() << "\n## Largest recoverable push [N]\n\n"
     << "A push of " << spec.push_duration << " s at the middle of the swing of step "
     << spec.push_step << ", bisection to " << spec.tolerance << " N up to " << spec.max_force
     << " N (\"+\": recovered even there).\n\n"
     << pushes.str() << "\n![maximum recoverable push](max_push.png)\n\n"
     << "## Largest recoverable push as a fraction of the capturability bound\n\n"
     << "The bound (in parentheses) is the largest push of the same start, duration and\n"
     << "direction after which the LIPM can still be captured with the plan's remaining steps\n"
     << "under the controller's limits above: CoP/CMP in the soles grown by the CMP margin,\n"
     << "footholds in the reach box (fixed at the plan without step adjustment), the pushed\n"
     << "swing ending between the speed-up's shortest swing and the nominal one (the LP of\n"
     << "docs/capturability_push_bound.md, the sweeps' capture_bound_push_n), starting from the\n"
     << "DCM of the controller's own unpushed run at the push start (so two controllers with the\n"
     << "same limits can have different bounds: the MPC's DCM is not the ICP planner's). It\n"
     << "assumes perfect knowledge and no latency, and the reach box contains the MPC's lens, so\n"
     << "it is an upper bound for every controller without a swing speed-up: a fraction near 1\n"
     << "means the controller uses nearly all that its limits allow. †: a controller with a\n"
     << "swing speed-up, which also shortens the swings after the pushed one; the bound keeps\n"
     << "those at the plan's timing, so for it the bound is not an upper bound (a fraction\n"
     << "above 1 is possible; report.json: bound_is_upper_bound).\n\n"
     << fractions.str() << "\n"
     << "Rows: compare.csv; runs: runs/NAME/. The tick times are measured wall-clock times of\n"
     << "the controller (the MPC solves every 0.05 s of simulated time, between solves it only\n"
     << "tracks); everything else is deterministic.\n";
  if (!md) {
    err << "fmpc compare: cannot write " << (out_dir / "report.md").string() << "\n";
    return 2;
  }
  md.close();
  {
    std::ofstream j(out_dir / "report.json");
    j << report.dump(2) << "\n";
    if (!j) {
      err << "fmpc compare: cannot write " << (out_dir / "report.json").string() << "\n";
      return 2;
    }
  }
  const int rc =
      run_process({"/usr/bin/python3", (scripts_dir() / "plot_push_polar.py").string(),
                   (out_dir / "compare.csv").string(), (out_dir / "max_push").string(), "--angle",
                   "direction_deg", "--radius", "max_push_n", "--series", "controller", "--panels",
                   "", "--title", "largest recoverable push [N]"},
                  (out_dir / "plot.log").string());
  out << "report: " << (out_dir / "report.md").string() << ", "
      << (out_dir / "report.json").string() << "\n";
  if (rc != 0) {
    err << "fmpc compare: the figure could not be drawn (see " << (out_dir / "plot.log").string()
        << ")\n";
    return 1;
  }
  out << "figure: " << (out_dir / "max_push.png").string() << "\n";
  return 0;
}

}  // namespace fmpc::experiments
