// fmpc bench miqp helpers: the CBLIB-style reference reader (header lookup, certified over
// reference objective), the acceptance rule, the summary (shift 1 s, failures at the limit),
// and a small generated suite run end to end with its JSON shape.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fmpc/experiments/footstep_miqcp.hpp"
#include "fmpc/experiments/mip_bench.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

TEST(MipBench, ReferenceCsvColumnsByName) {
  const fs::path dir =
      fs::temp_directory_path() / ("fmpc_mip_bench_ref_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "reference.csv");
    f << "instance,variables,integers,constraints,sense,reference_objective,solvers_optimal,"
         "relative_spread,solvers,cblib_certified_objective,trusted,match_tolerance,trusted,"
         "match_tolerance\n"
      << "a,10,2,5,MIN,1.5,3,0,X Y,1.25,yes,2e-05,yes,2e-05\n"
      << "b,20,4,7,MIN,,0,,,,no,1e-05,no,1e-05\n"
      << "c,30,1,1,MIN,-7,1,0,Z,,no,0.001,no,0.001\n";
  }
  const auto refs = read_mip_reference_csv((dir / "reference.csv").string());
  ASSERT_EQ(refs.size(), 3u);
  EXPECT_EQ(refs.at("a").variables, 10);
  EXPECT_EQ(*refs.at("a").objective(), 1.25);  // certified wins
  EXPECT_TRUE(refs.at("a").trusted);
  EXPECT_EQ(refs.at("a").match_tolerance, 2e-5);
  EXPECT_FALSE(refs.at("b").objective().has_value());
  EXPECT_FALSE(refs.at("b").trusted);
  EXPECT_EQ(*refs.at("c").objective(), -7.0);
  {
    std::ofstream f(dir / "reference.csv");
    f << "instance,reference_objective\nx,abc\n";
  }
  EXPECT_THROW(read_mip_reference_csv((dir / "reference.csv").string()), std::runtime_error);
  fs::remove_all(dir);
}

TEST(MipBench, SummaryChargesFailuresAtTheLimitWithShiftOne) {
  std::vector<MipBenchRow> rows(4);
  const double times[4] = {0.002, 0.5, 3.0, 80.0};
  const bool ok[4] = {true, true, false, true};
  for (int i = 0; i < 4; ++i) {
    rows[i].solver = "bnb";
    rows[i].time_s = times[i];
    rows[i].success = ok[i];
  }
  rows.push_back(rows[0]);
  rows.back().solver = "bonmin";
  const MipBenchSummary s = summarize_mip(rows, "bnb", 60.0);
  EXPECT_EQ(s.total, 4);
  EXPECT_EQ(s.solved, 3);
  // Charged: 0.002, 0.5, 60 (failure), 60 (over the limit).
  const double expect =
      std::exp((std::log(1.002) + std::log(1.5) + std::log(61.0) + std::log(61.0)) / 4.0) - 1.0;
  EXPECT_NEAR(s.shifted_geomean_s, expect, 1e-12);
  EXPECT_NEAR(s.median_time_s, 0.5 * (0.5 + 60.0), 1e-12);
}

TEST(MipBench, AcceptanceNeedsOptimalityAndAMatchingObjective) {
  FootstepMiqcpSpec spec;
  spec.limits = escher_reach_limits();
  const FootstepMiqcp f = make_footstep_miqcp(spec, 21, "t");
  const EnumerationResult ref = enumerate_segments(f, f.qp);  // as the generator does
  const MipBenchRow good = run_mip_solver(f.conic, MipSolver::bnb, 60.0, ref.objective, 1e-5);
  EXPECT_TRUE(good.success) << good.status;
  EXPECT_EQ(good.status, "optimal");
  EXPECT_GT(good.nodes, 0);
  // A wrong reference (off by 1 %) must not count as solved.
  const MipBenchRow wrong =
      run_mip_solver(f.conic, MipSolver::bnb, 60.0, ref.objective * 1.01 + 1e-3, 1e-5);
  EXPECT_FALSE(wrong.success);
}

TEST(MipBench, GeneratedSuiteEndToEndWithBothSolvers) {
  const fs::path dir =
      fs::temp_directory_path() / ("fmpc_mip_bench_suite_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  FootstepGenOptions g;
  g.out_dir = dir.string();
  g.count = 2;
  g.seed = 8;
  g.spec.limits = escher_reach_limits();
  std::ostringstream log;
  generate_footstep_suite(g, log);
  MipBenchOptions o;
  o.suite_dir = dir.string();
  o.solvers = {MipSolver::bnb, MipSolver::bonmin};
  o.time_limit_s = 60.0;
  o.trusted_only = true;
  const MipBenchReport rep = run_mip_bench(o, log);
  ASSERT_EQ(rep.rows.size(), 4u);
  for (const MipBenchRow& r : rep.rows) EXPECT_TRUE(r.success) << r.name << " " << r.solver;
  const nlohmann::json j = mip_report_json(rep, o);
  EXPECT_EQ(j["summary"]["bnb"]["solved"], 2);
  EXPECT_EQ(j["summary"]["bonmin"]["total"], 2);
  ASSERT_EQ(j["problems"].size(), 4u);
  for (const char* key : {"name", "solver", "status", "objective", "reference", "time_s", "nodes",
                          "gap", "best_bound", "success"})
    EXPECT_TRUE(j["problems"][0].contains(key)) << key;
  o.max_vars = 5;  // smaller than every instance
  EXPECT_TRUE(run_mip_bench(o, log).rows.empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fmpc::experiments
