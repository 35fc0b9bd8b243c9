/// @file cmd_sim.cpp
/// `fmpc sim CONFIG.yaml --out DIR`: one closed-loop run (docs/closed_loop.md) writing
/// summary.json, timeseries.csv, timings.json, sim_meta.json and a figure (sim.png/.svg by
/// scripts/plot_sim.py).
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/experiments/process.hpp"
#include "fmpc/experiments/yaml_util.hpp"

#include "fmpc/experiments/rigid_sim_run.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

const char* kSimUsage =
    "usage: fmpc sim CONFIG.yaml --out DIR [--no-plot] [--python PATH]\n"
    "Runs one closed-loop walk (controller: icp variants or mpc; simulator: reduced-order, or\n"
    "rigid_body through the whole-body controller, or a rigid-body drop / posture hold)\n"
    "described by CONFIG.yaml (docs/closed_loop.md, docs/rigid_sim.md; examples in\n"
    "data/sims/) and writes into DIR:\n"
    "  summary.json     controller, scenario, fell, fall_time_s, steps (nominal, planned,\n"
    "                   achieved; on the rigid body also lift_off_touchdown_s,\n"
    "                   commanded_touchdown_s, touchdown_s and\n"
    "                   stance_knee_at_touchdown_rad), max_step_adjustment_m, solves,\n"
    "                   failed_solves, max_cmp_outside_support_m\n"
    "  timeseries.csv   t, com, dcm, dcm_ref, vrp, cop, cmp, then runner and controller extras\n"
    "  timings.json     measured wall-clock time of each controller tick\n"
    "  sim_meta.json    robot, plan and settings used by the figure\n"
    "  sim.png/.svg     DCM/VRP/CoP/CMP traces and footprints (scripts/plot_sim.py, run with\n"
    "                   /usr/bin/python3 and python3-matplotlib)\n"
    "With --max-push DEG[,DEG...]: bisection on the force (to 2 N) of a push of --push-duration\n"
    "(0.1 s) starting at the middle of the swing of step --push-step (2), per direction;\n"
    "writes DIR/max_push.json (the config's own pushes are dropped). On a rigid-body walking\n"
    "config the force acts on the base and a run fails as a `fmpc sim` run does. Success need\n"
    "not be monotone in the force (it is not on the full body near its threshold): --verify N\n"
    "then runs N forces below the result, --verify-spacing apart (default 2 N), and when one\n"
    "falls reports monotone: false, the largest force recovered, and as the maximum the largest\n"
    "force below which every run recovered (re-bisected below the lowest failing force).\n"
    "With --export-cbf CBFDIR (controller: mpc only): every MIQCP of the run as CBF files.\n"
    "The reduced-order simulator is a point-mass model, not a full-body robot.\n"
    "Exit code 0 when the run was written (fallen or not), 2 for usage errors or an invalid\n"
    "config, 1 when the figure could not be drawn (the other files are still written).\n";

Args sim_args() {
  Args a;
  a.option("out", true, "output folder (created if missing); required")
      .option("no-plot", false, "write the data files only")
      .option("python", true, "interpreter with matplotlib (default /usr/bin/python3)")
      .option("max-push", true,
              "instead of one run: bisect the largest recoverable push for each direction "
              "(degrees, comma-separated) and write max_push.json")
      .option("push-step", true, "step whose mid-swing starts the push (default 2)")
      .option("push-duration", true, "push duration in seconds (default 0.1)")
      .option("verify", true, "with --max-push: forces checked below the result (default 0)")
      .option("verify-spacing", true, "with --verify: newtons between them (default 2)")
      .option("export-cbf", true, "controller mpc: write every MIQCP as CBF into this folder")
      .option("help", false, "show this help");
  return a;
}

// Draws DIR/sim.{png,svg}; returns "" or the reason it could not.
std::string draw(const std::string& python, const fs::path& dir) {
  return run_plot_script(python, (scripts_dir() / "plot_sim.py").string(), dir, "sim");
}

nlohmann::json meta_json(const ClosedLoopConfig& c, const std::string& file) {
  nlohmann::json m;
  m["config"] = file;
  m["model"] = c.simulator == SimulatorKind::reduced
                   ? "reduced-order point-mass (time-varying DCM), not a full-body model"
                   : "rigid-body (URDF " + c.rigid_body->robot_urdf +
                         ") under the whole-body "
                         "controller";
  m["robot"] = c.robot.name;
  m["mass"] = c.robot.mass;
  m["sole"] = {{"x_min", c.robot.sole_x_min},
               {"x_max", c.robot.sole_x_max},
               {"y_min", c.robot.sole_y_min},
               {"y_max", c.robot.sole_y_max}};
  const auto foot = [](const dynamics::FootPose& p) {
    return nlohmann::json::array({p.position.x(), p.position.y(), p.yaw});
  };
  m["initial_left"] = foot(c.plan.initial_left);
  m["initial_right"] = foot(c.plan.initial_right);
  nlohmann::json pushes = nlohmann::json::array();
  for (const sim::Push& p : c.pushes)
    pushes.push_back(
        {{"force", {p.force.x(), p.force.y()}}, {"start", p.start}, {"duration", p.duration}});
  m["pushes"] = pushes;
  m["control_dt"] = c.control_dt;
  m["sim_dt"] = c.sim.dt;
  m["latency"] = c.latency;
  return m;
}

std::vector<double> parse_list(const std::string& text, const std::string& option) {
  std::vector<double> v;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UsageError("--" + option + ": expected numbers separated by commas, got " + text);
    }
  }
  if (v.empty()) throw UsageError("--" + option + ": expected at least one number");
  return v;
}

int max_push(const Args& args, const std::string& file, const fs::path& dir, std::ostream& out,
             std::ostream& err) {
  const std::vector<double> directions = parse_list(args.get("max-push", ""), "max-push");
  PushSearch search;
  search.step_index = static_cast<std::size_t>(args.get_int("push-step", 2));
  search.duration = args.get_double("push-duration", 0.1);
  search.verify_count = args.get_int("verify", 0);
  if (search.verify_count < 0)
    throw UsageError("--verify: expected a count >= 0, got " + args.get("verify", ""));
  search.verify_spacing = args.get_double("verify-spacing", search.tolerance);
  if (!(search.verify_spacing > 0.0) || !std::isfinite(search.verify_spacing))
    throw UsageError("--verify-spacing: expected a positive force, got " +
                     args.get("verify-spacing", ""));
  nlohmann::json j;
  try {
    ClosedLoopConfig config = load_closed_loop_config(file);
    if (config.standalone_rigid_body())
      throw std::invalid_argument(
          "--max-push: expected a walking controller (icp or mpc) with a plan, got " +
          config.controller_type());
    config.pushes.clear();
    if (config.rigid_body) config.rigid_body->pushes.clear();
    const std::unique_ptr<dynamics::WalkingController> probe = make_controller(config);
    j["controller"] = probe->name();
    j["scenario"] = config.scenario;
    j["model"] =
        config.rigid_body
            ? "rigid-body (URDF " + config.rigid_body->robot_urdf +
                  ") under the whole-body controller; the push acts on the base"
            : std::string("reduced-order point-mass (time-varying DCM), not a full-body model");
    j["push"] = {{"step", search.step_index},
                 {"duration_s", search.duration},
                 {"starts", "middle of the swing of that step"},
                 {"tolerance_n", search.tolerance}};
    if (search.verify_count > 0)
      j["push"]["verify"] = {{"count", search.verify_count}, {"spacing_n", search.verify_spacing}};
    j["body_weight_n"] = config.robot.mass * dynamics::kGravity;
    nlohmann::json rows = nlohmann::json::array();
    for (double deg : directions) {
      search.direction = deg * 3.14159265358979323846 / 180.0;
      const PushSearchResult r = max_recoverable_push(config, search);
      nlohmann::json row = {
          {"direction_deg", deg},
          {"max_force_n", r.max_force_n},
          {"min_failing_force_n", r.min_failing_force_n},
          {"body_weights", r.max_force_n / (config.robot.mass * dynamics::kGravity)},
          {"push_start_s", r.push_start_s},
          {"runs", r.runs},
          {"recovered_at_max", r.recovered_at_max},
          {"fell_unpushed", r.fell_unpushed}};
      if (search.verify_count > 0) {
        row["monotone"] = r.monotone;
        row["largest_recovered_force_n"] = r.largest_recovered_force_n;
        row["verify_runs"] = r.verify_runs;
        row["verified_from_n"] = r.verified_from_n;
      }
      rows.push_back(row);
      out << "direction " << deg << " deg: max recoverable push " << r.max_force_n << " N ("
          << r.runs << " runs)";
      if (search.verify_count > 0 && !r.monotone)
        out << "; not monotone: fell at " << r.min_failing_force_n << " N, recovered at "
            << r.largest_recovered_force_n << " N";
      out << "\n";
    }
    j["results"] = rows;
  } catch (const ConfigError& e) {
    err << "fmpc sim: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    err << "fmpc sim: " << file << ": " << e.what() << "\n";
    return 2;
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::ofstream f(dir / "max_push.json");
  if (!f) {
    err << "fmpc sim: cannot write " << (dir / "max_push.json").string() << "\n";
    return 2;
  }
  f << j.dump(2) << "\n";
  return 0;
}

}  // namespace

int cmd_sim(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  Args args = sim_args();
  if (wants_help(argv)) {
    out << kSimUsage << "options:\n" << args.describe();
    return 0;
  }
  args.parse(argv);
  if (args.positional().size() != 1)
    throw UsageError("expected exactly one CONFIG.yaml, got " +
                     std::to_string(args.positional().size()));
  if (!args.has("out")) throw UsageError("--out DIR is required");
  const fs::path dir = args.get("out", "");
  const std::string file = args.positional()[0];

  ClosedLoopConfig config;
  ClosedLoopResult result;
  if (args.has("max-push")) return max_push(args, file, dir, out, err);
  try {
    config = load_closed_loop_config(file);
  } catch (const ConfigError& e) {
    err << "fmpc sim: " << e.what() << "\n";
    return 2;
  }
  // Rigid-body runs without a walking controller (drop, posture hold: docs/rigid_sim.md).
  if (config.standalone_rigid_body()) return run_rigid_sim_command(config, dir.string(), out, err);
  try {
    if (args.has("export-cbf")) {
      // The MPC adapter's own export_cbf option (docs/mpc.md).
      mpc::MpcControllerOptions* mpc = config.mpc();
      if (mpc == nullptr) {
        throw std::invalid_argument("--export-cbf: expected a config with controller: mpc, got " +
                                    config.controller_type());
      }
      mpc->export_cbf_dir = args.get("export-cbf", "");
    }
    result = run_closed_loop(config);
  } catch (const ConfigError& e) {
    err << "fmpc sim: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    err << "fmpc sim: " << file << ": " << e.what() << "\n";
    return 2;
  }
  try {
    write_closed_loop(result, dir.string());
    std::ofstream m(dir / "sim_meta.json");
    if (!m) throw std::runtime_error("cannot write " + (dir / "sim_meta.json").string());
    m << meta_json(config, file).dump(2) << "\n";
  } catch (const std::exception& e) {
    err << "fmpc sim: " << e.what() << "\n";
    return 2;
  }
  const ClosedLoopSummary& s = result.summary;
  if (s.wbc) {
    // The full stack: the whole-body controller's numbers (docs/closed_loop.md).
    const WbcRunSummary& w = *s.wbc;
    std::size_t landed = 0;
    for (const StepRecord& r : s.steps) landed += r.landed ? 1 : 0;
    out << "fmpc sim: " << s.scenario << " with " << s.controller << " -> wbc (rigid_body): "
        << (s.fell ? "FELL at " + std::to_string(*s.fall_time_s) + " s (" + s.fall_reason + ")"
                   : std::string("walked to the end"))
        << ", " << landed << "/" << s.steps.size() << " steps landed, max foothold error "
        << std::fixed << std::setprecision(4) << w.max_foothold_error_m << " m, max stance slip "
        << w.max_stance_slip_m << " m\n"
        << "  real-time factor " << std::setprecision(3) << w.real_time_factor << ", QP median "
        << std::setprecision(1) << 1e6 * w.qp_median_s << " us (p99 " << 1e6 * w.qp_p99_s
        << "), tick median " << 1e6 * w.tick_median_s << " us, " << w.qp_failed << " failed QPs, "
        << w.torque_clamped_ticks << " clamped ticks, mean stance knee " << std::setprecision(3)
        << w.mean_stance_knee_angle_rad << " rad, toe-off " << w.toe_off_fraction
        << " of the transfers, DCM tracking RMS " << std::setprecision(4) << w.dcm_tracking_rms_m
        << " m (max " << w.dcm_tracking_max_m << "), " << s.solves << " controller solves ("
        << s.failed_solves << " failed)\n";
  } else {
    out << "fmpc sim: " << s.scenario << " with " << s.controller << " ("
        << (s.simulator == "reduced" ? "reduced-order model" : s.simulator) << "): "
        << (s.fell ? "FELL at " + std::to_string(*s.fall_time_s) + " s (" + s.fall_reason + ")"
                   : std::string("kept walking"))
        << ", max step adjustment " << std::fixed << std::setprecision(4) << s.max_step_adjustment_m
        << " m, max CMP outside support " << s.max_cmp_outside_support_m << " m, " << s.solves
        << " solves (" << s.failed_solves << " failed)\n";
  }
  if (args.has("no-plot")) return 0;
  const std::string why = draw(args.get("python", "/usr/bin/python3"), dir);
  if (!why.empty()) {
    err << "fmpc sim: figure not drawn: " << why << "\n";
    return 1;
  }
  out << "wrote " << (dir / "sim.png").string() << " and sim.svg\n";
  return 0;
}

}  // namespace fmpc::experiments
