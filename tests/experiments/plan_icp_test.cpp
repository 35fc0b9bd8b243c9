// `fmpc plan-icp`: the CSV it writes is the ICP planner's reference sampled exactly, its CMP
// column is xi - xi'/omega (3.3) of the CSV's own columns, bad input exits with 2, and the
// figure (PNG and SVG) is drawn when /usr/bin/python3 has matplotlib.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/plan_io.hpp"
#include "support/cli_run.hpp"

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;
namespace fs = std::filesystem;

using fmpc_test::CliRun;
using fmpc_test::run_fmpc;

class PlanIcp : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("fmpc_plan_icp_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string out() const { return dir_.string(); }
  std::string write(const std::string& name, const std::string& text) const {
    fs::create_directories(dir_.parent_path() / (dir_.filename().string() + "_in"));
    const fs::path p = dir_.parent_path() / (dir_.filename().string() + "_in") / name;
    std::ofstream(p) << text;
    inputs_.push_back(p.parent_path());
    return p.string();
  }
  ~PlanIcp() override {
    for (const fs::path& p : inputs_) fs::remove_all(p);
  }
  fs::path dir_;
  mutable std::vector<fs::path> inputs_;
};

std::string plan_file(const std::string& name) {
  return std::string(FMPC_SOURCE_DIR) + "/data/plans/" + name;
}

// A numeric CSV: header names -> columns.
struct Csv {
  std::vector<std::string> header;
  std::map<std::string, std::vector<double>> col;
  std::size_t rows() const { return col.empty() ? 0 : col.begin()->second.size(); }
};

Csv read_csv(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  Csv csv;
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) csv.header.push_back(h);
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::size_t i = 0;
    for (std::string cell; std::getline(ls, cell, ','); ++i) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      csv.col[csv.header.at(i)].push_back(*end == '\0' && !cell.empty() ? v : NAN);
    }
  }
  return csv;
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST_F(PlanIcp, HelpExitsZero) {
  const CliRun r = run_fmpc({"plan-icp", "--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("usage: fmpc plan-icp PLAN.yaml --out DIR"), std::string::npos);
  EXPECT_NE(run_fmpc({"--help"}).out.find("plan-icp"), std::string::npos);
}

TEST_F(PlanIcp, ReferenceColumnsAreThePlannerSampledDirectly) {
  for (const std::string name : {"straight_4x0.2m.yaml", "turning_8x0.2rad.yaml"}) {
    SCOPED_TRACE(name);
    fs::remove_all(dir_);
    const CliRun r = run_fmpc({"plan-icp", plan_file(name), "--out", out(), "--robot", "atlas",
                               "--dt", "0.02", "--no-plot"});
    ASSERT_EQ(r.code, 0) << r.err;
    const fd::IcpPlanner planner(load_plan(plan_file(name)),
                                 fd::IcpPlannerSettings::for_robot(fd::atlas_like()));
    const Csv csv = read_csv(dir_ / "icp_reference.csv");
    EXPECT_EQ(csv.header, (std::vector<std::string>{"t", "icp_x", "icp_y", "icp_vx", "icp_vy",
                                                    "cmp_x", "cmp_y", "com_x", "com_y"}));
    // Samples every dt from 0 through the end of the plan.
    ASSERT_EQ(csv.rows(), static_cast<std::size_t>(std::lround(planner.duration() / 0.02)) + 1);
    EXPECT_NEAR(csv.col.at("t").back(), planner.duration(), 1e-12);
    for (std::size_t k = 0; k < csv.rows(); ++k) {
      const double t = csv.col.at("t")[k];
      EXPECT_NEAR(t, 0.02 * static_cast<double>(k), 1e-12);
      const fd::IcpSample s = planner.sample(t);
      // Shortest round-trip decimal text: the values read back exactly.
      EXPECT_EQ(csv.col.at("icp_x")[k], s.dcm.x()) << t;
      EXPECT_EQ(csv.col.at("icp_y")[k], s.dcm.y()) << t;
      EXPECT_EQ(csv.col.at("icp_vx")[k], s.dcm_velocity.x()) << t;
      EXPECT_EQ(csv.col.at("icp_vy")[k], s.dcm_velocity.y()) << t;
      EXPECT_EQ(csv.col.at("com_x")[k], s.com.x()) << t;
      EXPECT_EQ(csv.col.at("com_y")[k], s.com.y()) << t;
    }
    // Corner points and footsteps.
    const Csv corners = read_csv(dir_ / "icp_corners.csv");
    ASSERT_EQ(corners.rows(), planner.corners().size());
    for (std::size_t i = 0; i < corners.rows(); ++i) {
      EXPECT_EQ(corners.col.at("t")[i], planner.corners()[i].time);
      EXPECT_EQ(corners.col.at("icp_x")[i], planner.corners()[i].dcm.x());
      EXPECT_EQ(corners.col.at("cmp_after_y")[i], planner.corners()[i].cmp_after.y());
    }
    const fd::FootstepPlan plan = load_plan(plan_file(name));
    const Csv feet = read_csv(dir_ / "footsteps.csv");
    ASSERT_EQ(feet.rows(), plan.steps.size() + 2);
    for (std::size_t i = 0; i < plan.steps.size(); ++i) {
      EXPECT_EQ(feet.col.at("x")[i + 2], plan.steps[i].position.x());
      EXPECT_EQ(feet.col.at("yaw")[i + 2], plan.steps[i].yaw);
      EXPECT_EQ(feet.col.at("t_touchdown")[i + 2], planner.transfer_start(i + 1));
    }
    const nlohmann::json meta = read_json(dir_ / "plan_icp.json");
    EXPECT_EQ(meta.at("omega").get<double>(),
              std::sqrt(fd::kGravity / fd::atlas_like().com_height));
  }
}

TEST_F(PlanIcp, CmpColumnIsIcpMinusIcpRateOverOmega) {
  // 3.3: cmp = xi - xi'/omega, checked from the CSV alone: with its velocity columns, and with
  // central differences of its ICP columns (dt = 1e-3; the reference is C1, so the difference
  // quotient is O(dt) off at the few segment boundaries and O(dt^2) elsewhere).
  for (const std::string robot : {"atlas", "escher"}) {
    SCOPED_TRACE(robot);
    fs::remove_all(dir_);
    const CliRun r = run_fmpc({"plan-icp", plan_file("turning_8x0.2rad.yaml"), "--out", out(),
                               "--robot", robot, "--dt", "0.001", "--no-plot"});
    ASSERT_EQ(r.code, 0) << r.err;
    const Csv csv = read_csv(dir_ / "icp_reference.csv");
    const double omega = read_json(dir_ / "plan_icp.json").at("omega").get<double>();
    const auto& t = csv.col.at("t");
    double worst_fd = 0.0, worst_v = 0.0;
    std::vector<double> errors;
    for (const char* axis : {"x", "y"}) {
      const auto& icp = csv.col.at(std::string("icp_") + axis);
      const auto& vel = csv.col.at(std::string("icp_v") + axis);
      const auto& cmp = csv.col.at(std::string("cmp_") + axis);
      for (std::size_t k = 1; k + 1 < csv.rows(); ++k) {
        const double rate = (icp[k + 1] - icp[k - 1]) / (t[k + 1] - t[k - 1]);
        const double e = std::abs(cmp[k] - (icp[k] - rate / omega));
        worst_fd = std::max(worst_fd, e);
        errors.push_back(e);
        worst_v = std::max(worst_v, std::abs(cmp[k] - (icp[k] - vel[k] / omega)));
      }
    }
    EXPECT_LT(worst_v, 1e-12);
    // At a C1 boundary the central difference is off by dt |jump of xi''| / 4; the largest jump
    // (end of the first transfer, where the CMP moves fastest) gives about 1.1e-3 m here.
    EXPECT_LT(worst_fd, 2e-3);
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    EXPECT_LT(errors[errors.size() / 2], 1e-6);  // away from boundaries: second order
  }
}

TEST_F(PlanIcp, BadPlanFileExitsTwoNamingFileAndLine) {
  const std::string bad = write("bad.yaml",
                                "initial_left: {position: [0, 0.125, 0]}\n"
                                "initial_right: {position: [0, -0.125, 0]}\n"
                                "steps:\n"
                                "  - {side: left, position: [0.2, 0.125, 0], swing: 0.5}\n");
  const CliRun r = run_fmpc({"plan-icp", bad, "--out", out()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(bad + ":4: steps[0].swing: unknown key"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "icp_reference.csv"));

  const std::string malformed = write("malformed.yaml", "steps: [ {side: left\n");
  EXPECT_EQ(run_fmpc({"plan-icp", malformed, "--out", out()}).code, 2);
  const CliRun missing = run_fmpc({"plan-icp", "/nonexistent/plan.yaml", "--out", out()});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/plan.yaml"), std::string::npos) << missing.err;
}

TEST_F(PlanIcp, PlanTheIcpPlannerRefusesExitsTwo) {
  // A zero first transfer is refused by dynamics::IcpPlanner.
  const std::string p = write("zero.yaml",
                              "initial_left: {position: [0, 0.125, 0]}\n"
                              "initial_right: {position: [0, -0.125, 0]}\n"
                              "steps:\n"
                              "  - {side: left, position: [0.2, 0.125, 0], transfer_time: 0}\n");
  const CliRun r = run_fmpc({"plan-icp", p, "--out", out(), "--no-plot"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("refused"), std::string::npos) << r.err;
}

TEST_F(PlanIcp, UsageErrorsExitTwo) {
  const std::string plan = plan_file("straight_4x0.2m.yaml");
  EXPECT_EQ(run_fmpc({"plan-icp", plan}).code, 2);            // no --out
  EXPECT_EQ(run_fmpc({"plan-icp", "--out", out()}).code, 2);  // no plan
  EXPECT_EQ(run_fmpc({"plan-icp", plan, "--out", out(), "--dt", "0"}).code, 2);
  EXPECT_EQ(run_fmpc({"plan-icp", plan, "--out", out(), "--dt", "abc"}).code, 2);
  EXPECT_EQ(run_fmpc({"plan-icp", plan, "--out", out(), "--frobnicate"}).code, 2);
  const CliRun robot = run_fmpc({"plan-icp", plan, "--out", out(), "--robot", "/nonexistent.yaml"});
  EXPECT_EQ(robot.code, 2);
  EXPECT_NE(robot.err.find("/nonexistent.yaml"), std::string::npos) << robot.err;
}

TEST_F(PlanIcp, RobotFileGivesTheSameReferenceAsThePreset) {
  const std::string plan = plan_file("straight_4x0.2m.yaml");
  const fs::path a = dir_ / "a", b = dir_ / "b";
  ASSERT_EQ(
      run_fmpc({"plan-icp", plan, "--out", a.string(), "--robot", "escher", "--no-plot"}).code, 0);
  const std::string robot = std::string(FMPC_SOURCE_DIR) + "/data/robots/escher.yaml";
  ASSERT_EQ(run_fmpc({"plan-icp", plan, "--out", b.string(), "--robot", robot, "--no-plot"}).code,
            0);
  const Csv ca = read_csv(a / "icp_reference.csv"), cb = read_csv(b / "icp_reference.csv");
  ASSERT_EQ(ca.rows(), cb.rows());
  EXPECT_EQ(ca.col.at("icp_x"), cb.col.at("icp_x"));
  EXPECT_EQ(ca.col.at("cmp_y"), cb.col.at("cmp_y"));
}

TEST_F(PlanIcp, MissingPythonIsReportedAndTheCsvIsStillWritten) {
  const CliRun r = run_fmpc({"plan-icp", plan_file("straight_4x0.2m.yaml"), "--out", out(),
                             "--python", "/nonexistent/python3"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/python3 not found"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "icp_reference.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "plan_icp.png"));
}

bool python_has_matplotlib() {
  if (::access("/usr/bin/python3", X_OK) != 0) return false;
  const int rc = std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1");
  return rc != -1 && WIFEXITED(rc) && WEXITSTATUS(rc) == 0;
}

TEST_F(PlanIcp, FigureIsWrittenAsPngAndSvg) {
  if (!python_has_matplotlib())
    GTEST_SKIP() << "/usr/bin/python3 with matplotlib is not available (python3-matplotlib); "
                    "the figure part is not tested";
  const CliRun r = run_fmpc({"plan-icp", plan_file("turning_8x0.2rad.yaml"), "--out", out()});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream png(dir_ / "plan_icp.png", std::ios::binary);
  char sig[8] = {};
  png.read(sig, 8);
  EXPECT_EQ(std::string(sig, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_GT(fs::file_size(dir_ / "plan_icp.png"), 10000u);
  std::ifstream svg(dir_ / "plan_icp.svg");
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "plot_icp.log"));  // removed after a successful draw
}

}  // namespace
}  // namespace fmpc::experiments
