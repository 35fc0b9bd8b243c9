// `fmpc bench wbc` on a few ticks: the JSON has every field the issue lists, the counts add up,
// the interior point and Ipopt reach the active set's optimum on the same QPs (1e-6 relative),
// and the replayed and rerun ticks reproduce the recorded torques. Times are not checked.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fmpc/experiments/cli.hpp"

namespace fmpc::experiments {
namespace {

TEST(BenchWbc, FewTicksWriteTheFieldsAndThePeersAgree) {
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() /
      ("fmpc_bench_wbc_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       ".json");
  std::ostringstream log, err;
  const int code = run_cli({"bench", "wbc", "--ticks", "40", "--reps", "1", "--ipm-every", "4",
                            "--ipopt-every", "20", "--json", out.string()},
                           log, err);
  ASSERT_EQ(code, 0) << err.str();
  std::ifstream f(out);
  ASSERT_TRUE(f.good());
  const nlohmann::json j = nlohmann::json::parse(f);
  std::filesystem::remove(out);
  for (const char* key :
       {"qp_median_s", "qp_p99_s", "qp_max_s", "ipm_median_s", "ipopt_median_s", "tick_median_s",
        "tick_p99_s", "real_time_factor", "real_time_factor_cpu", "max_objective_rel_diff"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    ASSERT_TRUE(j[key].is_number()) << key << " = " << j[key];
    EXPECT_GE(j[key].get<double>(), 0.0) << key;
  }
  EXPECT_EQ(j["ticks"], 40);
  EXPECT_FALSE(j["fell"].get<bool>());
  EXPECT_EQ(j["qp_solves"], 40);  // one QP per tick, one replay
  EXPECT_EQ(j["qp_failed"], 0);
  EXPECT_EQ(j["ipm_solves"], 10);  // ticks 0, 4, ..., 36
  EXPECT_EQ(j["ipm_solved"], 10);
  EXPECT_EQ(j["ipopt_solves"], 2);  // ticks 0 and 20
  EXPECT_EQ(j["ipopt_solved"], 2);
  EXPECT_LT(j["ipm_max_objective_rel_diff"].get<double>(), 1e-6);
  EXPECT_LT(j["ipopt_max_objective_rel_diff"].get<double>(), 1e-6);
  EXPECT_LE(j["max_objective_rel_diff"].get<double>(), 1e-6);
  EXPECT_TRUE(j["replay_identical"].get<bool>());
  EXPECT_TRUE(j["loop_identical"].get<bool>());
  EXPECT_EQ(j["scenario"]["nv"], 36);
  EXPECT_TRUE(j["scenario"]["straight_legs"].get<bool>());
}

TEST(BenchWbc, BadOptionsAreUsageErrors) {
  std::ostringstream log, err;
  EXPECT_EQ(run_cli({"bench", "wbc", "--ticks", "0"}, log, err), 2);
  EXPECT_EQ(run_cli({"bench", "wbc", "--reps", "-1"}, log, err), 2);
  EXPECT_EQ(run_cli({"bench", "wbc", "extra"}, log, err), 2);
}

}  // namespace
}  // namespace fmpc::experiments
