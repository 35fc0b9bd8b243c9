/// @file cmd_plan_icp.cpp
/// `fmpc plan-icp PLAN.yaml --out DIR`: the ICP/CMP/CoM reference of dynamics::IcpPlanner for a
/// footstep plan, as CSV, and its picture (PNG and SVG) drawn by scripts/plot_icp.py.
#include <unistd.h>

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>

#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/experiments/plan_io.hpp"
#include "fmpc/experiments/process.hpp"

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;
namespace fs = std::filesystem;

Args plan_icp_args() {
  Args a;
  a.option("out", true, "output folder (created if missing); required")
      .option("robot", true, "escher, atlas (default) or a robot YAML file")
      .option("dt", true, "sample period of the reference CSV in seconds (default 0.01)")
      .option("no-plot", false, "write the CSV files only")
      .option("python", true, "interpreter with matplotlib (default /usr/bin/python3)")
      .option("help", false, "show this help");
  return a;
}

const char* kPlanIcpUsage =
    "usage: fmpc plan-icp PLAN.yaml --out DIR [--robot escher|atlas|FILE.yaml] [--dt S]\n"
    "Plans the ICP reference (heel/toe CMPs, cubic double-support smoothing; dissertation\n"
    "3.2.1, 4.2.1) of a footstep plan and writes into DIR:\n"
    "  icp_reference.csv  t, icp_x, icp_y, icp_vx, icp_vy, cmp_x, cmp_y, com_x, com_y\n"
    "  icp_corners.csv    the CMP switches of the unsmoothed plan (ICP corner points)\n"
    "  footsteps.csv      initial feet and steps (side, x, y, z, yaw, lift-off, touchdown)\n"
    "  plan_icp.json      robot, omega, dt, sole extents, files\n"
    "  plan_icp.png/.svg  plan and references, drawn by scripts/plot_icp.py with\n"
    "                     /usr/bin/python3 (needs python3-matplotlib)\n"
    "Exit code 0 when everything was written, 2 for usage errors or an invalid plan or robot,\n"
    "1 when the figure could not be drawn (the CSV files are still written).\n";

std::ofstream open_out(const fs::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  return out;
}

fd::RobotDescription robot_from(const std::string& spec) {
  return read_robot(spec, "");  // ConfigError names the file, line and key
}

// Sample times k * dt on [0, duration], plus the end time itself.
std::vector<double> sample_times(double duration, double dt) {
  std::vector<double> t;
  const auto n = static_cast<long>(std::floor(duration / dt + 1e-9));
  for (long k = 0; k <= n; ++k) t.push_back(static_cast<double>(k) * dt);
  if (duration - t.back() > 1e-9 * std::max(1.0, duration)) t.push_back(duration);
  return t;
}

void write_reference(const fd::IcpPlanner& planner, double dt, const fs::path& path) {
  std::ofstream out = open_out(path);
  out << "t,icp_x,icp_y,icp_vx,icp_vy,cmp_x,cmp_y,com_x,com_y\n";
  for (double t : sample_times(planner.duration(), dt)) {
    const fd::IcpSample s = planner.sample(t);
    out << shortest_number(t) << ',' << shortest_number(s.dcm.x()) << ','
        << shortest_number(s.dcm.y()) << ',' << shortest_number(s.dcm_velocity.x()) << ','
        << shortest_number(s.dcm_velocity.y()) << ',' << shortest_number(s.cmp.x()) << ','
        << shortest_number(s.cmp.y()) << ',' << shortest_number(s.com.x()) << ','
        << shortest_number(s.com.y()) << '\n';
  }
}

void write_corners(const fd::IcpPlanner& planner, const fs::path& path) {
  std::ofstream out = open_out(path);
  out << "index,t,icp_x,icp_y,cmp_before_x,cmp_before_y,cmp_after_x,cmp_after_y\n";
  const auto& corners = planner.corners();
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const fd::IcpCorner& c = corners[i];
    out << i << ',' << shortest_number(c.time) << ',' << shortest_number(c.dcm.x()) << ','
        << shortest_number(c.dcm.y()) << ',' << shortest_number(c.cmp_before.x()) << ','
        << shortest_number(c.cmp_before.y()) << ',' << shortest_number(c.cmp_after.x()) << ','
        << shortest_number(c.cmp_after.y()) << '\n';
  }
}

void write_footsteps(const fd::FootstepPlan& plan, const fd::IcpPlanner& planner,
                     const fs::path& path) {
  std::ofstream out = open_out(path);
  out << "index,kind,side,x,y,z,yaw,t_liftoff,t_touchdown\n";
  auto row = [&](const std::string& index, const char* kind, fd::Side side,
                 const Eigen::Vector3d& p, double yaw, double t0, double t1) {
    out << index << ',' << kind << ',' << fd::to_string(side) << ',' << shortest_number(p.x())
        << ',' << shortest_number(p.y()) << ',' << shortest_number(p.z()) << ','
        << shortest_number(yaw) << ',' << shortest_number(t0) << ',' << shortest_number(t1) << '\n';
  };
  row("-", "initial", fd::Side::left, plan.initial_left.position, plan.initial_left.yaw, 0.0, 0.0);
  row("-", "initial", fd::Side::right, plan.initial_right.position, plan.initial_right.yaw, 0.0,
      0.0);
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const fd::Step& s = plan.steps[i];
    row(std::to_string(i), "step", s.side, s.position, s.yaw, planner.swing_start(i),
        planner.transfer_start(i + 1));
  }
}

// Draws DIR/plan_icp.{png,svg}; returns an empty string or the reason it could not.
std::string draw(const std::string& python, const fs::path& dir) {
  return run_plot_script(python, (scripts_dir() / "plot_icp.py").string(), dir, "plan_icp");
}

}  // namespace

int cmd_plan_icp(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  Args args = plan_icp_args();
  if (wants_help(argv)) {
    out << kPlanIcpUsage << "options:\n" << args.describe();
    return 0;
  }
  args.parse(argv);
  if (args.positional().size() != 1)
    throw UsageError("expected exactly one PLAN.yaml, got " +
                     std::to_string(args.positional().size()));
  if (!args.has("out")) throw UsageError("--out DIR is required");
  const fs::path dir = args.get("out", "");
  const double dt = args.get_double("dt", 0.01);
  if (!(dt >= 1e-5 && dt <= 1.0))
    throw UsageError("--dt: expected seconds in [1e-5, 1], got " + args.get("dt", ""));
  const std::string plan_file = args.positional()[0];
  const std::string robot_spec = args.get("robot", "atlas");

  fd::FootstepPlan plan;
  fd::RobotDescription robot;
  std::optional<fd::IcpPlanner> planner;
  try {
    plan = load_plan(plan_file);
    robot = robot_from(robot_spec);
    planner.emplace(plan, fd::IcpPlannerSettings::for_robot(robot));
  } catch (const ConfigError& e) {
    err << "fmpc plan-icp: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    err << "fmpc plan-icp: " << plan_file << ": the ICP planner refused the plan: " << e.what()
        << "\n";
    return 2;
  }

  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    err << "fmpc plan-icp: cannot create " << dir.string() << "\n";
    return 2;
  }
  try {
    write_reference(*planner, dt, dir / "icp_reference.csv");
    write_corners(*planner, dir / "icp_corners.csv");
    write_footsteps(plan, *planner, dir / "footsteps.csv");
    nlohmann::json meta;
    meta["plan"] = plan_file;
    meta["robot"] = robot.name;
    meta["omega"] = planner->settings().omega;
    meta["dt"] = dt;
    meta["duration"] = planner->duration();
    meta["steps"] = plan.steps.size();
    meta["sole"] = {{"x_min", robot.sole_x_min},
                    {"x_max", robot.sole_x_max},
                    {"y_min", robot.sole_y_min},
                    {"y_max", robot.sole_y_max}};
    meta["initial_dcm"] = {planner->initial_dcm().x(), planner->initial_dcm().y()};
    meta["final_dcm"] = {planner->final_dcm().x(), planner->final_dcm().y()};
    meta["files"] = {"icp_reference.csv", "icp_corners.csv", "footsteps.csv"};
    open_out(dir / "plan_icp.json") << meta.dump(2) << "\n";
  } catch (const std::runtime_error& e) {
    err << "fmpc plan-icp: " << e.what() << "\n";
    return 2;
  }
  out << "plan-icp: " << plan.steps.size() << " steps, " << planner->duration() << " s, robot "
      << robot.name << ", omega " << planner->settings().omega << " 1/s; CSV in " << dir.string()
      << "\n";
  if (args.has("no-plot")) return 0;
  const std::string why = draw(args.get("python", "/usr/bin/python3"), dir);
  if (!why.empty()) {
    err << "fmpc plan-icp: cannot draw the figure: " << why << "\n(the CSV files are written in "
        << dir.string() << ")\n";
    return 1;
  }
  out << "plan-icp: figure " << (dir / "plan_icp.png").string() << " and .svg\n";
  return 0;
}

}  // namespace fmpc::experiments
