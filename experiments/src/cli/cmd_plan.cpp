/// @file cmd_plan.cpp
/// `fmpc plan CONFIG.yaml --out DIR`: one solve of the chapter 2 DCM MPC (mpc::build_problem,
/// mpc::solve) for a footstep plan, written as JSON (nominal and optimized steps and yaws, DCM,
/// VRP, references and CoM trajectories, solver information) and drawn as PNG and SVG by a
/// matplotlib script (written into DIR and run with /usr/bin/python3). Config format: docs/mpc.md.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>

#include "fmpc/dynamics/com_height.hpp"
#include "fmpc/dynamics/time_varying_dcm.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/experiments/mpc_config.hpp"
#include "fmpc/experiments/plan_io.hpp"
#include "fmpc/experiments/process.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "fmpc/mpc/mpc_problem.hpp"
#include "fmpc/mpc/polish.hpp"
#include "fmpc/mpc/receding_horizon.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;
namespace fd = fmpc::dynamics;
using nlohmann::json;

const char* kPlanUsage =
    "usage: fmpc plan CONFIG.yaml --out DIR [--export-cbf DIR] [--no-plot]\n"
    "One solve of the chapter 2 footstep MPC (time-varying DCM, step positions and yaws,\n"
    "piecewise sin/cos, two-circle reachability; docs/mpc.md) for the plan of CONFIG.yaml\n"
    "(e.g. data/mpc/plan_1.yaml .. plan_3.yaml, the rows of Table 2.1). Writes into DIR:\n"
    "  plan.json          nominal/optimized steps and yaws, DCM, VRP, references, CoM, solver\n"
    "  plan.png/.svg      footprints (nominal dashed, optimized solid), DCM/VRP/CoM traces,\n"
    "                     drawn by DIR/plot_plan.py with /usr/bin/python3 (python3-matplotlib)\n"
    "--export-cbf DIR writes the MIQCP exactly as the branch-and-bound received it (CBF).\n"
    "--polish re-solves with the exact sin/cos (Ipopt, from the MIQCP solution) and reports how\n"
    "far the piecewise approximation moved the optimum (plan.json \"polish\").\n"
    "Exit code 0 when solved to optimality and everything was written, 1 when the solve was\n"
    "not optimal or the figure could not be drawn, 2 for usage or config errors.\n";

Args plan_args() {
  Args a;
  a.option("out", true, "output folder (created if missing); required")
      .option("export-cbf", true, "write the MIQCP as CBF into this folder")
      .option("no-plot", false, "write plan.json only")
      .option("dcm-offset", true,
              "X,Y: initial DCM offset from the nominal plan's DCM [m] (replaces the config's "
              "dcm_offset)")
      .option("polish", false,
              "exact-rotation polish (true sin/cos, Ipopt) from the MIQCP solution")
      .option("python", true, "interpreter with matplotlib (default /usr/bin/python3)")
      .option("help", false, "show this help");
  return a;
}

// A path from a config: relative to the config's folder; "data/..." also found in the first
// parent folder of the config that contains it (the repository's data/).
struct PlanConfig {
  fd::FootstepPlan plan;
  fd::RobotDescription robot;
  mpc::MpcControllerOptions mpc;
  double time = 0.0;
  Eigen::Vector2d dcm_offset = Eigen::Vector2d::Zero();
  std::string description;
};

PlanConfig load_config(const std::string& file) {
  const YAML::Node root = load_yaml_file(file);
  YamlMap m(root, file, "");
  const fs::path base = fs::path(file).parent_path();
  PlanConfig c;
  if (m.has("description")) c.description = m.string("description");
  c.robot = read_robot(m.string("robot"), base.string());
  c.plan = read_plan(m, "plan", base.string());
  if (m.has("mpc")) c.mpc = parse_mpc_controller_options(m.node()["mpc"], file);
  c.time = m.non_negative_or("time", 0.0);
  if (m.has("dcm_offset")) c.dcm_offset = m.vector2("dcm_offset");
  m.finish();
  return c;
}

json trajectory(const std::vector<double>& t, const Eigen::Matrix2Xd& v) {
  json j;
  j["t"] = t;
  std::vector<double> x(static_cast<std::size_t>(v.cols())), y(x.size());
  for (Eigen::Index k = 0; k < v.cols(); ++k) {
    x[static_cast<std::size_t>(k)] = v(0, k);
    y[static_cast<std::size_t>(k)] = v(1, k);
  }
  j["x"] = x;
  j["y"] = y;
  return j;
}

json steps_json(const fd::FootstepPlan& plan, const fd::RobotDescription& robot) {
  json a = json::array();
  auto foot = [&](const std::string& idx, fd::Side side, const Eigen::Vector3d& p, double yaw) {
    a.push_back(
        {{"index", idx},
         {"side", fd::to_string(side)},
         {"x", p.x()},
         {"y", p.y()},
         {"z", p.z()},
         {"yaw", yaw},
         {"sole", {robot.sole_x_min, robot.sole_x_max, robot.sole_y_min, robot.sole_y_max}}});
  };
  foot("initial", fd::Side::left, plan.initial_left.position, plan.initial_left.yaw);
  foot("initial", fd::Side::right, plan.initial_right.position, plan.initial_right.yaw);
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    foot(std::to_string(i), plan.steps[i].side, plan.steps[i].position, plan.steps[i].yaw);
  }
  return a;
}

// The two-circle reach constraint (2.38) of every window step as the MPC imposes it: the lens
// of reach_limits / two_circle_reach (2.26-2.27, ERRATA) placed at the stance foot and rotated
// by its yaw, exactly (cos, sin) for a fixed stance foot and with the piecewise-linear (c, s)
// of 2.32 at the solved yaw for a stance that is itself a window step. "solution_c_s" is the
// decision vector's own (c, s) (equal to the chords up to the solver's tolerance).
json reach_json(const mpc::MpcProblem& mp, const mpc::MpcSolution& sol,
                const fd::FootstepPlan& plan, const fd::RobotDescription& robot) {
  json lenses = json::array();
  for (std::size_t i = 0; i < mp.steps.size(); ++i) {
    const std::size_t j = mp.steps[i].plan_index;
    const fd::Side side = plan.steps[j].side;
    const fd::Side stance_side = fd::opposite(side);
    // The stance foot: the last earlier step of the other side, else the initial foot.
    int stance = -1;
    for (std::size_t k = j; k-- > 0;) {
      if (plan.steps[k].side == stance_side) {
        stance = static_cast<int>(k);
        break;
      }
    }
    Eigen::Vector2d at;
    double yaw = 0.0, c = 0.0, s = 0.0;
    std::string rotation = "exact", name;
    json solution_cs = nullptr;
    std::size_t window_stance = mp.steps.size();
    for (std::size_t k = 0; k < mp.steps.size(); ++k)
      if (static_cast<int>(mp.steps[k].plan_index) == stance) window_stance = k;
    if (window_stance < mp.steps.size()) {
      at = sol.steps[window_stance];
      yaw = sol.yaws[window_stance];
      const reachability::PiecewiseSinCos& pwl = mp.sin_cos[window_stance];
      c = pwl.cos(yaw);
      s = pwl.sin(yaw);
      rotation = "piecewise";
      const mpc::StepVars& v = mp.steps[window_stance];
      solution_cs = {sol.x[v.c], sol.x[v.s]};
      name = "steps[" + std::to_string(stance) + "]";
    } else {
      const fd::FootPose f = plan.foot_before(stance_side, j);
      at = f.position.head<2>();
      yaw = f.yaw;
      c = std::cos(yaw);
      s = std::sin(yaw);
      name = stance >= 0
                 ? "steps[" + std::to_string(stance) + "]"
                 : std::string(stance_side == fd::Side::left ? "initial left" : "initial right");
    }
    const reachability::ReachLimits lim = mpc::reach_limits(robot, side);
    const reachability::TwoCircleReach reach = reachability::two_circle_reach(lim);
    Eigen::Matrix2d rot;
    rot << c, -s, s, c;
    json centres = json::array();
    double outside = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& local : reach.centres) {
      const Eigen::Vector2d w = at + rot * local;
      centres.push_back({w.x(), w.y()});
      outside = std::max(outside, (sol.steps[i] - w).norm() - reach.radius);
    }
    lenses.push_back({{"step", j},
                      {"side", fd::to_string(side)},
                      {"stance", name},
                      {"stance_x", at.x()},
                      {"stance_y", at.y()},
                      {"stance_yaw", yaw},
                      {"rotation", rotation},
                      {"rot_c", c},
                      {"rot_s", s},
                      {"solution_c_s", solution_cs},
                      {"radius", reach.radius},
                      {"centres", centres},
                      {"limits", {lim.x_min, lim.x_max, lim.y_min, lim.y_max}},
                      {"step_x", sol.steps[i].x()},
                      {"step_y", sol.steps[i].y()},
                      {"step_outside_m", outside}});
  }
  return lenses;
}

// The figure script (written into DIR so that the figure can be redrawn from plan.json).
const char* kPlotScript = R"PY(
import json, math, sys, os
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Polygon

d = sys.argv[1]
with open(os.path.join(d, "plan.json")) as f:
    p = json.load(f)

def sole(s):
    x0, x1, y0, y1 = s["sole"]
    c, sn = math.cos(s["yaw"]), math.sin(s["yaw"])
    pts = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    return [(s["x"] + c * a - sn * b, s["y"] + sn * a + c * b) for a, b in pts]

fig, (ax, axt) = plt.subplots(1, 2, figsize=(13, 5.5), gridspec_kw={"width_ratios": [1.3, 1]})
opt = {s["index"] + s["side"]: s for s in p["optimized_steps"]}
for s in p["nominal_steps"]:
    col = "tab:blue" if s["side"] == "left" else "tab:red"
    ax.add_patch(Polygon(sole(s), closed=True, fill=False, ls="--", ec=col, lw=1.0))
for s in p["optimized_steps"]:
    col = "tab:blue" if s["side"] == "left" else "tab:red"
    moved = s["index"] in [str(i) for i in p["window"]["steps"]]
    ax.add_patch(Polygon(sole(s), closed=True, fill=False, ls="-", ec=col, lw=2.0 if moved else 1.0))
    if s["index"] != "initial":
        ax.annotate(s["index"], (s["x"], s["y"]), fontsize=7, ha="center", va="center")
for key, style, lab in [("dcm", "-", "DCM (MPC)"), ("dcm_reference", ":", "DCM reference (reverse-time)"),
                        ("vrp", "-", "VRP (MPC)"), ("vrp_reference", "--", "VRP reference (2.16)"),
                        ("com", "-", "CoM")]:
    tr = p[key]
    ax.plot(tr["x"], tr["y"], style, lw=1.2, label=lab)
ax.set_aspect("equal")
ax.set_xlabel("x [m]"); ax.set_ylabel("y [m]")
ax.set_title(p.get("title", "MPC plan") + "\nnominal footprints dashed, optimized solid")
ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3)
ax.autoscale_view()
for key, lab in [("dcm", "DCM"), ("vrp", "VRP"), ("dcm_reference", "DCM ref")]:
    tr = p[key]
    axt.plot(tr["t"], tr["x"], label=lab + " x")
    axt.plot(tr["t"], tr["y"], label=lab + " y")
axt.set_xlabel("t [s]"); axt.set_ylabel("[m]"); axt.legend(fontsize=7)
axt.set_title("solver: %s, %d nodes, gap %.1e" % (p["solver"]["status"], p["solver"]["nodes"], p["solver"]["gap"]))
fig.tight_layout()
fig.savefig(os.path.join(d, "plan.png"), dpi=120)
fig.savefig(os.path.join(d, "plan.svg"))
)PY";

std::string draw(const std::string& python, const fs::path& dir) {
  const fs::path script = dir / "plot_plan.py";
  {
    std::ofstream s(script);
    if (!s) return "cannot write " + script.string();
    s << kPlotScript;
  }
  const fs::path log = dir / "plot_plan.log";
  fs::remove(log);
  if (::access(python.c_str(), X_OK) != 0) {
    return python + " not found (install python3-matplotlib: scripts/setup.sh)";
  }
  if (run_process({python, script.string(), dir.string()}, log) != 0) {
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return "plot_plan.py failed: " + text.substr(text.size() > 1500 ? text.size() - 1500 : 0);
  }
  for (const char* f : {"plan.png", "plan.svg"}) {
    if (!fs::exists(dir / f)) return "plot_plan.py did not write " + std::string(f);
  }
  fs::remove(log);
  return "";
}

}  // namespace

int cmd_plan(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  Args args = plan_args();
  if (wants_help(argv)) {
    out << kPlanUsage << "options:\n" << args.describe();
    return 0;
  }
  args.parse(argv);
  if (args.positional().size() != 1) {
    throw UsageError("expected exactly one CONFIG.yaml, got " +
                     std::to_string(args.positional().size()));
  }
  if (!args.has("out")) throw UsageError("--out DIR is required");
  const std::string file = args.positional()[0];
  PlanConfig cfg;
  mpc::MpcProblem mp;
  mpc::MpcInput in;
  std::optional<fd::ComHeightPlan> heights;
  std::optional<fd::OmegaTrajectory> omega;
  try {
    cfg = load_config(file);
    if (args.has("dcm-offset")) {
      const std::string v = args.get("dcm-offset", "");
      const std::size_t comma = v.find(',');
      std::size_t used_x = 0, used_y = 0;
      try {
        if (comma == std::string::npos) throw std::invalid_argument("no comma");
        cfg.dcm_offset.x() = std::stod(v.substr(0, comma), &used_x);
        cfg.dcm_offset.y() = std::stod(v.substr(comma + 1), &used_y);
      } catch (const std::exception&) {
        used_x = used_y = 0;
      }
      if (comma == std::string::npos || used_x != comma || used_y != v.size() - comma - 1 ||
          !cfg.dcm_offset.allFinite())
        throw UsageError("--dcm-offset: expected X,Y (two finite numbers in metres), got '" + v +
                         "'");
    }
    in.plan = cfg.plan;
    in.robot = cfg.robot;
    in.time = cfg.time;
    // ω(t) of the plan's CoM height plan (2.11), as the closed loop's simulator integrates it.
    heights.emplace(fd::ComHeightPlan::from_plan(cfg.plan, cfg.robot.com_height));
    if (cfg.mpc.omega_mode == mpc::OmegaMode::time_varying) {
      omega.emplace(fd::plan_omega_trajectory(*heights, cfg.plan.duration()));
      in.omega = &*omega;
    }
    if (cfg.mpc.settings.options.reachability) mpc::check_nominal_reach(in.plan, in.robot);
    // Start on the nominal plan's reverse-time DCM at `time` (at rest at t = 0), plus an offset.
    {
      mpc::MpcInput probe = in;
      probe.dcm =
          0.5 * (cfg.plan.initial_left.position + cfg.plan.initial_right.position).head<2>();
      const mpc::MpcProblem p0 =
          mpc::build_problem(probe, cfg.mpc.settings.weights, cfg.mpc.settings.options);
      const mpc::MpcSolution nominal = mpc::decode(p0, p0.nominal_point());
      in.dcm = nominal.dcm_reference().col(0) + cfg.dcm_offset;
      // ξ' = D (ξ − y) with D = ω − ω'/ω (2.8); D = ω for a constant ω.
      const double w0 = p0.omega()(0), wd0 = p0.omega_dot()(0);
      in.dcm_velocity = (in.dcm - nominal.vrp_reference().col(0)) * (w0 - wd0 / w0);
    }
    in.step_regions = cfg.mpc.settings.step_regions;
    mp = mpc::build_problem(in, cfg.mpc.settings.weights, cfg.mpc.settings.options);
  } catch (const std::invalid_argument& e) {
    err << "fmpc plan: " << e.what() << "\n";
    return 2;
  }
  const fs::path dir = args.get("out", "");
  fs::create_directories(dir);
  if (args.has("export-cbf")) {
    const fs::path cbf = args.get("export-cbf", "");
    fs::create_directories(cbf);
    mpc::export_cbf(mp, (cbf / "plan.cbf").string());
  }
  miqp::BnbSettings bnb = cfg.mpc.settings.bnb;
  const mpc::MpcSolution sol = mpc::solve(mp, bnb);
  json j;
  j["title"] = cfg.description.empty() ? fs::path(file).stem().string() : cfg.description;
  j["config"] = file;
  j["robot"] = cfg.robot.name;
  const mpc::MpcWeights& w = mp.weights;
  j["weights"] = {{"q_xi", w.q_xi}, {"q_f", w.q_f}, {"q_v", w.q_v},         {"q_fp", w.q_fp},
                  {"r_xi", w.r_xi}, {"r_f", w.r_f}, {"r_theta", w.r_theta}, {"steps", w.steps}};
  const mpc::MpcOptions& o = cfg.mpc.settings.options;
  j["options"] = {{"dt", o.dt},
                  {"cop_inward_offset", o.cop_inward_offset},
                  {"yaw_segments", o.yaw_segments},
                  {"yaw_half_range", o.yaw_half_range}};
  std::vector<std::size_t> window;
  for (const mpc::StepVars& v : mp.steps) window.push_back(v.plan_index);
  j["window"] = {{"t0", mp.t0},
                 {"dt", mp.dt},
                 {"samples", mp.samples},
                 {"steps", window},
                 {"t_end", mp.t0 + mp.samples * mp.dt}};
  j["window"]["preview_window"] = std::string(mpc::to_string(o.preview_window));
  j["initial_dcm"] = {in.dcm.x(), in.dcm.y()};
  j["dcm_offset"] = {cfg.dcm_offset.x(), cfg.dcm_offset.y()};
  j["omega_mode"] = mpc::to_string(cfg.mpc.omega_mode);
  {
    // ω_k the MPC used at its samples, and the planned CoM height (and its support) there.
    json om, zc;
    std::vector<double> tt, ww, wd, z, zs;
    for (int k = 0; k <= mp.samples; ++k) {
      const double t = mp.t0 + k * mp.dt;
      tt.push_back(t);
      ww.push_back(mp.omega()(k));
      wd.push_back(mp.omega_dot()(k));
      z.push_back(heights->com(t).z);
      zs.push_back(heights->support(t).z);
    }
    j["omega"] = {{"t", tt}, {"omega", ww}, {"omega_dot", wd}};
    j["com_height"] = {{"t", tt}, {"z", z}, {"support_z", zs}};
  }
  j["nominal_steps"] = steps_json(cfg.plan, cfg.robot);
  fd::FootstepPlan optimized = cfg.plan;
  const bool ok = sol.status == miqp::MipStatus::optimal && sol.x.size() > 0;
  if (sol.x.size() > 0) {
    for (std::size_t i = 0; i < mp.steps.size(); ++i) {
      optimized.steps[mp.steps[i].plan_index].position.head<2>() = sol.steps[i];
      optimized.steps[mp.steps[i].plan_index].yaw = sol.yaws[i];
    }
  }
  j["optimized_steps"] = steps_json(optimized, cfg.robot);
  json adj = json::array();
  for (std::size_t i = 0; i < mp.steps.size() && sol.x.size() > 0; ++i) {
    const Eigen::Vector2d d = sol.steps[i] - mp.nominal_steps[i];
    adj.push_back({{"index", mp.steps[i].plan_index},
                   {"dx", d.x()},
                   {"dy", d.y()},
                   {"dyaw", sol.yaws[i] - mp.nominal_yaws[i]},
                   {"segment", sol.yaw_segments[i]}});
  }
  j["adjustments"] = adj;
  if (sol.x.size() > 0 && o.reachability) j["reach"] = reach_json(mp, sol, cfg.plan, cfg.robot);
  j["solver"] = {{"name", "bnb"},
                 {"status", std::string(miqp::to_string(sol.status))},
                 {"objective", json_number(sol.objective)},
                 {"best_bound", json_number(sol.best_bound)},
                 {"gap", json_number(sol.gap)},
                 {"nodes", sol.nodes},
                 {"solve_time_s", sol.solve_time_s},
                 {"variables", mp.problem.num_vars()},
                 {"rows", mp.problem.num_rows()}};
  if (sol.x.size() > 0) {
    j["dcm"] = trajectory(sol.times, sol.dcm());
    j["dcm_velocity"] = trajectory(sol.times, sol.dcm_velocity());
    j["vrp"] = trajectory(sol.times, sol.vrp());
    j["vrp_reference"] = trajectory(sol.times, sol.vrp_reference());
    j["dcm_reference"] = trajectory(sol.times, sol.dcm_reference());
    // CoM from x' = ω(ξ − x) (2.2, 2.7), ξ piecewise linear between samples, 20 RK4 substeps,
    // ω linear between the MPC's samples.
    Eigen::Matrix2Xd com(2, sol.dcm().cols());
    // Starts at x = ξ_0: exact at rest (t = 0); for a later start the CoM is not part of the
    // MPC state and this is only the CoM of a start from rest at ξ_0.
    Eigen::Vector2d x = in.dcm;
    com.col(0) = x;
    for (Eigen::Index k = 0; k + 1 < sol.dcm().cols(); ++k) {
      const int sub = 20;
      const double h = mp.dt / sub;
      for (int s = 0; s < sub; ++s) {
        auto xi = [&](double a) {
          return ((1.0 - a) * sol.dcm().col(k) + a * sol.dcm().col(k + 1)).eval();
        };
        const double wk = mp.omega()(k), wk1 = mp.omega()(k + 1);
        auto om = [&](double a) { return wk == wk1 ? wk : (1.0 - a) * wk + a * wk1; };
        const double a0 = static_cast<double>(s) / sub, a1 = static_cast<double>(s + 1) / sub;
        const double am = 0.5 * (a0 + a1);
        const Eigen::Vector2d k1 = om(a0) * (xi(a0) - x);
        const Eigen::Vector2d k2 = om(am) * (xi(am) - (x + 0.5 * h * k1));
        const Eigen::Vector2d k3 = om(am) * (xi(am) - (x + 0.5 * h * k2));
        const Eigen::Vector2d k4 = om(a1) * (xi(a1) - (x + h * k3));
        x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
      com.col(k + 1) = x;
    }
    j["com"] = trajectory(sol.times, com);
  }
  if (args.has("polish") && ok) {
    const mpc::PolishResult pol = mpc::polish_exact_rotation(mp, sol);
    json ps = json::array();
    for (std::size_t i = 0; i < pol.steps.size(); ++i) {
      ps.push_back({{"index", mp.steps[i].plan_index},
                    {"x", pol.steps[i].x()},
                    {"y", pol.steps[i].y()},
                    {"yaw", pol.yaws[i]}});
    }
    j["polish"] = {{"solver", "ipopt (mpc/src/polish.cpp TNLP)"},
                   {"status", pol.status},
                   {"iterations", pol.iterations},
                   {"objective_piecewise", pol.objective_piecewise},
                   {"objective_exact", pol.objective_exact},
                   {"max_step_change_m", pol.max_step_change},
                   {"max_yaw_change_rad", pol.max_yaw_change},
                   {"max_trig_error_before", pol.max_trig_error_before},
                   {"max_trig_error_after", pol.max_trig_error_after},
                   {"max_constraint_violation", pol.max_cone_violation},
                   {"steps", ps}};
    out << "polish (exact sin/cos, Ipopt): " << pol.status << ", objective "
        << pol.objective_piecewise << " -> " << pol.objective_exact << ", max step change "
        << pol.max_step_change * 100 << " cm, max yaw change " << pol.max_yaw_change
        << " rad, |c - cos|, |s - sin| " << pol.max_trig_error_before << " -> "
        << pol.max_trig_error_after << "\n";
  }
  {
    std::ofstream f(dir / "plan.json");
    if (!f) {
      err << "fmpc plan: cannot write " << (dir / "plan.json").string() << "\n";
      return 1;
    }
    f << j.dump(1) << "\n";
  }
  out << "status " << miqp::to_string(sol.status) << ", " << mp.steps.size()
      << " window steps, nodes " << sol.nodes << ", gap " << sol.gap << ", solve "
      << sol.solve_time_s * 1e3 << " ms\n";
  for (const auto& a : adj) {
    out << "  step " << a["index"].get<std::size_t>() << ": dx " << a["dx"].get<double>() * 100
        << " cm, dy " << a["dy"].get<double>() * 100 << " cm, dyaw " << a["dyaw"].get<double>()
        << " rad\n";
  }
  if (!ok) return 1;
  if (args.has("no-plot") || sol.x.size() == 0) return 0;
  const std::string why = draw(args.get("python", "/usr/bin/python3"), dir);
  if (!why.empty()) {
    err << "fmpc plan: figure not drawn: " << why << "\n";
    return 1;
  }
  out << "wrote " << (dir / "plan.json").string() << ", plan.png, plan.svg\n";
  return 0;
}

}  // namespace fmpc::experiments
