// fmpc compare and fmpc demo: the files and report are written; the largest recoverable push in
// compare.csv is checked by fresh closed-loop runs (recovered at that force, a fall at the
// bracket's upper end); config errors name file, line and key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "support/cli_run.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

using fmpc_test::CliRun;
using fmpc_test::run_fmpc;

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
  const CliRun r =
      run_fmpc({"compare", (dir / "spec.yaml").string(), "--out", (dir / "out").string()});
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

std::string file_text(const std::string& path) {
  std::ifstream f(path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// A copy of a shipped config in `dir` with the robot path made absolute and `extra` appended
// (the shipped configs end with their controller mapping, so indented keys land in it).
std::string variant(const fs::path& dir, const std::string& name, const std::string& shipped,
                    const std::string& extra) {
  std::string text = file_text(data(shipped));
  const std::string rel = "robot: ../robots/";
  const std::size_t at = text.find(rel);
  if (at != std::string::npos) text.replace(at, rel.size(), "robot: " + data("robots/"));
  const fs::path p = dir / (name + ".yaml");
  std::ofstream(p) << text << extra;
  return p.string();
}

// The report lists each controller's limits as its config sets them, and every push that was
// recovered (and fell somewhere below the bracket's end) is a fraction in (0, 1] of the
// capturability bound for those limits; a larger CMP margin gives a larger bound. The bound
// keeps the swings after the pushed one at the plan's timing, which a speed-up shortens too:
// there the report says the bound is no upper bound.
TEST(Compare, ReportListsEachControllersLimitsAndPushesAsFractionsOfTheBound) {
  const fs::path dir =
      fs::temp_directory_path() / ("fmpc_compare_limits_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string mpc = data("sims/escher_mpc_push_forward_270n.yaml");
  const std::string mpc_const = variant(dir, "mpc_const", "sims/escher_mpc_push_forward_270n.yaml",
                                        "  omega: constant\n  cmp_margin: 0.05\n");
  const std::string icp_no_am = data("compare/escher_icp_push_forward_270n_no_am.yaml");
  const std::string icp_speed =
      variant(dir, "icp_speed", "compare/escher_icp_push_forward_270n.yaml",
              "  speed_up: dynamics\n  min_swing_time: 0.8\nsimulator: {latency: 0.012}\n");
  {
    std::ofstream f(dir / "spec.yaml");
    f << "controllers:\n"
      << "  - {name: mpc, config: " << mpc << "}\n"
      << "  - {name: mpc_const, config: " << mpc_const << "}\n"
      << "  - {name: icp_no_am, config: " << icp_no_am << "}\n"
      << "  - {name: icp_speed, config: " << icp_speed << "}\n"
      << "push_directions_deg: [0]\npush_step: 2\npush_duration_s: 0.1\n"
      << "max_force_n: 1500\ntolerance_n: 50\n";
  }
  const CliRun r =
      run_fmpc({"compare", (dir / "spec.yaml").string(), "--out", (dir / "out").string()});
  ASSERT_LE(r.code, 1) << r.err;  // 1: only the figure is missing
  const nlohmann::json rep = nlohmann::json::parse(file_text((dir / "out/report.json").string()));
  ASSERT_EQ(rep["controllers"].size(), 4u);
  const auto limits = [&](std::size_t i) { return rep["controllers"][i]["limits"]; };
  // mpc: cmp_margin unset -> the robot's 0.10 m; omega unset -> time_varying; solve latency 0.05.
  EXPECT_DOUBLE_EQ(limits(0)["cmp_margin_m"].get<double>(), 0.10);
  EXPECT_EQ(limits(0)["omega_mode"], "time_varying");
  EXPECT_DOUBLE_EQ(limits(0)["latency_s"].get<double>(), 0.05);
  EXPECT_EQ(limits(0)["swing_speed_up"], "none");
  EXPECT_NE(limits(0)["step_region"].get<std::string>().find("lens"), std::string::npos);
  EXPECT_DOUBLE_EQ(limits(1)["cmp_margin_m"].get<double>(), 0.05);
  EXPECT_EQ(limits(1)["omega_mode"], "constant");
  // icp without angular momentum: the CMP on the CoP, plan-inversion steps, constant omega.
  EXPECT_DOUBLE_EQ(limits(2)["cmp_margin_m"].get<double>(), 0.0);
  EXPECT_EQ(limits(2)["step_adjustment"], "plan_inversion");
  EXPECT_EQ(limits(2)["swing_speed_up"], "none");
  EXPECT_TRUE(limits(2)["min_swing_time_s"].is_null());
  EXPECT_DOUBLE_EQ(limits(2)["latency_s"].get<double>(), 0.0);
  EXPECT_EQ(limits(2)["omega_mode"], "constant (LIPM)");
  // icp with angular momentum, plan inversion: the robot's cmp_margin_plan_inversion, capped by
  // the simulator's clipping (both 0.10 m for ESCHER); the speed-up and the runner's latency.
  EXPECT_DOUBLE_EQ(limits(3)["cmp_margin_m"].get<double>(), 0.10);
  EXPECT_EQ(limits(3)["swing_speed_up"], "dynamics");
  EXPECT_DOUBLE_EQ(limits(3)["min_swing_time_s"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(limits(3)["latency_s"].get<double>(), 0.012);

  std::vector<double> bounds;
  for (const nlohmann::json& c : rep["controllers"]) {
    ASSERT_EQ(c["max_push"].size(), 1u);
    const nlohmann::json& p = c["max_push"][0];
    const double push = p["max_push_n"].get<double>();
    const double bound = p["capture_bound_push_n"].get<double>();
    bounds.push_back(bound);
    ASSERT_GT(push, 0.0) << c["name"];
    ASSERT_FALSE(p["recovered_at_max"].get<bool>()) << c["name"];
    const double fraction = p["fraction_of_bound"].get<double>();
    EXPECT_NEAR(fraction, push / bound, 1e-12) << c["name"];
    EXPECT_GT(fraction, 0.0) << c["name"];
    const bool speed_up = c["limits"]["swing_speed_up"] != "none";
    EXPECT_EQ(c["bound_is_upper_bound"].get<bool>(), !speed_up) << c["name"];
    if (!speed_up) {
      EXPECT_LE(fraction, 1.0) << c["name"] << ": " << push << " N above the bound " << bound;
    }
  }
  EXPECT_GT(bounds[0], bounds[1]) << "the MPC's 0.10 m margin against 0.05 m";
  EXPECT_GT(bounds[3], bounds[2]) << "the ICP with angular momentum against without";
  const std::string md = file_text((dir / "out/report.md").string());
  EXPECT_NE(md.find("## Limits of each controller"), std::string::npos);
  EXPECT_NE(md.find("fraction of the capturability bound"), std::string::npos);
  const auto rows = read_csv(dir / "out/compare.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_NE(std::find(rows[0].begin(), rows[0].end(), "max_push_fraction"), rows[0].end());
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
  const CliRun r =
      run_fmpc({"compare", (dir / "bad.yaml").string(), "--out", (dir / "out").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.yaml:4"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tolerance_n"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

TEST(Demo, WritesTheComparisonReportAndAFootstepPlan) {
  const fs::path dir = fs::temp_directory_path() / ("fmpc_demo_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const CliRun r = run_fmpc({"demo", "--out", dir.string()});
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
