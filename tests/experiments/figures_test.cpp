// fmpc figures: the selected figures are made from fresh runs, each folder keeps its data, and
// the index lists each figure with its status and the command that made it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fmpc/experiments/cli.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool have_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
}

TEST(Figures, ListNamesTheFigureSetAndUnknownIdsAreRefused) {
  std::ostringstream out, err;
  ASSERT_EQ(run_cli({"figures", "--list"}, out, err), 0) << err.str();
  for (const char* id : {"fig2_9_mpc_plan_1", "fig2_13_mpc_walk", "fig3_8_push_variants",
                         "fig3_11_step_adjustment", "fig4_7_timing", "capturability"})
    EXPECT_NE(out.str().find(id), std::string::npos) << id;
  std::ostringstream o2, e2;
  EXPECT_EQ(run_cli({"figures", "--out", "/tmp/x", "--only", "fig9_9"}, o2, e2), 2);
}

TEST(Figures, SelectedFiguresAreMadeWithTheirDataAndIndexed) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const fs::path dir = fs::temp_directory_path() / ("fmpc_figures_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::ostringstream out, err;
  const int code = run_cli({"figures", "--out", dir.string(), "--only",
                            "capturability,icp_plan_straight_4x0.2m", "--jobs", "2"},
                           out, err);
  EXPECT_EQ(code, 0) << err.str() << read(dir / "capturability" / "log.txt");
  const std::string index = read(dir / "index.md");
  EXPECT_NE(index.find("| capturability |"), std::string::npos) << index;
  EXPECT_NE(index.find("| icp_plan_straight_4x0.2m |"), std::string::npos) << index;
  EXPECT_EQ(index.find("not made"), std::string::npos) << index;
  EXPECT_NE(index.find("fmpc sweep "), std::string::npos) << index;
  EXPECT_EQ(index.find("fig3_8"), std::string::npos) << "only the selected figures";
  for (const char* f : {"capturability/capturability.png", "capturability/capturability.svg",
                        "capturability/results.csv", "icp_plan_straight_4x0.2m/plan_icp.png",
                        "icp_plan_straight_4x0.2m/icp_reference.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const std::string csv = read(dir / "capturability" / "results.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 97);  // header + 96 cases
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fmpc::experiments
