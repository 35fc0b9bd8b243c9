// `fmpc timing`: the CSV holds exactly what wbc::optimize_step_timing computes for each bound, a
// satisfied bound keeps the plan's durations, NLopt's columns agree, bad input exits with 2, and
// the figure (PNG and SVG) is drawn when /usr/bin/python3 has matplotlib.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/plan_io.hpp"
#include "fmpc/wbc/step_timing.hpp"

namespace fmpc::wbc {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string out, err;
};

CliRun run(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = experiments::run_cli(args, out, err);
  return {code, out.str(), err.str()};
}

std::string plan_file(const std::string& name) {
  return std::string(FMPC_SOURCE_DIR) + "/data/timing/" + name;
}

using Row = std::map<std::string, std::string>;

std::vector<Row> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    Row r;
    std::size_t k = 0;
    for (std::string v; std::getline(ls, v, ',') && k < header.size(); ++k) r[header[k]] = v;
    EXPECT_EQ(k, header.size()) << line;
    rows.push_back(r);
  }
  return rows;
}

class TimingCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("fmpc_timing_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(TimingCli, CsvHoldsTheLibraryResultPerBound) {
  const CliRun r = run({"timing", plan_file("slow_0.4m.yaml"), "--max-knee-bend", "0.3,0.9",
                        "--out", dir_.string(), "--no-plot"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<Row> rows = read_csv(dir_ / "timing.csv");
  ASSERT_EQ(rows.size(), 2u);

  const dynamics::FootstepPlan plan = experiments::load_plan(plan_file("slow_0.4m.yaml"));
  dynamics::IcpPlanner planner(plan,
                               dynamics::IcpPlannerSettings::for_robot(dynamics::atlas_like()));
  TimingSettings s;
  s.knee.max_bend = 0.3;
  const TimingResult direct =
      optimize_step_timing(planner, plan, LegGeometry::from_robot(dynamics::atlas_like()), 0, s);
  ASSERT_EQ(direct.status, TimingStatus::converged);

  Row tight = rows[0];
  EXPECT_EQ(tight["status"], "converged");
  EXPECT_EQ(tight["nlopt_status"], "converged");
  EXPECT_DOUBLE_EQ(std::stod(tight["max_knee_bend"]), 0.3);
  EXPECT_NEAR(std::stod(tight["knee_bend"]), 0.3, 1e-4);
  EXPECT_GT(std::stod(tight["initial_knee_bend"]), 0.7);
  EXPECT_LT(std::stod(tight["max_abs_diff_s"]), 1e-3);
  const char* cols[] = {"T_iniDS", "T_endDS", "T_iniSS", "T_endSS", "T_iniDS_next", "T_endDS_next"};
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(std::stod(tight[cols[k]]), direct.timing[k]) << cols[k];  // shortest round trip
  }
  EXPECT_LT(std::stod(tight["next_transfer"]), 2.0);  // the upcoming transfer got shorter

  Row loose = rows[1];
  EXPECT_EQ(loose["status"], "unchanged");
  EXPECT_EQ(loose["nlopt_status"], "unchanged");
  for (const char* c : cols) EXPECT_EQ(std::stod(loose[c]), 1.25) << c;

  std::ifstream jf(dir_ / "timing.json");
  const nlohmann::json j = nlohmann::json::parse(jf);
  ASSERT_EQ(j["results"].size(), 2u);
  EXPECT_EQ(j["robot"], "atlas_like");
  EXPECT_FALSE(j["results"][0]["loop"]["history"].empty());
  EXPECT_TRUE(j["results"][1]["loop"]["history"].empty());
}

TEST_F(TimingCli, AllStepsGivesOneRowPerTouchdown) {
  const CliRun r = run({"timing", plan_file("slow_0.6m.yaml"), "--max-knee-bend", "0.8", "--out",
                        dir_.string(), "--no-plot", "--step", "all"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<Row> rows = read_csv(dir_ / "timing.csv");
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(rows[i]["step"], std::to_string(i));
  EXPECT_EQ(rows[0]["status"], "converged");
  EXPECT_EQ(rows[1]["status"], "converged");
}

TEST_F(TimingCli, BadInputExitsWithTwo) {
  const std::string plan = plan_file("slow_0.2m.yaml");
  const std::string out = dir_.string();
  EXPECT_EQ(run({"timing", plan, "--out", out}).code, 2);              // no bound
  EXPECT_EQ(run({"timing", plan, "--max-knee-bend", "0.3"}).code, 2);  // no --out
  EXPECT_EQ(run({"timing", plan, "--max-knee-bend", "0.3,abc", "--out", out}).code, 2);
  EXPECT_EQ(run({"timing", plan, "--max-knee-bend", "3.5", "--out", out}).code, 2);
  EXPECT_EQ(run({"timing", plan, "--max-knee-bend", "0.3", "--out", out, "--step", "3"}).code, 2);
  EXPECT_EQ(run({"timing", plan, "--max-knee-bend", "0.3", "--out", out, "--solver", "x"}).code, 2);
  const CliRun missing =
      run({"timing", "no_such_plan.yaml", "--max-knee-bend", "0.3", "--out", out});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no_such_plan.yaml"), std::string::npos) << missing.err;
  EXPECT_EQ(run({"timing", "--help"}).code, 0);
}

TEST_F(TimingCli, DrawsTheFigure) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const CliRun r = run({"timing", plan_file("slow_0.2m.yaml"), plan_file("slow_0.6m.yaml"),
                        "--max-knee-bend", "0.2,0.6,1.0", "--out", dir_.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(fs::file_size(dir_ / "timing.png"), 1000u);
  EXPECT_GT(fs::file_size(dir_ / "timing.svg"), 1000u);
}

}  // namespace
}  // namespace fmpc::wbc
