// fmpc compare and fmpc demo: the files and report are written; the largest recoverable push in
// compare.csv is checked by fresh closed-loop runs (recovered at that force, a fall at the
// bracket's upper end); config errors name file, line and key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/closed_loop.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

struct CliResult {
  int code;
  std::string out, err;
};

CliResult cli(const std::vector<std::string>& args) {
  std::ostringstream o, e;
  const int c = run_cli(args, o, e);
  return {c, o.str(), e.str()};
}

std::string data(const std::string& rel) { return std::string(FMPC_SOURCE_DIR) + "/data/" + rel; }

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

TEST(Compare, MaxPushIsRecoveredAndTheBracketEndFalls) {
  const fs::path dir =
      fs::temp_directory_path() / ("fmpc_compare_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string icp = data("compare/escher_icp_push_forward_270n.yaml");
  {
    std::ofstream f(dir / "spec.yaml");
    f << "controllers:\n  - {name: icp, config: " << icp << "}\n"
      << "push_directions_deg: [0]\npush_step: 2\npush_duration_s: 0.1\n"
      << "max_force_n: 2000\ntolerance_n: 50\n";
  }
  const CliResult r =
      cli({"compare", (dir / "spec.yaml").string(), "--out", (dir / "out").string()});
  ASSERT_LE(r.code, 1) << r.err;  // 1: only the figure is missing
  EXPECT_TRUE(fs::exists(dir / "out/report.md"));
  EXPECT_TRUE(fs::exists(dir / "out/runs/icp/summary.json"));
  const auto rows = read_csv(dir / "out/compare.csv");
  ASSERT_EQ(rows.size(), 2u);
  const auto& head = rows[0];
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  const double max_push = std::stod(rows[1].at(col("max_push_n")));
  EXPECT_GT(max_push, 0.0);
  EXPECT_LT(max_push, 2000.0);

  ClosedLoopConfig cfg = load_closed_loop_config(icp);
  const double start = push_start_time(cfg.plan, 2, "mid_swing");
  auto fell_at = [&](double force) {
    cfg.pushes = {sim::Push::from_polar(force, 0.0, start, 0.1)};
    return run_closed_loop_summary(cfg).fell;
  };
  EXPECT_FALSE(fell_at(max_push));
  EXPECT_TRUE(fell_at(2000.0));
  fs::remove_all(dir);
}

TEST(Compare, ConfigErrorsNameFileLineAndKey) {
  const fs::path dir =
      fs::temp_directory_path() / ("fmpc_compare_bad_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "bad.yaml");
    f << "controllers:\n  - {name: icp, config: x.yaml}\npush_directions_deg: [0]\n"
      << "tolerance_n: -3\n";
  }
  const CliResult r =
      cli({"compare", (dir / "bad.yaml").string(), "--out", (dir / "out").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.yaml:4"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tolerance_n"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

TEST(Demo, WritesTheComparisonReportAndAFootstepPlan) {
  const fs::path dir = fs::temp_directory_path() / ("fmpc_demo_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const CliResult r = cli({"demo", "--out", dir.string()});
  ASSERT_LE(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("all solvers agree"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "compare/report.md"));
  EXPECT_EQ(read_csv(dir / "compare/compare.csv").size(), 1u + 2u * 4u);  // 2 controllers x 4
  EXPECT_TRUE(fs::exists(dir / "plan/plan.json"));
  EXPECT_TRUE(fs::exists(dir / "full_body/summary.json"));
  EXPECT_NE(r.out.find("walked to the end"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("comparison report"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fmpc::experiments
