#include "fmpc/experiments/cli.hpp"

#include <functional>
#include <iomanip>
#include <ostream>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"

namespace fmpc::experiments {
namespace {

struct Command {
  std::string name;
  std::string summary;
  std::function<int(const CommandArgs&, std::ostream&, std::ostream&)> run;
};

// One line per subcommand (implemented in experiments/src/cmd_*.cpp).
const std::vector<Command>& commands() {
  static const std::vector<Command> cmds = {
      {"demo", "solve embedded example problems with every solver", cmd_demo},
      {"solve", "solve a QPS/MPS or CBF file", cmd_solve},
      {"bench", "benchmarks (qp, miqp, mpc, icp, dynamics, wbc)", cmd_bench},
      {"plan-icp", "ICP/CMP/CoM reference of a footstep plan (CSV, PNG, SVG)", cmd_plan_icp},
      {"gen", "instance generators (footstep-miqcp)", cmd_gen},
      {"plan", "one footstep MPC solve of a plan: steps, yaws, DCM/VRP (JSON, PNG, SVG)", cmd_plan},
      {"sim", "closed-loop walking simulation (MPC or ICP controllers)", cmd_sim},
      {"timing", "step-timing adjustment for a maximum knee bend (chapter 4)", cmd_timing},
      {"sweep", "parametric experiment sweeps (resumable, shardable)", cmd_sweep},
      {"figures", "regenerate the dissertation-analog figure set", cmd_figures},
      {"compare", "MPC against the ICP feedback QPs on the same scenarios", cmd_compare},
  };
  return cmds;
}

void print_usage(std::ostream& out) {
  out << "usage: fmpc COMMAND [options]   (fmpc COMMAND --help for each)\n\ncommands:\n";
  for (const Command& c : commands())
    out << "  " << std::left << std::setw(12) << c.name << c.summary << "\n";
}

}  // namespace

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty()) {
    print_usage(err);
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_usage(out);
    return 0;
  }
  for (const Command& c : commands()) {
    if (c.name != args[0]) continue;
    try {
      return c.run(CommandArgs(args.begin() + 1, args.end()), out, err);
    } catch (const UsageError& e) {
      err << "fmpc " << c.name << ": " << e.what() << " (see fmpc " << c.name << " --help)\n";
      return 2;
    } catch (const std::exception& e) {
      err << "fmpc " << c.name << ": internal error: " << e.what() << "\n";
      return 1;
    }
  }
  err << "fmpc: unknown command '" << args[0] << "'\n";
  print_usage(err);
  return 2;
}

}  // namespace fmpc::experiments
