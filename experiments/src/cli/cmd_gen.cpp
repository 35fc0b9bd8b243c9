/// @file cmd_gen.cpp
/// `fmpc gen KIND`: instance generators.
#include <cstdint>
#include <ostream>
#include <stdexcept>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/footstep_miqcp.hpp"

namespace fmpc::experiments {
namespace {

const char* kGenFootstepUsage =
    "usage: fmpc gen footstep-miqcp --out DIR --count N --seed S [--steps 2..5]\n"
    "Writes N footstep-shaped MIQCPs as CBF into DIR: two-circle reachability cones rotated by "
    "the\n"
    "previous step's (c, s) (ESCHER-like limits), piecewise sin/cos with separate S and C "
    "binaries\n"
    "on L = 5 segments over each nominal yaw +- 0.6 rad (tightest big-M), a convex quadratic cost\n"
    "(as an epigraph cone) pulling one step out of reach; 10 (steps - 1) binaries. "
    "DIR/reference.csv\n"
    "holds the optima found by enumerating every segment choice with the interior point (CBLIB\n"
    "columns). The same options give the same files.\n";

int gen_footstep(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  Args a;
  a.option("out", true, "output folder (required)")
      .option("count", true, "number of instances (required)")
      .option("seed", true, "seed of the generator (required)")
      .option("steps", true, "steps in the horizon, 2..5 (default 2)")
      .option("help", false, "show this help");
  if (wants_help(argv)) {
    out << kGenFootstepUsage << "options:\n" << a.describe();
    return 0;
  }
  a.parse(argv);
  if (!a.positional().empty()) throw UsageError("unexpected argument '" + a.positional()[0] + "'");
  for (const char* req : {"out", "count", "seed"})
    if (!a.has(req)) throw UsageError(std::string("--") + req + " is required");
  FootstepGenOptions o;
  o.out_dir = a.get("out", "");
  o.count = a.get_int("count", 0);
  if (o.count < 1) throw UsageError("--count: expected at least 1, got " + a.get("count", ""));
  const double seed = a.get_double("seed", -1.0);
  if (!(seed >= 0.0) || seed != static_cast<double>(static_cast<std::uint64_t>(seed)))
    throw UsageError("--seed: expected a nonnegative integer, got " + a.get("seed", ""));
  o.seed = static_cast<std::uint64_t>(seed);
  o.spec.steps = a.get_int("steps", 2);
  if (o.spec.steps < 2 || o.spec.steps > 5)
    throw UsageError("--steps: expected 2..5, got " + a.get("steps", ""));
  o.spec.limits = escher_reach_limits();
  try {
    const auto names = generate_footstep_suite(o, err);
    out << "wrote " << names.size() << " instances and reference.csv to " << o.out_dir << "\n";
  } catch (const std::exception& e) {
    err << "fmpc gen footstep-miqcp: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

const char* kGenUsage =
    "usage: fmpc gen KIND [options]\n"
    "kinds:\n"
    "  footstep-miqcp   footstep-shaped MIQCPs as CBF with enumerated reference optima\n";

}  // namespace

int cmd_gen(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  if (argv.empty() || argv[0] == "--help" || argv[0] == "-h") {
    out << kGenUsage;
    return argv.empty() ? 2 : 0;
  }
  const CommandArgs rest(argv.begin() + 1, argv.end());
  if (argv[0] == "footstep-miqcp") return gen_footstep(rest, out, err);
  throw UsageError("unknown generator '" + argv[0] + "'");
}

}  // namespace fmpc::experiments
