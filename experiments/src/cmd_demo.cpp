/// @file cmd_demo.cpp
/// `fmpc demo`.
#include <ostream>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/demo.hpp"

namespace fmpc::experiments {
namespace {

// ---------------------------------------------------------------------------------- demo
const char* kDemoUsage =
    "usage: fmpc demo [--help]\n"
    "Solves a few embedded problems (an ICP-feedback-sized QP, a footstep reachability SOCP,\n"
    "an infeasible QP) with the interior point, the active set and Ipopt, and prints a\n"
    "comparison table.\n";

}  // namespace

int cmd_demo(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  if (wants_help(argv)) {
    out << kDemoUsage;
    return 0;
  }
  if (!argv.empty()) throw UsageError("unexpected argument '" + argv[0] + "'");
  (void)err;
  return run_solver_demo(out);
}

}  // namespace fmpc::experiments
