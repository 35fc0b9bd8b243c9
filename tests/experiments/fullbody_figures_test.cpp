// The chapter 5 figures (scripts/plot_fullbody.py, ids fig5_11_knee_height, fig5_12_stairs,
// fig5_push_recovery): `fmpc figures --list` names them, and the script's CSVs carry exactly
// the run's values. The script is run on small hand-written rigid-body runs (a timeseries.csv
// with the whole-body columns and a summary.json) whose expected CSV content is computed here,
// so the test takes well under a second; the figures themselves take minutes of simulation
// each (docs/figures.md).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fmpc/experiments/cli.hpp"
#include "support/csv_table.hpp"

namespace {

namespace fs = std::filesystem;
using fmpc_test::CsvColumns;
using fmpc_test::have_matplotlib;
using fmpc_test::read_csv_columns;

double at(const CsvColumns& csv, const std::string& col, std::size_t row) {
  const auto it = csv.find(col);
  if (it == csv.end() || row >= it->second.size()) {
    ADD_FAILURE() << "no " << col << "[" << row << "]";
    return std::nan("");
  }
  return it->second[row].empty() ? std::nan("") : std::stod(it->second[row]);
}

// A rigid-body run folder: `rows` rows of a walk where the left foot is in the air over the
// middle third (contact mode 0), the knees and heights are simple functions of the row, and
// one step (left) landed `adjust` m to the left of its nominal foothold.
struct FakeRun {
  fs::path dir;
  std::size_t rows;
  FakeRun(const fs::path& d, std::size_t n, double knee_offset, double adjust) : dir(d), rows(n) {
    fs::create_directories(dir);
    std::ofstream ts(dir / "timeseries.csv");
    ts << "t,com_x,com_y,com_z,dcm_x,dcm_y,dcm_ref_x,dcm_ref_y,push_x,push_y,left_x,left_z,"
          "right_x,right_z,base_z,left_knee,right_knee,left_contact_mode,right_contact_mode\n";
    for (std::size_t k = 0; k < n; ++k) {
      const double t = 0.004 * static_cast<double>(k);
      ts << t << "," << 0.1 * t << ",0.01," << 0.9 + 0.01 * t << "," << 0.1 * t + 0.02 << ","
         << 0.03 << "," << 0.1 * t << ",0," << (k == 5 ? 200.0 : 0.0) << ",0," << 0.2 * t << ",0,"
         << 0.1 * t << ",0," << 0.8 << "," << knee_offset + 0.001 * k << "," << knee_offset << ","
         << (in_air(k) ? 0 : 1) << ",1\n";
    }
    std::ofstream js(dir / "summary.json");
    js << "{\"scenario\": \"fake\", \"fell\": false, \"max_step_adjustment_m\": " << adjust
       << ", \"steps\": [{\"index\": 0, \"side\": \"left\", \"nominal\": [0.4, 0.089, 0], "
          "\"planned\": [0.41, 0.089, 0], \"achieved\": [0.4, "
       << 0.089 + adjust
       << ", 0]}], \"wbc\": {\"mean_stance_knee_angle_rad\": 0.5, \"toe_off_fraction\": 0.25, "
          "\"max_foothold_error_m\": 0.01}}\n";
  }
  bool in_air(std::size_t k) const { return k >= rows / 3 && k < 2 * rows / 3; }
  // The mean knee over the flat-contact samples of both feet.
  double mean_stance_knee(double knee_offset) const {
    double sum = 0.0;
    int count = 0;
    for (std::size_t k = 0; k < rows; ++k) {
      if (!in_air(k)) {
        sum += knee_offset + 0.001 * static_cast<double>(k);
        ++count;
      }
      sum += knee_offset;
      ++count;
    }
    return sum / count;
  }
};

int plot(const std::vector<std::string>& args) {
  std::string cmd =
      "/usr/bin/python3 " + std::string(FMPC_SOURCE_DIR) + "/scripts/plot_fullbody.py";
  for (const std::string& a : args) cmd += " '" + a + "'";
  return std::system((cmd + " > /dev/null 2>&1").c_str());
}

fs::path temp(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("fmpc_fullbody_fig_" + std::to_string(::getpid()) + name);
  fs::remove_all(d);
  return d;
}

TEST(FullBodyFigures, TheChapterFiveIdsAreListed) {
  std::ostringstream out, err;
  ASSERT_EQ(fmpc::experiments::run_cli({"figures", "--list"}, out, err), 0) << err.str();
  for (const char* id : {"fig5_11_knee_height", "fig5_12_stairs", "fig5_push_recovery"})
    EXPECT_NE(out.str().find(id), std::string::npos) << id;
}

TEST(FullBodyFigures, KneeHeightCsvCarriesBothRunsAndTheirStanceKneeMeans) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const fs::path d = temp("knee");
  const FakeRun straight(d / "straight", 30, 0.1, 0.0);
  const FakeRun bent(d / "bent", 24, 0.5, 0.0);  // ends earlier: its cells go empty
  ASSERT_EQ(
      plot({"knee_height", straight.dir.string(), bent.dir.string(), (d / "knee_height").string()}),
      0);
  EXPECT_TRUE(fs::exists(d / "knee_height.png"));
  const CsvColumns csv = read_csv_columns(d / "knee_height.csv");
  ASSERT_EQ(csv.at("t").size(), 30u);
  EXPECT_NEAR(at(csv, "straight_left_knee", 29), 0.1 + 0.029, 1e-12);
  EXPECT_NEAR(at(csv, "bent_right_knee", 23), 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(at(csv, "bent_com_z", 29)));
  EXPECT_NEAR(at(csv, "straight_com_z", 10), 0.9 + 0.01 * 0.04, 1e-12);
  EXPECT_EQ(at(csv, "straight_left_contact_mode", 10), 0.0);
  const CsvColumns s = read_csv_columns(d / "knee_height_summary.csv");
  ASSERT_EQ(s.at("run").size(), 2u);
  EXPECT_EQ(s.at("run")[0], "straight");
  EXPECT_NEAR(at(s, "mean_stance_knee_from_rows", 0), straight.mean_stance_knee(0.1), 1e-12);
  EXPECT_NEAR(at(s, "mean_stance_knee_from_rows", 1), bent.mean_stance_knee(0.5), 1e-12);
  EXPECT_NEAR(at(s, "mean_stance_knee_angle_rad", 1), 0.5, 1e-12);  // from summary.json
  EXPECT_NEAR(at(s, "com_z_max", 0), 0.9 + 0.01 * 0.004 * 29, 1e-12);
  fs::remove_all(d);
}

TEST(FullBodyFigures, StairsCsvHasTheSidePathAndTheFootholdErrors) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const fs::path d = temp("stairs");
  const FakeRun run(d / "run", 12, 0.05, 0.0);
  ASSERT_EQ(plot({"stairs", run.dir.string(), (d / "stairs").string()}), 0);
  EXPECT_TRUE(fs::exists(d / "stairs.png"));
  const CsvColumns csv = read_csv_columns(d / "stairs.csv");
  ASSERT_EQ(csv.at("t").size(), 12u);
  EXPECT_NEAR(at(csv, "left_x", 11), 0.2 * 0.044, 1e-12);
  EXPECT_NEAR(at(csv, "com_z", 0), 0.9, 1e-12);
  const CsvColumns fh = read_csv_columns(d / "stairs_footholds.csv");
  ASSERT_EQ(fh.at("index").size(), 1u);
  EXPECT_NEAR(at(fh, "error_m", 0), 0.01, 1e-12);  // achieved (0.4) against planned (0.41)
  fs::remove_all(d);
}

TEST(FullBodyFigures, PushCsvHasTheForceTheDcmErrorAndTheStepAdjustment) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const fs::path d = temp("push");
  const FakeRun run(d / "run", 12, 0.05, 0.12);
  ASSERT_EQ(plot({"push", run.dir.string(), (d / "push").string()}), 0);
  EXPECT_TRUE(fs::exists(d / "push.png"));
  const CsvColumns csv = read_csv_columns(d / "push.csv");
  ASSERT_EQ(csv.at("t").size(), 12u);
  EXPECT_EQ(at(csv, "push_x", 5), 200.0);
  EXPECT_EQ(at(csv, "push_x", 6), 0.0);
  EXPECT_NEAR(at(csv, "dcm_error_m", 3), std::hypot(0.02, 0.03), 1e-12);
  const CsvColumns fh = read_csv_columns(d / "push_footholds.csv");
  EXPECT_NEAR(at(fh, "adjustment_m", 0), 0.12, 1e-12);
  fs::remove_all(d);
}

}  // namespace
