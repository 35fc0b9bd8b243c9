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
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <sstream>

#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/json_util.hpp"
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
      .option("fixed-gradient", false,
              "keep the gradient of the original timing (the dissertation's loop) instead of "
              "re-evaluating it at every iterate")
      .option("write-plans", false,
              "also write each plan with the loop's adjusted timing to DIR/plans/"
              "STEM_knee<RAD>.yaml (for fmpc sim)")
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
    "comparison. With --step all the touchdowns are adjusted in order, each from the previous\n"
    "result with its own transfer frozen. Writes into DIR:\n"
    "  timing.csv        one row per plan, bound and touchdown: statuses, required and achieved\n"
    "                    CoM adjustment, knee bend before and after, the six durations (loop)\n"
    "                    and the NLopt ones\n"
    "  timing.json       the same with settings, feedback-loop history and solve times\n"
    "  timing.png/.svg   durations against the knee bound, one panel per plan (Figure 4.7),\n"
    "                    drawn by scripts/plot_timing.py with /usr/bin/python3\n"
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

std::vector<double> touchdown_bends(const fd::IcpPlanner& planner, const fd::FootstepPlan& plan,
                                    const wbc::LegGeometry& leg, const wbc::KneeBounds& knee) {
  std::vector<double> out;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const wbc::FeasibilityRegion r = wbc::touchdown_region(leg, knee, plan, i);
    out.push_back(r.required_knee_bend(leg, wbc::touchdown_com(planner, i)));
  }
  return out;
}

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
      fd::IcpPlanner loop_planner(plan, planner_settings), nlopt_planner(plan, planner_settings);
      const std::size_t first = all_steps ? 0 : static_cast<std::size_t>(step_index);
      const std::size_t last = all_steps ? plan.steps.size() : first + 1;
      for (std::size_t i = first; i < last; ++i) {
        s.adjust_current_transfer = !(all_steps && i > 0);  // set by the previous touchdown
        Row row;
        row.plan = args.positional()[pi];
        row.length = length;
        row.bound = bound;
        const auto t0 = std::chrono::steady_clock::now();
        row.loop = wbc::optimize_step_timing(loop_planner, plan, leg, i, s);
        const auto t1 = std::chrono::steady_clock::now();
        row.nlopt = wbc::solve_step_timing_nlopt(nlopt_planner, plan, leg, i, s);
        const auto t2 = std::chrono::steady_clock::now();
        row.loop_s = std::chrono::duration<double>(t1 - t0).count();
        row.nlopt_s = std::chrono::duration<double>(t2 - t1).count();
        rows.push_back(std::move(row));
      }
      if (args.has("write-plans")) {
        WrittenPlan w;
        w.source = args.positional()[pi];
        w.bound = bound;
        w.plan = wbc::plan_with_timing(plan, wbc::extended_timing(loop_planner));
        w.nominal_bends =
            touchdown_bends(fd::IcpPlanner(plan, planner_settings), plan, leg, s.knee);
        w.adjusted_bends = touchdown_bends(loop_planner, plan, leg, s.knee);
        w.file = "plans/" + fs::path(w.source).stem().string() + "_knee" + shortest_number(bound) +
                 ".yaml";
        written.push_back(std::move(w));
      }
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
             << shortest_number(w.bound) << " --step " << step_spec << " (QP loop, "
             << (settings.relinearize ? "relinearized" : "fixed gradient") << ").\n"
             << "Knee bend at each touchdown [rad], nominal timing: " << bend_list(w.nominal_bends)
             << "\nadjusted timing: " << bend_list(w.adjusted_bends) << "\n"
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
