/// @file cmd_timing.cpp
/// `fmpc timing PLAN.yaml [PLAN.yaml ...] --max-knee-bend RAD[,RAD...] --out DIR`: step timings
/// adjusted for a maximum knee bend at touchdown (dissertation chapter 4, wbc/step_timing.hpp),
/// by the QP loop and, side by side, by NLopt on the same nonlinear problem; CSV, JSON and a
/// figure like Figure 4.7 (scripts/plot_timing.py).
#include <unistd.h>

#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <ostream>
#include <sstream>

#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/experiments/mpc_timing_reference.hpp"
#include "fmpc/experiments/plan_io.hpp"
#include "fmpc/experiments/process.hpp"
#include "fmpc/wbc/step_timing.hpp"

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;
namespace fs = std::filesystem;
using json = nlohmann::json;

Args timing_args() {
  Args a;
  a.option("max-knee-bend", true, "comma list of maximum knee bends [rad] (required)")
      .option("out", true, "output folder (created if missing); required")
      .option("min-knee-bend", true, "least knee bend of the straighter leg [rad] (default 0)")
      .option("robot", true, "atlas (default) or a robot YAML file with a leg block")
      .option("step", true, "touchdown to adjust: a step index (default 0) or 'all'")
      .option("solver", true, "QP of the loop: active-set (default) or ipm")
      .option("reference", true,
              "CoM reference whose touchdown CoM is shaped: icp (default, the heel/toe ICP "
              "planner of chapter 4) or mpc (the chapter 2 MPC's VRP reference, its "
              "reverse-time DCM and CoM)")
      .option("fixed-gradient", false,
              "keep the gradient of the original timing (the dissertation's loop) instead of "
              "re-evaluating it at every iterate")
      .option("write-plans", false,
              "also write each plan with the loop's adjusted timing to DIR/plans/"
              "STEM_knee<RAD>.yaml (for fmpc sim)")
      .option("geometry", false,
              "also write sections.csv and regions.csv: the hip section through both ankles and "
              "the x-y CoM region of every touchdown, with its CoM before and after (Figures "
              "4.3, 4.4)")
      .option("loop", true,
              "comma list of fmpc sim configs to run in the reduced-order loop: loop.csv (knee "
              "bend of the closed-loop CoM in every double support) and loop_touchdowns.csv "
              "(Figure 4.5)")
      .option("no-plot", false, "write the CSV and JSON files only")
      .option("python", true, "interpreter with matplotlib (default /usr/bin/python3)")
      .option("help", false, "show this help");
  return a;
}

const char* kTimingUsage =
    "usage: fmpc timing PLAN.yaml [PLAN.yaml ...] --max-knee-bend RAD[,RAD...] --out DIR\n"
    "Adjusts the durations (4.14) of a step's transfer, its swing and the following transfer\n"
    "so that the touchdown CoM of the ICP plan needs at most the given knee bend (dissertation\n"
    "chapter 4: feasibility band 4.8-4.12, QP on the timing gradients 4.16-4.23 with the\n"
    "feedback loop 4.24), and solves the same nonlinear problem with NLopt (SLSQP) for\n"
    "comparison. With --reference mpc the touchdown CoM is the chapter 2 MPC's reference CoM\n"
    "(minimum-jerk CoP blends, reverse-time DCM) instead of the heel/toe ICP planner's.\n"
    "With --step all the touchdowns are adjusted in order, each from the previous\n"
    "result with its own transfer frozen. Writes into DIR:\n"
    "  timing.csv        one row per plan, bound and touchdown: statuses, required and achieved\n"
    "                    CoM adjustment, knee bend before and after, the six durations (loop)\n"
    "                    and the NLopt ones\n"
    "  timing.json       the same with settings, feedback-loop history and solve times\n"
    "  timing.png/.svg   durations against the knee bound, one panel per plan (Figure 4.7),\n"
    "                    drawn by scripts/plot_timing.py with /usr/bin/python3\n"
    "  sections.csv, regions.csv  with --geometry: each touchdown's region (4.8-4.10)\n"
    "  loop.csv, loop_touchdowns.csv, loop.json  with --loop: the closed-loop knee bend\n"
    "  plans/*.yaml      with --write-plans: each plan and bound with the adjusted timing\n"
    "                    (durations and heel/toe splits per step), knee bends in its header\n"
    "Exit code 0 when everything was written, 2 for usage errors or an invalid plan or robot,\n"
    "1 when the figure could not be drawn (the CSV and JSON files are still written).\n";

std::ofstream open_out(const fs::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  return out;
}

std::vector<double> parse_bends(const std::string& list, double min_bend) {
  std::vector<double> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double v = 0.0;
    const auto r = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size() ||
        !std::isfinite(v) || !(v > min_bend) || !(v < std::numbers::pi)) {
      throw UsageError("--max-knee-bend: expected radians in (min-knee-bend, pi), got '" + item +
                       "'");
    }
    out.push_back(v);
  }
  if (out.empty()) throw UsageError("--max-knee-bend: expected at least one value");
  return out;
}

std::string draw(const std::string& python, const fs::path& dir) {
  return run_plot_script(python, (scripts_dir() / "plot_timing.py").string(), dir, "timing");
}

// The six durations around a touchdown: this step's transfer and swing, the next transfer.
std::array<double, 6> durations(const Eigen::VectorXd& T, std::size_t step) {
  std::array<double, 6> d{};
  for (int k = 0; k < 6; ++k) d[static_cast<std::size_t>(k)] = T[4 * static_cast<int>(step) + k];
  return d;
}

json result_json(const wbc::TimingResult& r, double seconds) {
  json j;
  j["status"] = wbc::to_string(r.status);
  j["iterations"] = r.iterations;
  j["evaluations"] = r.evaluations;
  j["required_m"] = r.required;
  j["achieved_m"] = r.achieved;
  j["initial_knee_bend"] = json_number(r.initial_knee_bend);
  j["knee_bend"] = json_number(r.knee_bend);
  j["objective"] = r.objective;
  j["com"] = {r.com.x(), r.com.y()};
  j["durations"] = durations(r.timing, r.step);
  j["solve_time_s"] = seconds;
  if (!r.message.empty()) j["message"] = r.message;
  json hist = json::array();
  for (const auto& h : r.history)
    hist.push_back({{"target", h.target}, {"achieved", h.achieved}, {"error", h.error}});
  j["history"] = hist;
  return j;
}

// A plan with the loop's adjusted timing, and the knee bend each touchdown needs before and after
// (recomputed on the final timing: a later touchdown's change moves an earlier one slightly).
struct WrittenPlan {
  std::string source;
  double bound = 0.0;
  fd::FootstepPlan plan;
  std::vector<double> nominal_bends, adjusted_bends;
  std::string file;
};

std::vector<double> touchdown_bends(const wbc::TouchdownReference& reference,
                                    const fd::FootstepPlan& plan, const wbc::LegGeometry& leg,
                                    const wbc::KneeBounds& knee) {
  std::vector<double> out;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const wbc::FeasibilityRegion r = wbc::touchdown_region(leg, knee, plan, i);
    out.push_back(r.required_knee_bend(leg, reference.touchdown_com(i)));
  }
  return out;
}

// The touchdown reference of one plan: the heel/toe ICP planner or the MPC's reference CoM
// (the ICP reference points at `planner`, so a Reference is never copied or moved).
struct Reference {
  std::optional<fd::IcpPlanner> planner;
  std::unique_ptr<wbc::TouchdownReference> ref;
  Reference(bool mpc, const fd::FootstepPlan& plan, const fd::RobotDescription& robot,
            const fd::IcpPlannerSettings& settings) {
    if (mpc) {
      ref = std::make_unique<MpcTimingReference>(plan, robot);
    } else {
      planner.emplace(plan, settings);
      ref = std::make_unique<wbc::IcpPlannerReference>(*planner);
    }
  }
  Reference(const Reference&) = delete;
  Reference& operator=(const Reference&) = delete;
};

std::string bend_list(const std::vector<double>& v) {
  std::ostringstream os;
  for (std::size_t i = 0; i < v.size(); ++i) {
    os << (i ? ", " : "");
    os.setf(std::ios::fixed);
    os.precision(3);
    os << v[i];
  }
  return os.str();
}

// --geometry: the vertical section through both ankles (v = 0) and the x-y region of one
// touchdown, with the touchdown CoM before (nominal) and after (adjusted).
void write_section(std::ostream& csv, const std::string& key, const wbc::FeasibilityRegion& r,
                   double v) {
  // CoM-space hip heights on the line at `v` across the axis (the adjusted CoM's line): the
  // lowest and highest common height of both legs within [l_min, l_max] (hips above the
  // ankles); the spheres cut that vertical plane in circles of radius √(l² − v²).
  const double D = r.distance;
  const double L2 = r.max_length * r.max_length - v * v;
  const double l2 = std::max(0.0, r.min_length * r.min_length - v * v);
  if (!(L2 > 0.0)) return;
  const double L = std::sqrt(L2);
  for (double u = -0.5 * D - L; u <= 0.5 * D + L + 1e-12; u += 2e-3) {
    const double dt = std::abs(u + 0.5 * D), dl = std::abs(u - 0.5 * D);
    if (dt > L || dl > L) continue;
    const double hi =
        std::min(r.trail_height + std::sqrt(L2 - dt * dt), r.lead_height + std::sqrt(L2 - dl * dl));
    const double lo = std::max({r.trail_height + std::sqrt(std::max(0.0, l2 - dt * dt)),
                                r.lead_height + std::sqrt(std::max(0.0, l2 - dl * dl)),
                                std::max(r.trail_height, r.lead_height)});
    if (!(hi >= lo)) continue;
    csv << key << ',' << shortest_number(v) << ',' << shortest_number(u) << ','
        << shortest_number(lo) << ',' << shortest_number(hi) << '\n';
  }
}

void write_region(std::ostream& csv, const std::string& key, const wbc::FeasibilityRegion& r) {
  const Eigen::Vector2d m = r.midpoint();
  for (double v = -r.max_length; v <= r.max_length + 1e-12; v += 2e-3) {
    for (const wbc::AxisInterval& i : r.intervals(v)) {
      const Eigen::Vector2d a = m + i.lower * r.axis + v * r.normal;
      const Eigen::Vector2d b = m + i.upper * r.axis + v * r.normal;
      csv << key << ',' << shortest_number(v) << ',' << shortest_number(i.lower) << ','
          << shortest_number(i.upper) << ',' << shortest_number(a.x()) << ','
          << shortest_number(a.y()) << ',' << shortest_number(b.x()) << ','
          << shortest_number(b.y()) << '\n';
    }
  }
}

// --loop: one closed-loop run; the knee bend of its CoM whenever both feet are down, the region
// of 4.8-4.10 from the feet where the simulator has them.
struct LoopRun {
  std::string config, scenario, controller;
  ClosedLoopSummary summary;
  std::vector<double> t, bend;              // double-support rows
  std::vector<std::size_t> touchdown_rows;  // indices into t of the touchdown ticks
  std::vector<std::size_t> touchdown_steps;
  double dcm_error_max = 0.0, dcm_error_rms = 0.0;
};

LoopRun run_loop(const std::string& file, const wbc::LegGeometry& leg,
                 const wbc::KneeBounds& knee) {
  LoopRun out;
  out.config = file;
  const ClosedLoopConfig cfg = load_closed_loop_config(file);
  const ClosedLoopResult r = run_closed_loop(cfg);
  out.scenario = r.summary.scenario;
  out.controller = cfg.controller_type();
  out.summary = r.summary;
  const TimeSeries& ts = r.timeseries;
  auto col = [&](const std::string& name) {
    for (std::size_t j = 0; j < ts.columns.size(); ++j)
      if (ts.columns[j] == name) return j;
    throw std::runtime_error("timeseries without column " + name);
  };
  const std::size_t nc = ts.columns.size(), ct = col("t"), cx = col("com_x"), cy = col("com_y"),
                    lc = col("left_contact"), rc = col("right_contact"),
                    sc = col("steps_completed"), dx = col("dcm_x"), dy = col("dcm_y"),
                    rx = col("dcm_ref_x"), ry = col("dcm_ref_y");
  const std::size_t lx = col("left_x"), rxf = col("right_x");
  double sq = 0.0;
  for (std::size_t k = 0; k < ts.rows(); ++k) {
    const double* row = &ts.values[k * nc];
    const double e = std::hypot(row[dx] - row[rx], row[dy] - row[ry]);
    out.dcm_error_max = std::max(out.dcm_error_max, e);
    sq += e * e;
    const auto done = static_cast<std::size_t>(row[sc]);
    if (row[lc] < 0.5 || row[rc] < 0.5 || done == 0 || done > cfg.plan.steps.size()) continue;
    // Both feet down after step done − 1 landed: it leads, the other foot trails.
    const fd::Side lead_side = cfg.plan.steps[done - 1].side;
    fd::FootPose left, right;
    left.position = {row[lx], row[lx + 1], row[lx + 2]};
    right.position = {row[rxf], row[rxf + 1], row[rxf + 2]};
    const bool ll = lead_side == fd::Side::left;
    const wbc::FeasibilityRegion region = wbc::feasibility_region(
        leg, knee, ll ? right : left, ll ? fd::Side::right : fd::Side::left, ll ? left : right);
    const bool touchdown = k > 0 && ts.values[(k - 1) * nc + sc] != row[sc];
    if (touchdown) {
      out.touchdown_rows.push_back(out.t.size());
      out.touchdown_steps.push_back(done - 1);
    }
    out.t.push_back(row[ct]);
    out.bend.push_back(region.required_knee_bend(leg, Eigen::Vector2d(row[cx], row[cy])));
  }
  out.dcm_error_rms = ts.rows() ? std::sqrt(sq / static_cast<double>(ts.rows())) : 0.0;
  return out;
}

struct Row {
  std::string plan;
  double length = 0.0;
  double bound = 0.0;
  wbc::TimingResult loop, nlopt;
  double loop_s = 0.0, nlopt_s = 0.0;
};

}  // namespace

int cmd_timing(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  Args args = timing_args();
  if (wants_help(argv)) {
    out << kTimingUsage << "options:\n" << args.describe();
    return 0;
  }
  args.parse(argv);
  if (args.positional().empty()) throw UsageError("expected at least one PLAN.yaml");
  if (!args.has("out")) throw UsageError("--out DIR is required");
  if (!args.has("max-knee-bend")) throw UsageError("--max-knee-bend RAD[,RAD...] is required");
  const double min_bend = args.get_double("min-knee-bend", 0.0);
  if (!(min_bend >= 0.0 && min_bend < std::numbers::pi))
    throw UsageError("--min-knee-bend: expected radians in [0, pi), got " +
                     args.get("min-knee-bend", ""));
  const std::vector<double> bends = parse_bends(args.get("max-knee-bend", ""), min_bend);
  const std::string step_spec = args.get("step", "0");
  const bool all_steps = step_spec == "all";
  int step_index = 0;
  if (!all_steps) {
    step_index = args.get_int("step", 0);
    if (step_index < 0) throw UsageError("--step: expected an index >= 0 or 'all'");
  }
  const std::string solver = args.get("solver", "active-set");
  if (solver != "active-set" && solver != "ipm")
    throw UsageError("--solver: expected active-set or ipm, got '" + solver + "'");
  const std::string reference_kind = args.get("reference", "icp");
  if (reference_kind != "icp" && reference_kind != "mpc")
    throw UsageError("--reference: expected icp or mpc, got '" + reference_kind + "'");
  const bool mpc_reference = reference_kind == "mpc";
  const fs::path dir = args.get("out", "");

  wbc::TimingSettings settings;
  settings.knee.min_bend = min_bend;
  settings.solver = solver == "ipm" ? wbc::TimingQpSolver::ipm : wbc::TimingQpSolver::active_set;
  settings.relinearize = !args.has("fixed-gradient");

  fd::RobotDescription robot;
  wbc::LegGeometry leg;
  std::vector<fd::FootstepPlan> plans;
  const std::string robot_spec = args.get("robot", "atlas");
  try {
    robot = read_robot(robot_spec, "");
    leg = wbc::LegGeometry::from_robot(robot);
    for (const std::string& file : args.positional()) {
      plans.push_back(load_plan(file));
      const auto& p = plans.back();
      if (!all_steps && static_cast<std::size_t>(step_index) >= p.steps.size())
        throw std::invalid_argument("--step " + std::to_string(step_index) + ": expected < " +
                                    std::to_string(p.steps.size()) + " steps of " + file);
      for (std::size_t i = 0; i < p.steps.size(); ++i)
        wbc::touchdown_region(leg, settings.knee, p, i);
    }
  } catch (const ConfigError& e) {
    err << "fmpc timing: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    err << "fmpc timing: " << e.what() << "\n";
    return 2;
  }
  const fd::IcpPlannerSettings planner_settings = fd::IcpPlannerSettings::for_robot(robot);

  std::vector<Row> rows;
  std::vector<WrittenPlan> written;
  for (std::size_t pi = 0; pi < plans.size(); ++pi) {
    const fd::FootstepPlan& plan = plans[pi];
    const double length =
        (plan.steps[0].position - plan.foot_before(plan.steps[0].side, 0).position)
            .head<2>()
            .norm();
    for (double bound : bends) {
      wbc::TimingSettings s = settings;
      s.knee.max_bend = bound;
      Reference loop_ref(mpc_reference, plan, robot, planner_settings);
      Reference nlopt_ref(mpc_reference, plan, robot, planner_settings);
      const std::size_t first = all_steps ? 0 : static_cast<std::size_t>(step_index);
      const std::size_t last = all_steps ? plan.steps.size() : first + 1;
      for (std::size_t i = first; i < last; ++i) {
        s.adjust_current_transfer = !(all_steps && i > 0);  // set by the previous touchdown
        Row row;
        row.plan = args.positional()[pi];
        row.length = length;
        row.bound = bound;
        const auto t0 = std::chrono::steady_clock::now();
        row.loop = wbc::optimize_step_timing(*loop_ref.ref, plan, leg, i, s);
        const auto t1 = std::chrono::steady_clock::now();
        row.nlopt = wbc::solve_step_timing_nlopt(*nlopt_ref.ref, plan, leg, i, s);
        const auto t2 = std::chrono::steady_clock::now();
        row.loop_s = std::chrono::duration<double>(t1 - t0).count();
        row.nlopt_s = std::chrono::duration<double>(t2 - t1).count();
        rows.push_back(std::move(row));
      }
      if (args.has("write-plans")) {
        WrittenPlan w;
        w.source = args.positional()[pi];
        w.bound = bound;
        w.plan = wbc::plan_with_timing(plan, loop_ref.ref->timing());
        w.nominal_bends = touchdown_bends(
            *Reference(mpc_reference, plan, robot, planner_settings).ref, plan, leg, s.knee);
        w.adjusted_bends = touchdown_bends(*loop_ref.ref, plan, leg, s.knee);
        w.file = "plans/" + fs::path(w.source).stem().string() + (mpc_reference ? "_mpc" : "") +
                 "_knee" + shortest_number(bound) + ".yaml";
        written.push_back(std::move(w));
      }
    }
  }

  std::vector<LoopRun> loop_runs;
  if (args.has("loop")) {
    std::stringstream ls(args.get("loop", ""));
    try {
      for (std::string file; std::getline(ls, file, ',');)
        loop_runs.push_back(run_loop(file, leg, wbc::KneeBounds{bends.front(), min_bend}));
    } catch (const ConfigError& e) {
      err << "fmpc timing: --loop: " << e.what() << "\n";
      return 2;
    } catch (const std::invalid_argument& e) {
      err << "fmpc timing: --loop: " << e.what() << "\n";
      return 2;
    }
  }

  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    err << "fmpc timing: cannot create " << dir.string() << "\n";
    return 2;
  }
  try {
    std::ofstream csv = open_out(dir / "timing.csv");
    csv << "plan,step_length,step,max_knee_bend,status,iterations,required_m,achieved_m,"
           "initial_knee_bend,knee_bend,T_iniDS,T_endDS,T_iniSS,T_endSS,T_iniDS_next,"
           "T_endDS_next,transfer,swing,next_transfer,nlopt_status,nlopt_knee_bend,"
           "nlopt_T_iniDS,nlopt_T_endDS,nlopt_T_iniSS,nlopt_T_endSS,nlopt_T_iniDS_next,"
           "nlopt_T_endDS_next,max_abs_diff_s\n";
    json results = json::array();
    for (const Row& r : rows) {
      const auto d = durations(r.loop.timing, r.loop.step);
      const auto n = durations(r.nlopt.timing, r.nlopt.step);
      double diff = 0.0;
      for (std::size_t k = 0; k < 6; ++k) diff = std::max(diff, std::abs(d[k] - n[k]));
      csv << r.plan << ',' << shortest_number(r.length) << ',' << r.loop.step << ','
          << shortest_number(r.bound) << ',' << wbc::to_string(r.loop.status) << ','
          << r.loop.iterations << ',' << shortest_number(r.loop.required) << ','
          << shortest_number(r.loop.achieved) << ',' << shortest_number(r.loop.initial_knee_bend)
          << ',' << shortest_number(r.loop.knee_bend);
      for (double v : d) csv << ',' << shortest_number(v);
      csv << ',' << shortest_number(d[0] + d[1]) << ',' << shortest_number(d[2] + d[3]) << ','
          << shortest_number(d[4] + d[5]) << ',' << wbc::to_string(r.nlopt.status) << ','
          << shortest_number(r.nlopt.knee_bend);
      for (double v : n) csv << ',' << shortest_number(v);
      csv << ',' << shortest_number(diff) << '\n';
      json j;
      j["plan"] = r.plan;
      j["step_length"] = r.length;
      j["step"] = r.loop.step;
      j["max_knee_bend"] = r.bound;
      j["loop"] = result_json(r.loop, r.loop_s);
      j["nlopt"] = result_json(r.nlopt, r.nlopt_s);
      j["max_abs_diff_s"] = diff;
      results.push_back(j);
    }
    if (args.has("geometry")) {
      std::ofstream sec = open_out(dir / "sections.csv");
      std::ofstream reg = open_out(dir / "regions.csv");
      std::ofstream geo = open_out(dir / "touchdowns.csv");
      sec << "plan,max_knee_bend,step,v,u,hip_low,hip_high\n";
      reg << "plan,max_knee_bend,step,v,lower,upper,lower_x,lower_y,upper_x,upper_y\n";
      geo << "plan,max_knee_bend,step,status,trail_x,trail_y,trail_z,lead_x,lead_y,lead_z,"
             "axis_x,axis_y,distance,min_length,max_length,half_width,com0_x,com0_y,com_x,"
             "com_y,u0,v0,u,v,hip0,hip,required_m,initial_knee_bend,knee_bend\n";
      for (const Row& r : rows) {
        const wbc::FeasibilityRegion& g = r.loop.region;
        const std::string key =
            r.plan + ',' + shortest_number(r.bound) + ',' + std::to_string(r.loop.step);
        write_section(sec, key, g, g.across(r.loop.com));
        write_region(reg, key, g);
        geo << key << ',' << wbc::to_string(r.loop.status) << ','
            << shortest_number(g.trail_center.x()) << ',' << shortest_number(g.trail_center.y())
            << ',' << shortest_number(g.trail_height) << ',' << shortest_number(g.lead_center.x())
            << ',' << shortest_number(g.lead_center.y()) << ',' << shortest_number(g.lead_height)
            << ',' << shortest_number(g.axis.x()) << ',' << shortest_number(g.axis.y()) << ','
            << shortest_number(g.distance) << ',' << shortest_number(g.min_length) << ','
            << shortest_number(g.max_length) << ',' << shortest_number(g.half_width) << ','
            << shortest_number(r.loop.initial_com.x()) << ','
            << shortest_number(r.loop.initial_com.y()) << ',' << shortest_number(r.loop.com.x())
            << ',' << shortest_number(r.loop.com.y()) << ','
            << shortest_number(g.along(r.loop.initial_com)) << ','
            << shortest_number(g.across(r.loop.initial_com)) << ','
            << shortest_number(g.along(r.loop.com)) << ',' << shortest_number(g.across(r.loop.com))
            << ',' << shortest_number(g.best_hip_height(r.loop.initial_com)) << ','
            << shortest_number(g.best_hip_height(r.loop.com)) << ','
            << shortest_number(r.loop.required) << ',' << shortest_number(r.loop.initial_knee_bend)
            << ',' << shortest_number(r.loop.knee_bend) << '\n';
      }
    }
    if (!loop_runs.empty()) {
      std::ofstream lc = open_out(dir / "loop.csv");
      std::ofstream lt = open_out(dir / "loop_touchdowns.csv");
      lc << "scenario,controller,t,knee_bend\n";
      lt << "scenario,controller,step,t,knee_bend\n";
      json lj = json::array();
      for (const LoopRun& L : loop_runs) {
        for (std::size_t k = 0; k < L.t.size(); ++k)
          lc << L.scenario << ',' << L.controller << ',' << shortest_number(L.t[k]) << ','
             << shortest_number(L.bend[k]) << '\n';
        json tds = json::array();
        for (std::size_t j = 0; j < L.touchdown_rows.size(); ++j) {
          const std::size_t k = L.touchdown_rows[j];
          lt << L.scenario << ',' << L.controller << ',' << L.touchdown_steps[j] << ','
             << shortest_number(L.t[k]) << ',' << shortest_number(L.bend[k]) << '\n';
          tds.push_back(json_number(L.bend[k]));
        }
        json j;
        j["config"] = L.config;
        j["scenario"] = L.scenario;
        j["controller"] = L.controller;
        j["fell"] = L.summary.fell;
        j["max_step_adjustment_m"] = L.summary.max_step_adjustment_m;
        j["failed_solves"] = L.summary.failed_solves;
        j["dcm_error_max_m"] = L.dcm_error_max;
        j["dcm_error_rms_m"] = L.dcm_error_rms;
        j["touchdown_knee_bends"] = tds;
        lj.push_back(j);
      }
      open_out(dir / "loop.json") << lj.dump(2) << "\n";
    }
    json meta;
    meta["robot"] = robot.name;
    meta["leg"] = {{"thigh", leg.thigh},
                   {"shank", leg.shank},
                   {"ankle_height", leg.ankle_height},
                   {"hip_half_width", leg.hip_half_width}};
    meta["omega"] = planner_settings.omega;
    meta["min_knee_bend"] = min_bend;
    meta["max_knee_bends"] = bends;
    meta["step"] = all_steps ? json("all") : json(step_index);
    meta["solver"] = solver;
    meta["reference"] = reference_kind;
    meta["relinearize"] = settings.relinearize;
    meta["weights"] = {{"parallel", settings.weights.parallel},
                       {"perpendicular", settings.weights.perpendicular},
                       {"timing", settings.weights.timing},
                       {"symmetry", settings.weights.symmetry}};
    meta["segment_bounds"] = {{"min_transfer", settings.min_transfer_segment},
                              {"min_swing", settings.min_swing_segment},
                              {"max", settings.max_segment}};
    meta["plans"] = args.positional();
    meta["results"] = results;
    if (!written.empty()) fs::create_directories(dir / "plans");
    json wj = json::array();
    for (const WrittenPlan& w : written) {
      std::ostringstream header;
      header << "Adjusted by fmpc timing " << w.source << " --max-knee-bend "
             << shortest_number(w.bound) << " --step " << step_spec
             << (mpc_reference ? " --reference mpc" : "") << " (QP loop, "
             << (settings.relinearize ? "relinearized" : "fixed gradient") << ").\n"
             << "Knee bend at each touchdown [rad], nominal timing: " << bend_list(w.nominal_bends)
             << "\nadjusted timing: " << bend_list(w.adjusted_bends) << "\n"
             << (mpc_reference ? "(touchdown CoM of the chapter 2 MPC's reference: minimum-jerk "
                                 "CoP blends, reverse-time DCM.)\n"
                               : "")
             << "transfer_split / swing_split: share of T_iniDS / T_iniSS (4.14) in each phase.";
      save_plan(w.plan, (dir / w.file).string(), header.str());
      json j;
      j["file"] = w.file;
      j["plan"] = w.source;
      j["max_knee_bend"] = w.bound;
      json nb = json::array(), ab = json::array();
      for (double v : w.nominal_bends) nb.push_back(json_number(v));
      for (double v : w.adjusted_bends) ab.push_back(json_number(v));
      j["nominal_knee_bends"] = nb;
      j["adjusted_knee_bends"] = ab;
      wj.push_back(j);
    }
    if (!written.empty()) meta["written_plans"] = wj;
    open_out(dir / "timing.json") << meta.dump(2) << "\n";
  } catch (const std::runtime_error& e) {
    err << "fmpc timing: " << e.what() << "\n";
    return 2;
  }
  int converged = 0, unchanged = 0, agree = 0;
  for (const Row& r : rows) {
    converged += r.loop.status == wbc::TimingStatus::converged;
    unchanged += r.loop.status == wbc::TimingStatus::unchanged;
    const auto d = durations(r.loop.timing, r.loop.step);
    const auto n = durations(r.nlopt.timing, r.nlopt.step);
    double diff = 0.0;
    for (std::size_t k = 0; k < 6; ++k) diff = std::max(diff, std::abs(d[k] - n[k]));
    agree += r.loop.status == r.nlopt.status && diff < 1e-3;
  }
  out << "timing: " << rows.size() << " problems: " << converged << " adjusted, " << unchanged
      << " already within the bound, " << rows.size() - converged - unchanged
      << " not reached; NLopt agrees (same status, durations within 1 ms) on " << agree
      << "; files in " << dir.string() << "\n";
  for (const LoopRun& L : loop_runs) {
    out << "timing: loop " << L.scenario << " (" << L.controller
        << "): " << (L.summary.fell ? "fell" : "kept walking") << ", touchdown knee bends";
    for (std::size_t k : L.touchdown_rows)
      out << ' ' << std::fixed << std::setprecision(3) << L.bend[k];
    out << ", max step adjustment " << std::setprecision(4) << L.summary.max_step_adjustment_m
        << " m, DCM error max " << L.dcm_error_max << " m, rms " << L.dcm_error_rms << " m\n";
    out.unsetf(std::ios::fixed);
  }
  for (const WrittenPlan& w : written)
    out << "timing: wrote " << (dir / w.file).string() << " (touchdown knee bends "
        << bend_list(w.nominal_bends) << " -> " << bend_list(w.adjusted_bends) << ")\n";
  if (args.has("no-plot")) return 0;
  const std::string why = draw(args.get("python", "/usr/bin/python3"), dir);
  if (!why.empty()) {
    err << "fmpc timing: cannot draw the figure: " << why << "\n(the CSV and JSON files are in "
        << dir.string() << ")\n";
    return 1;
  }
  out << "timing: figure " << (dir / "timing.png").string() << " and .svg\n";
  return 0;
}

}  // namespace fmpc::experiments
