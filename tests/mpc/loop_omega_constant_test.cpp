// `omega: constant` in a sim config (docs/mpc.md) gives the constant-ω MPC of before ω(t): on
// the stairs every MPC problem of the closed loop carries ω = √(g/z_0) and ω' = 0 at every
// sample, summary.json says so, and the walk differs from the time-varying one (which sees the
// stairs' height changes), while each mode is deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/mpc/mpc_problem.hpp"
#include "fmpc/mpc/walking_controller.hpp"

namespace fmpc::mpc {
namespace {

namespace fe = fmpc::experiments;

const std::string kSims = std::string(FMPC_SOURCE_DIR) + "/data/sims/";

// data/sims/escher_mpc_stairs.yaml with `omega: VALUE` added to its controller block, read as a
// config text (the key goes through the config reader).
fe::ClosedLoopConfig stairs_with_omega(const std::string& value) {
  std::ifstream in(kSims + "escher_mpc_stairs.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::string anchor = "  type: mpc\n";
  const std::size_t at = s.find(anchor);
  EXPECT_NE(at, std::string::npos);
  s.insert(at + anchor.size(), "  omega: " + value + "\n");
  return fe::parse_closed_loop_config(s, "escher_mpc_stairs.yaml", kSims);
}

struct OmegaRun {
  fe::ClosedLoopResult result;
  long problems = 0;
  double max_omega_error = 0.0;  ///< max |ω_k − √(g/z_0)| over every problem's samples
  double max_omega_dot = 0.0;    ///< max |ω'_k|
  double max_relative_departure = 0.0;
};

OmegaRun run(const fe::ClosedLoopConfig& c) {
  MpcWalkingController ctl(*c.mpc(), c.terrain);
  const double omega0 = std::sqrt(dynamics::kGravity / c.robot.com_height);
  OmegaRun r;
  ctl.set_observer([&](const MpcProblem& p, const MpcSolution&, const SolveRecord&) {
    ++r.problems;
    for (Eigen::Index k = 0; k < p.omega().size(); ++k) {
      r.max_omega_error = std::max(r.max_omega_error, std::abs(p.omega()(k) - omega0));
      r.max_omega_dot = std::max(r.max_omega_dot, std::abs(p.omega_dot()(k)));
      r.max_relative_departure =
          std::max(r.max_relative_departure, std::abs(p.omega()(k) / omega0 - 1.0));
    }
  });
  fe::RunOptions o;
  o.measure_timings = false;
  r.result = fe::run_closed_loop(c, ctl, o);
  return r;
}

TEST(MpcLoopOmegaConstant, ConfigKeyGivesTheConstantOmegaInEveryProblemOfTheStairsWalk) {
  const fe::ClosedLoopConfig cc = stairs_with_omega("constant");
  const fe::ClosedLoopConfig ct = stairs_with_omega("time_varying");
  ASSERT_EQ(cc.mpc()->omega_mode, OmegaMode::constant);
  ASSERT_EQ(ct.mpc()->omega_mode, OmegaMode::time_varying);
  const OmegaRun c = run(cc);
  const OmegaRun t = run(ct);
  EXPECT_EQ(c.result.summary.omega_mode, "constant");
  EXPECT_EQ(t.result.summary.omega_mode, "time_varying");
  EXPECT_FALSE(c.result.summary.fell);
  EXPECT_FALSE(t.result.summary.fell);
  std::printf(
      "stairs, constant: %ld problems, max |omega_k - omega_0| %.1e, max |omega'_k| %.1e; "
      "time-varying: %ld problems, max |omega_k/omega_0 - 1| %.2f%%, max |omega'_k| %.3f\n",
      c.problems, c.max_omega_error, c.max_omega_dot, t.problems, 100.0 * t.max_relative_departure,
      t.max_omega_dot);
  EXPECT_GT(c.problems, 100);
  // Constant: the very samples of √(g/z_0), no derivative.
  EXPECT_EQ(c.max_omega_error, 0.0);
  EXPECT_EQ(c.max_omega_dot, 0.0);
  // Time-varying: the stairs move ω by more than 5%.
  EXPECT_GT(t.max_relative_departure, 0.05);
  EXPECT_GT(t.max_omega_dot, 0.0);
  // The two walks differ (the DCM columns of the time series), and each mode repeats itself.
  ASSERT_EQ(c.result.timeseries.columns, t.result.timeseries.columns);
  EXPECT_NE(c.result.timeseries.values, t.result.timeseries.values);
  EXPECT_EQ(run(cc).result.timeseries.values, c.result.timeseries.values);
}

}  // namespace
}  // namespace fmpc::mpc
