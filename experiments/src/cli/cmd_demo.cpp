/// @file cmd_demo.cpp
/// `fmpc demo [--out DIR]`: the README's main command. A small `fmpc compare` (the footstep MPC
/// against the ICP feedback QP on the same pushed walk, data/compare/demo_small.yaml), one
/// footstep-plan figure (`fmpc plan data/mpc/plan_1.yaml`), the pushed full-body walk of
/// data/sims/atlas_wbc_push_lateral.yaml (the whole stack on the rigid body), and the solver
/// table of the embedded problems; prints where the report and the figures are.
#include <filesystem>
#include <ostream>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/demo.hpp"
#include "fmpc/experiments/process.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

const char* kDemoUsage =
    "usage: fmpc demo [--out DIR] [--solvers-only]\n"
    "The main job on embedded defaults (about a minute on 2 cores):\n"
    "  1. the embedded solver problems (an ICP-feedback-sized QP, a footstep reachability\n"
    "     SOCP, an infeasible QP) with the interior point, the active set and Ipopt;\n"
    "  2. `fmpc compare data/compare/demo_small.yaml --out DIR/compare`: the footstep MPC\n"
    "     against the ICP feedback QP on the same pushed walk, with the largest recoverable\n"
    "     push in four directions (report.md, compare.csv, max_push.png/.svg);\n"
    "  3. `fmpc plan data/mpc/plan_1.yaml --out DIR/plan`: one MPC footstep plan and its\n"
    "     figure (plan.png/.svg);\n"
    "  4. `fmpc sim data/sims/atlas_wbc_push_lateral.yaml --out DIR/full_body`: the full\n"
    "     stack, the ICP feedback controller driving the whole-body controller on the\n"
    "     rigid-body humanoid (ten 0.4 m steps, a 350 N push in a swing recovered by a step\n"
    "     adjustment; summary.json, timeseries.csv, sim.png/.svg).\n"
    "DIR defaults to fmpc_demo. --solvers-only runs step 1 alone. Steps 2-3 use the\n"
    "reduced-order simulator, step 4 the rigid-body one.\n";

}  // namespace

int cmd_demo(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args;
  args.option("out", true, "output folder (default fmpc_demo)")
      .option("solvers-only", false, "only the embedded solver comparison")
      .option("help", false, "show this help");
  if (wants_help(argv)) {
    out << kDemoUsage << args.describe();
    return 0;
  }
  args.parse(argv);
  if (!args.positional().empty())
    throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  int rc = run_solver_demo(out);
  if (args.has("solvers-only")) return rc;
  const fs::path dir = args.get("out", "fmpc_demo");
  const fs::path data = scripts_dir().parent_path() / "data";
  out << "\n== fmpc compare " << (data / "compare/demo_small.yaml").string() << "\n";
  const int rc_compare = cmd_compare(
      {(data / "compare/demo_small.yaml").string(), "--out", (dir / "compare").string()}, out, err);
  out << "\n== fmpc plan " << (data / "mpc/plan_1.yaml").string() << "\n";
  const int rc_plan =
      cmd_plan({(data / "mpc/plan_1.yaml").string(), "--out", (dir / "plan").string()}, out, err);
  // The full stack: the ICP feedback controller driving the whole-body controller on the
  // rigid-body humanoid (docs/closed_loop.md), ten 0.4 m steps and a 350 N push in a swing.
  const fs::path walk = data / "sims/atlas_wbc_push_lateral.yaml";
  out << "\n== fmpc sim " << walk.string() << "\n";
  const int rc_walk = cmd_sim({walk.string(), "--out", (dir / "full_body").string()}, out, err);
  out << "\ndemo outputs:\n"
      << "  comparison report   " << (dir / "compare/report.md").string() << "\n"
      << "  push polar figure   " << (dir / "compare/max_push.png").string() << " (.svg)\n"
      << "  footstep plan       " << (dir / "plan").string() << " (JSON, PNG, SVG)\n"
      << "  full-body walk      " << (dir / "full_body").string()
      << " (summary.json with its wbc object, timeseries.csv, sim.png/.svg)\n";
  for (int r : {rc_compare, rc_plan, rc_walk})
    if (r > rc) rc = r;
  return rc;
}

}  // namespace fmpc::experiments
