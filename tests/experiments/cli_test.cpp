// The fmpc command line: exit codes, --help on every subcommand, solve and bench output.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/demo.hpp"
#include "fmpc/experiments/qp_bench.hpp"
#include "support/cli_run.hpp"
#include "support/files.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

using fmpc_test::CliRun;
using fmpc_test::run_fmpc;

using fmpc_test::TempDir;

// HS21 from the Maros-Meszaros set, written out here: min 0.01 x1² + x2² - 100 s.t.
// 10 x1 - x2 >= 10, 2 <= x1 <= 50, -50 <= x2 <= 50. Optimum x = (2, 0), objective -99.96
// (the RHS on the objective row is minus the constant -100).
const char* kHs21 =
    "NAME          HS21\n"
    "ROWS\n"
    " N  OBJ\n"
    " G  C1\n"
    "COLUMNS\n"
    "    X1        C1        10.0\n"
    "    X2        C1        -1.0\n"
    "RHS\n"
    "    RHS       OBJ       100.0\n"
    "    RHS       C1        10.0\n"
    "BOUNDS\n"
    " LO BND       X1        2.0\n"
    " UP BND       X1        50.0\n"
    " LO BND       X2        -50.0\n"
    " UP BND       X2        50.0\n"
    "QUADOBJ\n"
    "    X1        X1        0.02\n"
    "    X2        X2        2.0\n"
    "ENDATA\n";

TEST(Cli, NoArgumentsIsAUsageError) {
  const CliRun r = run_fmpc({});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("usage"), std::string::npos);
}

TEST(Cli, UnknownCommandIsAUsageError) {
  const CliRun r = run_fmpc({"frobnicate"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown command"), std::string::npos);
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--help"},
                                               {"solve", "--help"},
                                               {"bench", "--help"},
                                               {"bench", "qp", "--help"},
                                               {"demo", "--help"}}) {
    const CliRun r = run_fmpc(args);
    EXPECT_EQ(r.code, 0) << args[0];
    EXPECT_NE(r.out.find("usage"), std::string::npos) << args[0];
  }
}

TEST(Cli, SolveUnknownOptionIsAUsageError) {
  const CliRun r = run_fmpc({"solve", "x.qps", "--no-such-option"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown option --no-such-option"), std::string::npos);
}

TEST(Cli, SolveMissingFileExitsWithTwo) {
  const CliRun r = run_fmpc({"solve", "/nonexistent/problem.qps"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/nonexistent/problem.qps"), std::string::npos);
}

TEST(Cli, SolveMalformedFileNamesTheLine) {
  TempDir dir;
  const std::string f =
      dir.file("bad.qps", "NAME BAD\nROWS\n N OBJ\nCOLUMNS\n    X1 OBJ notanumber\nENDATA\n");
  const CliRun r = run_fmpc({"solve", f});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.qps:5"), std::string::npos) << r.err;
}

TEST(Cli, SolveJsonHasTheDocumentedKeysAndTheKnownOptimum) {
  TempDir dir;
  const std::string f = dir.file("hs21.qps", kHs21);
  const std::string sol = dir.sub("x.json");
  for (const char* solver : {"ipm", "ipopt", "active-set"}) {
    const CliRun r = run_fmpc({"solve", f, "--json", "--solver", solver, "--solution", sol});
    ASSERT_EQ(r.code, 0) << solver << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    for (const char* key :
         {"status", "objective", "iterations", "solve_time_s", "primal_residual", "dual_residual"})
      EXPECT_TRUE(j.contains(key)) << solver << " lacks " << key;
    EXPECT_EQ(j["status"], "solved") << solver;
    EXPECT_NEAR(j["objective"].get<double>(), -99.96, 1e-6) << solver;
    std::ifstream in(sol);
    const nlohmann::json x = nlohmann::json::parse(in);
    ASSERT_EQ(x.size(), 2u);
    EXPECT_NEAR(x[0].get<double>(), 2.0, 1e-5) << solver;
    EXPECT_NEAR(x[1].get<double>(), 0.0, 1e-5) << solver;
  }
}

TEST(Cli, SolveInfeasibleProblemRunsAndReportsTheStatus) {
  TempDir dir;
  // x >= 2 and x <= 1 through two rows.
  const std::string f =
      dir.file("inf.qps",
               "NAME INF\nROWS\n N OBJ\n G C1\n L C2\nCOLUMNS\n"
               "    X1 OBJ 1.0 C1 1.0\n    X1 C2 1.0\nRHS\n    RHS C1 2.0 C2 1.0\n"
               "ENDATA\n");
  const CliRun r = run_fmpc({"solve", f, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "primal_infeasible");
}

TEST(Cli, DemoSolversAgree) {
  const CliRun r = run_fmpc({"demo", "--solvers-only"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("all solvers agree"), std::string::npos) << r.out;
}

// `fmpc bench mpc` reads its options as every bench command does: a usage error exits with 2,
// and so does a --json file it cannot write (found after the run).
TEST(Cli, BenchMpcUsageErrorsExitWithTwo) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"bench", "mpc", "extra"},
                                               {"bench", "mpc", "--steps", "0"},
                                               {"bench", "mpc", "--node-limit", "0"},
                                               {"bench", "mpc", "--peer", "gurobi"},
                                               {"bench", "mpc", "--no-such-option"}}) {
    const CliRun r = run_fmpc(args);
    EXPECT_EQ(r.code, 2) << args[2] << ": " << r.err;
    EXPECT_NE(r.err.find("(see fmpc bench --help)"), std::string::npos) << r.err;
  }
  const CliRun r = run_fmpc({"bench", "mpc", "--steps", "1", "--json", "/nonexistent/dir/b.json"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("fmpc bench mpc: cannot write /nonexistent/dir/b.json"), std::string::npos)
      << r.err;
}

// The JSON of `fmpc bench mpc` has the keys docs/mpc.md documents, one row per solver over the
// same problems, and its order statistics in order.
TEST(Cli, BenchMpcJsonHasTheDocumentedKeys) {
  TempDir dir;
  const std::string file = dir.sub("bench.json");
  const CliRun r = run_fmpc({"bench", "mpc", "--steps", "1", "--json", file});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(fmpc_test::read_text(file));
  EXPECT_EQ(j.at("benchmark"), "mpc");
  const nlohmann::json& rows = j.at("results");
  ASSERT_EQ(rows.size(), 3u);
  const nlohmann::json& bnb = rows[0];
  EXPECT_EQ(bnb.at("solver"), "bnb");
  EXPECT_EQ(rows[1].at("solver"), "bnb_cold");
  EXPECT_EQ(rows[2].at("solver"), "bnb_nominal");
  for (const char* key : {"steps",
                          "ticks",
                          "median_s",
                          "p90_s",
                          "max_s",
                          "max_gap",
                          "median_nodes",
                          "optimal",
                          "median_tick_s",
                          "max_tick_s",
                          "tick_median_s",
                          "tick_p99_s",
                          "tick_max_s",
                          "tick_cpu_median_s",
                          "tick_cpu_p99_s",
                          "tick_cpu_max_s",
                          "build_cache_hits",
                          "build_cache_misses",
                          "max_step_adjustment_m",
                          "fell",
                          "warm_start"})
    EXPECT_TRUE(bnb.contains(key)) << key;
  EXPECT_EQ(bnb.at("steps"), 1);
  EXPECT_GT(bnb.at("ticks").get<long>(), 0);
  for (const nlohmann::json& row : rows) {
    EXPECT_EQ(row.at("ticks"), bnb.at("ticks")) << row.at("solver");
    EXPECT_LE(row.at("optimal").get<long>(), row.at("ticks").get<long>());
    EXPECT_LE(row.at("median_s").get<double>(), row.at("p90_s").get<double>());
    EXPECT_LE(row.at("p90_s").get<double>(), row.at("max_s").get<double>());
  }
  for (const char* prefix : {"tick_", "tick_cpu_"}) {
    const std::string p = prefix;
    EXPECT_LE(bnb.at(p + "median_s").get<double>(), bnb.at(p + "p99_s").get<double>()) << p;
    EXPECT_LE(bnb.at(p + "p99_s").get<double>(), bnb.at(p + "max_s").get<double>()) << p;
  }
}

TEST(QpBench, ShiftedGeomeanMatchesTheClosedForm) {
  // exp(mean(log(t + 10))) - 10 for t = {0, 90}: sqrt(10 * 100) - 10.
  EXPECT_NEAR(shifted_geomean({0.0, 90.0}, 10.0), std::sqrt(1000.0) - 10.0, 1e-12);
  EXPECT_NEAR(shifted_geomean({3.0, 3.0, 3.0}, 10.0), 3.0, 1e-12);
}

TEST(QpBench, ProblemNameDropsFoldersExtensionAndGz) {
  EXPECT_EQ(problem_name("/a/b/AUG2D.QPS"), "AUG2D");
  EXPECT_EQ(problem_name("x/CONT-050.qps.gz"), "CONT-050");
  EXPECT_EQ(problem_name("foo.cbf.gz"), "foo");
}

TEST(QpBench, ReferenceCsvErrorsNameTheLine) {
  TempDir dir;
  const std::string f = dir.file("reference.csv", "problem,optimal_objective\nA,1.5\nB,oops\n");
  try {
    read_reference_csv(f);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("reference.csv:3"), std::string::npos) << e.what();
  }
  const std::string g = dir.file("ok.csv", "problem,optimal_objective\nA,1.5\nB,-2e3\n");
  const auto refs = read_reference_csv(g);
  ASSERT_EQ(refs.size(), 2u);
  EXPECT_EQ(refs.at("B"), -2000.0);
}

TEST(QpBench, AcceptanceChecksObjectiveAndFeasibilityItself) {
  const miqp::Problem p = demo_infeasible_qp();  // rows: -x1 - x2 <= -2, x1 + x2 <= 1
  miqp::Result r;
  r.status = miqp::Status::solved;
  r.x = Eigen::Vector2d(0.5, 0.5);  // satisfies row 2 only: violation 1 / (1 + 2)
  const double ref = 0.25;
  const Acceptance a = accept(p, r, &ref);
  EXPECT_TRUE(a.objective_ok);
  EXPECT_FALSE(a.feasible);
  EXPECT_NEAR(a.violation, 1.0 / 3.0, 1e-12);
  EXPECT_FALSE(a.success);
}

TEST(QpBench, SuiteRunCountsSuccessesWithTheSameRuleForEverySolver) {
  TempDir dir;
  dir.file("HS21.QPS", kHs21);
  dir.file("reference.csv", "problem,optimal_objective\nHS21,-99.96\n");
  QpBenchOptions o;
  o.suite_dir = dir.path().string();
  o.solvers = {ConvexSolver::ipm, ConvexSolver::ipopt};
  o.time_limit_s = 30.0;
  std::ostringstream log;
  const QpBenchReport rep = run_qp_bench(o, log);
  ASSERT_EQ(rep.rows.size(), 2u);
  for (const BenchRow& row : rep.rows) EXPECT_TRUE(row.success) << row.solver << " " << row.status;
  ASSERT_EQ(rep.summary.size(), 2u);
  EXPECT_EQ(rep.summary[0].second.solved, 1);
}

}  // namespace
}  // namespace fmpc::experiments
