// fmpc figures, chapter 4: the Figure 4.3-4.5 analogs are made from fresh runs with the files they
// were drawn from, and those files hold what the figures show (the touchdowns of both plans, the
// eight closed-loop runs).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fmpc/experiments/cli.hpp"
#include "support/csv_table.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;
using fmpc_test::have_matplotlib;
using fmpc_test::read_text;

long lines(const fs::path& p) {
  const std::string s = read_text(p);
  return std::count(s.begin(), s.end(), '\n');
}

TEST(FiguresTiming, ListHasTheChapter4Figures) {
  std::ostringstream out, err;
  ASSERT_EQ(run_cli({"figures", "--list"}, out, err), 0) << err.str();
  for (const char* id : {"fig4_3_hip_region", "fig4_4_com_region", "fig4_5_timing_loop"})
    EXPECT_NE(out.str().find(id), std::string::npos) << id;
}

TEST(FiguresTiming, Figures43To45AreMadeWithTheirData) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const fs::path dir =
      fs::temp_directory_path() / ("fmpc_figures_timing_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::ostringstream out, err;
  const int code = run_cli({"figures", "--out", dir.string(), "--only",
                            "fig4_3_hip_region,fig4_4_com_region,fig4_5_timing_loop"},
                           out, err);
  EXPECT_EQ(code, 0) << err.str() << read_text(dir / "fig4_5_timing_loop" / "log.txt");
  const std::string index = read_text(dir / "index.md");
  EXPECT_EQ(index.find("not made"), std::string::npos) << index;
  for (const char* f : {"fig4_3_hip_region/sections.png", "fig4_3_hip_region/sections.svg",
                        "fig4_4_com_region/regions.png", "fig4_4_com_region/regions.svg",
                        "fig4_5_timing_loop/loop.png", "fig4_5_timing_loop/loop.svg"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  // Two plans (3 and 7 touchdowns) at two bounds.
  EXPECT_EQ(lines(dir / "fig4_3_hip_region" / "touchdowns.csv"), 1 + 2 * (3 + 7));
  EXPECT_GT(lines(dir / "fig4_4_com_region" / "regions.csv"), 1000);
  // Ten runs: flat (3 touchdowns) and stairs (7), two controllers, nominal and adjusted, and the
  // MPC on the timing adjusted for its own reference.
  EXPECT_EQ(lines(dir / "fig4_5_timing_loop" / "loop_touchdowns.csv"), 1 + 5 * 3 + 5 * 7);
  const std::string loop = read_text(dir / "fig4_5_timing_loop" / "loop.json");
  EXPECT_EQ(loop.find("\"fell\": true"), std::string::npos) << loop;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fmpc::experiments
