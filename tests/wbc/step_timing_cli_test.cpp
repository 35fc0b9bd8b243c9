// `fmpc timing`: the CSV holds exactly what wbc::optimize_step_timing computes for each bound, a
// satisfied bound keeps the plan's durations, NLopt's columns agree, bad input exits with 2, and
// the figure (PNG and SVG) is drawn when /usr/bin/python3 has matplotlib.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/plan_io.hpp"
#include "fmpc/mpc/reference_com.hpp"
#include "fmpc/wbc/step_timing.hpp"
#include "support/cli_run.hpp"

namespace fmpc::wbc {
namespace {

namespace fs = std::filesystem;

using fmpc_test::CliRun;
using fmpc_test::run_fmpc;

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
  const CliRun r = run_fmpc({"timing", plan_file("slow_0.4m.yaml"), "--max-knee-bend", "0.3,0.9",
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
  const CliRun r = run_fmpc({"timing", plan_file("slow_0.6m.yaml"), "--max-knee-bend", "0.8",
                             "--out", dir_.string(), "--no-plot", "--step", "all"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<Row> rows = read_csv(dir_ / "timing.csv");
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(rows[i]["step"], std::to_string(i));
  EXPECT_EQ(rows[0]["status"], "converged");
  EXPECT_EQ(rows[1]["status"], "converged");
}

// Index rows of touchdowns.csv by "plan,bound,step".
std::map<std::string, Row> by_touchdown(const std::vector<Row>& rows) {
  std::map<std::string, Row> m;
  for (const Row& r : rows) m[r.at("plan") + "," + r.at("max_knee_bend") + "," + r.at("step")] = r;
  return m;
}

TEST_F(TimingCli, GeometryFilesHoldTheRegionsOfEveryTouchdown) {
  const std::string flat = plan_file("slow_0.6m.yaml"),
                    stairs = plan_file("slow_stairs_0.15m.yaml");
  const CliRun r = run_fmpc({"timing", flat, stairs, "--max-knee-bend", "1.0", "--step", "all",
                             "--geometry", "--out", dir_.string(), "--no-plot"});
  ASSERT_EQ(r.code, 0) << r.err;
  const LegGeometry leg = LegGeometry::from_robot(dynamics::atlas_like());
  KneeBounds knee{1.0, 0.0};
  std::map<std::string, dynamics::FootstepPlan> plans{{flat, experiments::load_plan(flat)},
                                                      {stairs, experiments::load_plan(stairs)}};
  auto region = [&](const Row& row) {
    return touchdown_region(leg, knee, plans.at(row.at("plan")),
                            static_cast<std::size_t>(std::stoul(row.at("step"))));
  };
  // touchdowns.csv: one row per touchdown; a converged one ends on the bound, with its CoM on
  // the region's edge; the stair touchdowns have the ankles at different heights.
  const std::vector<Row> tds = read_csv(dir_ / "touchdowns.csv");
  ASSERT_EQ(tds.size(), 3u + 7u);
  int stair_rows = 0, converged = 0;
  for (const Row& row : tds) {
    const FeasibilityRegion g = region(row);
    EXPECT_NEAR(std::stod(row.at("trail_z")), g.trail_height, 1e-12);
    EXPECT_NEAR(std::stod(row.at("lead_z")), g.lead_height, 1e-12);
    stair_rows += g.trail_height != g.lead_height;
    const Eigen::Vector2d com(std::stod(row.at("com_x")), std::stod(row.at("com_y")));
    EXPECT_NEAR(std::stod(row.at("knee_bend")), g.required_knee_bend(leg, com), 1e-12);
    if (row.at("status") == "converged") {
      ++converged;
      EXPECT_NEAR(std::stod(row.at("knee_bend")), 1.0, 2e-4);
      EXPECT_NEAR(g.required_adjustment(com), 0.0, 1e-5);
      EXPECT_GT(std::stod(row.at("initial_knee_bend")), 1.05);
    }
  }
  EXPECT_EQ(stair_rows, 4);  // two up, two down
  EXPECT_GE(converged, 4);   // both flat touchdowns before the last and both stairs up
  // regions.csv: every interval end is an edge of the region recomputed from the plan.
  const std::vector<Row> reg = read_csv(dir_ / "regions.csv");
  ASSERT_GT(reg.size(), 1000u);
  const std::map<std::string, Row> td = by_touchdown(tds);
  for (std::size_t k = 0; k < reg.size(); k += 37) {
    const Row& row = reg[k];
    const FeasibilityRegion g = region(row);
    const double v = std::stod(row.at("v"));
    const double lo = std::stod(row.at("lower")), hi = std::stod(row.at("upper"));
    const Eigen::Vector2d base = g.midpoint() + v * g.normal;
    EXPECT_NEAR((base + lo * g.axis -
                 Eigen::Vector2d(std::stod(row.at("lower_x")), std::stod(row.at("lower_y"))))
                    .norm(),
                0.0, 1e-12);
    EXPECT_TRUE(g.contains(base + (0.5 * (lo + hi)) * g.axis));
    EXPECT_FALSE(g.contains(base + (lo - 1e-6) * g.axis));
    EXPECT_FALSE(g.contains(base + (hi + 1e-6) * g.axis));
    if (g.trail_height == g.lead_height) {  // the straight edges of 4.9 cut by the l_max disks
      const double disk = std::sqrt(g.max_length * g.max_length - v * v) - 0.5 * g.distance;
      EXPECT_NEAR(lo, std::max(-g.half_width, -disk), 1e-12);
      EXPECT_NEAR(hi, std::min(g.half_width, disk), 1e-12);
    }
  }
  // sections.csv: at hip_high one leg is exactly l_max long and neither longer; at hip_low both
  // are at least l_min and one is exactly l_min (or the hip is at the higher ankle's height).
  const std::vector<Row> sec = read_csv(dir_ / "sections.csv");
  ASSERT_GT(sec.size(), 100u);
  for (std::size_t k = 0; k < sec.size(); k += 11) {
    const Row& row = sec[k];
    const FeasibilityRegion g = region(row);
    const double v = std::stod(row.at("v")), u = std::stod(row.at("u"));
    auto legs = [&](double h) {
      const double dt = u + 0.5 * g.distance, dl = u - 0.5 * g.distance;
      return std::pair{std::sqrt(dt * dt + v * v + std::pow(h - g.trail_height, 2)),
                       std::sqrt(dl * dl + v * v + std::pow(h - g.lead_height, 2))};
    };
    const auto [th, lh] = legs(std::stod(row.at("hip_high")));
    EXPECT_NEAR(std::max(th, lh), g.max_length, 1e-9);
    const double low = std::stod(row.at("hip_low"));
    const auto [tl, ll] = legs(low);
    EXPECT_GE(std::min(tl, ll), g.min_length - 1e-9);
    EXPECT_TRUE(std::abs(std::min(tl, ll) - g.min_length) < 1e-9 ||
                std::abs(low - std::max(g.trail_height, g.lead_height)) < 1e-12);
  }
}

TEST_F(TimingCli, WrittenPlansReproduceTheAdjustedTiming) {
  const std::string plan = plan_file("slow_stairs_0.15m.yaml");
  const CliRun r = run_fmpc({"timing", plan, "--max-knee-bend", "1.0", "--step", "all",
                             "--write-plans", "--out", dir_.string(), "--no-plot"});
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path written = dir_ / "plans" / "slow_stairs_0.15m_knee1.yaml";
  ASSERT_TRUE(fs::exists(written)) << r.out;
  const dynamics::IcpPlanner p(experiments::load_plan(written.string()),
                               dynamics::IcpPlannerSettings::for_robot(dynamics::atlas_like()));
  const Eigen::VectorXd T = extended_timing(p);
  const char* cols[] = {"T_iniDS", "T_endDS", "T_iniSS", "T_endSS", "T_iniDS_next", "T_endDS_next"};
  const std::vector<Row> rows = read_csv(dir_ / "timing.csv");
  ASSERT_EQ(rows.size(), 7u);
  // The last row holds the final timing of every entry it moved; earlier rows' next transfers
  // are frozen by the following touchdown, so each row's own transfer and swing are final.
  for (const Row& row : rows) {
    const int i = std::stoi(row.at("step"));
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(std::stod(row.at(cols[k])), T[4 * i + k], 1e-12);
  }
  std::ifstream jf(dir_ / "timing.json");
  const nlohmann::json j = nlohmann::json::parse(jf);
  ASSERT_EQ(j["written_plans"].size(), 1u);
  EXPECT_GT(j["written_plans"][0]["nominal_knee_bends"][0].get<double>(), 1.05);
  EXPECT_NEAR(j["written_plans"][0]["adjusted_knee_bends"][0].get<double>(), 1.0, 2e-4);
}

// --reference mpc: the touchdowns are shaped on the MPC's reference CoM, so on the written plan
// that reference (rebuilt here from the file) needs the bound, while the ICP planner's CoM on the
// same durations lands elsewhere; NLopt agrees with the loop.
TEST_F(TimingCli, MpcReferenceShapesTheMpcsTouchdownCom) {
  const std::string plan = plan_file("slow_0.6m.yaml");
  const CliRun r =
      run_fmpc({"timing", plan, "--max-knee-bend", "0.6", "--step", "all", "--reference", "mpc",
                "--write-plans", "--out", dir_.string(), "--no-plot"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Row> rows = read_csv(dir_ / "timing.csv");
  ASSERT_EQ(rows.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(rows[i].at("status"), "converged");
    EXPECT_EQ(rows[i].at("nlopt_status"), "converged");
    EXPECT_NEAR(std::stod(rows[i].at("knee_bend")), 0.6, 1e-6);
    EXPECT_NEAR(std::stod(rows[i].at("nlopt_knee_bend")), 0.6, 1e-6);
  }
  const fs::path written = dir_ / "plans" / "slow_0.6m_mpc_knee0.6.yaml";
  ASSERT_TRUE(fs::exists(written)) << r.out;
  const dynamics::FootstepPlan p = experiments::load_plan(written.string());
  const dynamics::RobotDescription robot = dynamics::atlas_like();
  const LegGeometry leg = LegGeometry::from_robot(robot);
  const mpc::ReferenceCom ref(p, robot);
  const dynamics::IcpPlanner icp(p, dynamics::IcpPlannerSettings::for_robot(robot));
  for (std::size_t i = 0; i < 2; ++i) {
    const FeasibilityRegion region = touchdown_region(leg, KneeBounds{0.6, 0.0}, p, i);
    EXPECT_NEAR(region.required_knee_bend(leg, ref.com(mpc::touchdown_time(p, i))), 0.6, 1e-3);
    // The heel/toe plan on these durations moves the CoM much further (0.48 rad).
    EXPECT_GT(std::abs(region.required_knee_bend(leg, touchdown_com(icp, i)) - 0.6), 0.1);
  }
  EXPECT_EQ(run_fmpc({"timing", plan, "--max-knee-bend", "0.6", "--reference", "zmp", "--out",
                      dir_.string()})
                .code,
            2);
}

TEST_F(TimingCli, LoopWritesTheClosedLoopKneeBend) {
  const std::string sims = std::string(FMPC_SOURCE_DIR) + "/data/sims/";
  const CliRun r = run_fmpc(
      {"timing", plan_file("slow_0.6m.yaml"), "--max-knee-bend", "0.6", "--loop",
       sims + "atlas_icp_timing_0.6m_nominal.yaml," + sims + "atlas_icp_timing_0.6m_adjusted.yaml",
       "--out", dir_.string(), "--no-plot"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Row> td = read_csv(dir_ / "loop_touchdowns.csv");
  ASSERT_EQ(td.size(), 6u);  // three touchdowns per run
  // Nominal: every touchdown needs more than 1.3 rad; adjusted: the first two the bound (the
  // last one reaches 0.90 rad in the optimization, docs/step_timing.md).
  for (int k = 0; k < 3; ++k) EXPECT_GT(std::stod(td[k].at("knee_bend")), 1.3);
  EXPECT_NEAR(std::stod(td[3].at("knee_bend")), 0.6, 0.02);
  EXPECT_NEAR(std::stod(td[4].at("knee_bend")), 0.6, 0.02);
  // The adjusted touchdowns come earlier (shorter transfers).
  EXPECT_LT(std::stod(td[4].at("t")), std::stod(td[1].at("t")) - 1.0);
  std::ifstream jf(dir_ / "loop.json");
  const nlohmann::json j = nlohmann::json::parse(jf);
  ASSERT_EQ(j.size(), 2u);
  for (const auto& run : j) EXPECT_FALSE(run["fell"].get<bool>());
  EXPECT_EQ(run_fmpc({"timing", plan_file("slow_0.6m.yaml"), "--max-knee-bend", "0.6", "--loop",
                      "no_such.yaml", "--out", dir_.string(), "--no-plot"})
                .code,
            2);
}

TEST_F(TimingCli, BadInputExitsWithTwo) {
  const std::string plan = plan_file("slow_0.2m.yaml");
  const std::string out = dir_.string();
  EXPECT_EQ(run_fmpc({"timing", plan, "--out", out}).code, 2);              // no bound
  EXPECT_EQ(run_fmpc({"timing", plan, "--max-knee-bend", "0.3"}).code, 2);  // no --out
  EXPECT_EQ(run_fmpc({"timing", plan, "--max-knee-bend", "0.3,abc", "--out", out}).code, 2);
  EXPECT_EQ(run_fmpc({"timing", plan, "--max-knee-bend", "3.5", "--out", out}).code, 2);
  EXPECT_EQ(run_fmpc({"timing", plan, "--max-knee-bend", "0.3", "--out", out, "--step", "3"}).code,
            2);
  EXPECT_EQ(
      run_fmpc({"timing", plan, "--max-knee-bend", "0.3", "--out", out, "--solver", "x"}).code, 2);
  const CliRun missing =
      run_fmpc({"timing", "no_such_plan.yaml", "--max-knee-bend", "0.3", "--out", out});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no_such_plan.yaml"), std::string::npos) << missing.err;
  EXPECT_EQ(run_fmpc({"timing", "--help"}).code, 0);
}

TEST_F(TimingCli, DrawsTheFigure) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const CliRun r = run_fmpc({"timing", plan_file("slow_0.2m.yaml"), plan_file("slow_0.6m.yaml"),
                             "--max-knee-bend", "0.2,0.6,1.0", "--out", dir_.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(fs::file_size(dir_ / "timing.png"), 1000u);
  EXPECT_GT(fs::file_size(dir_ / "timing.svg"), 1000u);
}

}  // namespace
}  // namespace fmpc::wbc
