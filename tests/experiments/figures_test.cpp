// fmpc figures: the selected figures are made from fresh runs, each folder keeps its data, and
// the index lists each figure with its status and the command that made it. The chapter 2
// figures are checked on the CSV they are drawn from: against the runs' own summary.json, the
// ω dynamics 2.11 by finite differences, and the behaviour each figure is there to show.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fmpc/experiments/cli.hpp"
#include "support/csv_table.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;
using fmpc_test::CsvColumns;
using fmpc_test::have_matplotlib;
using fmpc_test::read_csv_columns;
using fmpc_test::read_text;

std::vector<double> numbers(const CsvColumns& csv, const std::string& col) {
  const auto it = csv.find(col);
  if (it == csv.end()) {
    ADD_FAILURE() << "no column " << col;
    return {};
  }
  std::vector<double> v;
  for (const std::string& c : it->second) v.push_back(c.empty() ? std::nan("") : std::stod(c));
  return v;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_text(p)); }

// Makes the figures `ids` into a fresh folder (removed by the destructor).
struct MadeFigures {
  fs::path dir;
  int code = -1;
  std::string err;
  explicit MadeFigures(const std::string& ids) {
    dir = fs::temp_directory_path() /
          ("fmpc_figures_" + std::to_string(::getpid()) + "_" + ids.substr(0, ids.find(',')));
    fs::remove_all(dir);
    std::ostringstream out, e;
    code = run_cli({"figures", "--out", dir.string(), "--only", ids}, out, e);
    err = e.str();
  }
  ~MadeFigures() { fs::remove_all(dir); }
  std::string log(const std::string& id) const { return read_text(dir / id / "log.txt"); }
};

TEST(Figures, ListNamesTheFigureSetAndUnknownIdsAreRefused) {
  std::ostringstream out, err;
  ASSERT_EQ(run_cli({"figures", "--list"}, out, err), 0) << err.str();
  for (const char* id :
       {"fig2_9_mpc_plan_1", "fig2_13_mpc_walk", "fig2_19_mpc_push_lateral", "fig2_20_mpc_push_two",
        "fig2_21_mpc_push_forward", "fig2_5_omega_height", "fig2_9_step_adjustment",
        "fig2_23_vrp_cmp", "fig2_24_dcm_prediction", "fig2_25_footholds", "fig3_8_push_variants",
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
  EXPECT_EQ(code, 0) << err.str() << read_text(dir / "capturability" / "log.txt");
  const std::string index = read_text(dir / "index.md");
  EXPECT_NE(index.find("| capturability |"), std::string::npos) << index;
  EXPECT_NE(index.find("| icp_plan_straight_4x0.2m |"), std::string::npos) << index;
  EXPECT_EQ(index.find("not made"), std::string::npos) << index;
  EXPECT_NE(index.find("fmpc sweep "), std::string::npos) << index;
  EXPECT_EQ(index.find("fig3_8"), std::string::npos) << "only the selected figures";
  for (const char* f : {"capturability/capturability.png", "capturability/capturability.svg",
                        "capturability/results.csv", "icp_plan_straight_4x0.2m/plan_icp.png",
                        "icp_plan_straight_4x0.2m/icp_reference.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const std::string csv = read_text(dir / "capturability" / "results.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 97);  // header + 96 cases
  fs::remove_all(dir);
}

// Figures 2.19-2.21 of the dissertation are, in that order, the lateral 210 N push, the
// 180 N lateral + 220 N forward push and the 270 N forward push (their captions); each id runs
// its figure's push.
TEST(Figures, PushFigureIdsRunTheirFiguresPush) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const MadeFigures f("fig2_19_mpc_push_lateral,fig2_20_mpc_push_two,fig2_21_mpc_push_forward");
  ASSERT_EQ(f.code, 0) << f.err;
  const std::vector<std::pair<std::string, std::pair<double, double>>> expected{
      {"fig2_19_mpc_push_lateral", {0.0, 210.0}},
      {"fig2_20_mpc_push_two", {220.0, 180.0}},
      {"fig2_21_mpc_push_forward", {270.0, 0.0}}};
  for (const auto& [id, force] : expected) {
    const nlohmann::json meta = read_json(f.dir / id / "sim_meta.json");
    ASSERT_EQ(meta["pushes"].size(), 1u) << id;
    EXPECT_DOUBLE_EQ(meta["pushes"][0]["force"][0].get<double>(), force.first) << id;
    EXPECT_DOUBLE_EQ(meta["pushes"][0]["force"][1].get<double>(), force.second) << id;
    EXPECT_FALSE(read_json(f.dir / id / "summary.json")["fell"].get<bool>()) << id;
  }
}

// Figure 2.5: ω(t) of the height plan obeys 2.11 (ω² − ω' = (z'' + g) / (z − z_support), z''
// from the CSV's CoM height by finite differences), differs from the constant ω by more than
// 5%, and puts the VRP height (2.12) on the CoM height, where the constant ω cannot.
TEST(Figures, OmegaFigureFollowsTheHeightPlanWhereTheConstantOmegaCannot) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const MadeFigures f("fig2_5_omega_height");
  ASSERT_EQ(f.code, 0) << f.err << f.log("fig2_5_omega_height");
  const fs::path d = f.dir / "fig2_5_omega_height";
  EXPECT_TRUE(fs::exists(d / "omega_height.png"));
  const CsvColumns csv = read_csv_columns(d / "omega_height.csv");
  const nlohmann::json plan = read_json(d / "time_varying" / "plan.json");
  EXPECT_EQ(plan["omega_mode"], "time_varying");
  EXPECT_EQ(read_json(d / "constant" / "plan.json")["omega_mode"], "constant");
  const std::vector<double> t = numbers(csv, "t"), w = numbers(csv, "omega"),
                            wd = numbers(csv, "omega_dot"), wc = numbers(csv, "omega_constant"),
                            z = numbers(csv, "com_z"), zs = numbers(csv, "support_z"),
                            vz = numbers(csv, "vrp_z"), vzc = numbers(csv, "vrp_z_constant");
  ASSERT_EQ(t.size(), plan["omega"]["t"].size());
  ASSERT_GT(t.size(), 100u);
  const double w0 = std::sqrt(9.81 / 0.925);  // ESCHER-like CoM height
  double rel = 0, res = 0, res_c = 0, zdd_max = 0, vrp_gap = 0, vrp_gap_c = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_NEAR(wc[k], w0, 1e-9);
    rel = std::max(rel, std::abs(w[k] / wc[k] - 1.0));
    vrp_gap = std::max(vrp_gap, std::abs(vz[k] - z[k]));
    vrp_gap_c = std::max(vrp_gap_c, std::abs(vzc[k] - z[k]));
    if (k == 0 || k + 1 == t.size()) continue;
    const double h = t[k + 1] - t[k];
    const double zdd = (z[k + 1] - 2 * z[k] + z[k - 1]) / (h * h);
    zdd_max = std::max(zdd_max, std::abs(zdd));
    res = std::max(res, std::abs((w[k] * w[k] - wd[k]) * (z[k] - zs[k]) - 9.81 - zdd));
    res_c = std::max(res_c, std::abs(wc[k] * wc[k] * (z[k] - zs[k]) - 9.81 - zdd));
  }
  EXPECT_GT(rel, 0.05);
  EXPECT_GT(zdd_max, 0.05) << "the plan changes height";
  EXPECT_LT(res, 0.01) << "2.11 by finite differences";
  EXPECT_GT(res_c, 0.5) << "a constant omega does not satisfy 2.11 on the height changes";
  EXPECT_LT(vrp_gap, 0.02);
  EXPECT_GT(vrp_gap_c, 0.1);
}

// Figure 2.9: the same 210 N lateral push with the CMP on the CoP, with step adjustment (the
// step moves outward and the robot recovers) and with the steps pinned (it falls); the CSV's
// footholds are the runs' own summary.json steps.
TEST(Figures, StepAdjustmentFigureOverlaysARecoveryAndAFallWithPinnedSteps) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const MadeFigures f("fig2_9_step_adjustment");
  ASSERT_EQ(f.code, 0) << f.err << f.log("fig2_9_step_adjustment");
  const fs::path d = f.dir / "fig2_9_step_adjustment";
  const CsvColumns feet = read_csv_columns(d / "step_adjustment_footholds.csv");
  const nlohmann::json with = read_json(d / "with_adjustment" / "summary.json");
  const nlohmann::json fixed = read_json(d / "fixed_steps" / "summary.json");
  EXPECT_FALSE(with["fell"].get<bool>());
  EXPECT_TRUE(fixed["fell"].get<bool>());
  const std::vector<double> nx = numbers(feet, "nominal_x"), ny = numbers(feet, "nominal_y"),
                            wx = numbers(feet, "with_adjustment_x"),
                            wy = numbers(feet, "with_adjustment_y"),
                            fx = numbers(feet, "fixed_steps_x"),
                            fy = numbers(feet, "fixed_steps_y");
  ASSERT_EQ(nx.size(), with["steps"].size());
  double adj_with = 0, adj_fixed = 0;
  std::size_t reached_fixed = 0;
  for (std::size_t k = 0; k < nx.size(); ++k) {
    EXPECT_DOUBLE_EQ(wx[k], with["steps"][k]["achieved"][0].get<double>());
    adj_with = std::max(adj_with, std::hypot(wx[k] - nx[k], wy[k] - ny[k]));
    if (std::isnan(fx[k])) continue;
    ++reached_fixed;
    EXPECT_DOUBLE_EQ(fy[k], fixed["steps"][k]["achieved"][1].get<double>());
    adj_fixed = std::max(adj_fixed, std::hypot(fx[k] - nx[k], fy[k] - ny[k]));
  }
  EXPECT_NEAR(adj_with, with["max_step_adjustment_m"].get<double>(), 1e-12);
  EXPECT_GT(adj_with, 0.1);
  EXPECT_LT(adj_fixed, 1e-3);
  EXPECT_LT(reached_fixed, nx.size()) << "the pinned run falls before the end";
  const CsvColumns dcm = read_csv_columns(d / "step_adjustment_dcm.csv");
  const std::vector<double> yw = numbers(dcm, "with_adjustment_dcm_y"),
                            yf = numbers(dcm, "fixed_steps_dcm_y");
  double max_with = 0, max_fixed = 0;
  for (double v : yw) max_with = std::max(max_with, std::abs(v));
  for (double v : yf)
    if (!std::isnan(v)) max_fixed = std::max(max_fixed, std::abs(v));
  EXPECT_LT(max_with, 0.4);
  EXPECT_GT(max_fixed, 0.6) << "the pinned run's DCM diverges";
}

// Figure 2.23: on the 270 N forward push the VRP the MPC asks for leaves the support polygon;
// the CMP follows it (within the 0.10 m margin) while the CoP stays on the support. The
// distances are the script's own polygon computation and must reproduce the runner's
// max_cmp_outside_support_m.
TEST(Figures, VrpCmpFigureShowsTheCmpFollowingTheVrpOutsideTheSupport) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const MadeFigures f("fig2_23_vrp_cmp");
  ASSERT_EQ(f.code, 0) << f.err << f.log("fig2_23_vrp_cmp");
  const fs::path d = f.dir / "fig2_23_vrp_cmp";
  const CsvColumns csv = read_csv_columns(d / "vrp_cmp.csv");
  const nlohmann::json summary = read_json(d / "run" / "summary.json");
  const std::vector<double> vo = numbers(csv, "vrp_outside_m"), co = numbers(csv, "cmp_outside_m"),
                            po = numbers(csv, "cop_outside_m"), vx = numbers(csv, "vrp_x"),
                            vy = numbers(csv, "vrp_y"), cx = numbers(csv, "cmp_x"),
                            cy = numbers(csv, "cmp_y");
  ASSERT_GT(vo.size(), 1000u);
  const double margin = 0.10;  // data/robots/escher.yaml cmp.max_outside_support
  double max_vrp = 0, max_cmp = 0, max_cop = 0;
  for (std::size_t k = 0; k < vo.size(); ++k) {
    max_vrp = std::max(max_vrp, vo[k]);
    max_cmp = std::max(max_cmp, co[k]);
    max_cop = std::max(max_cop, po[k]);
    if (vo[k] < margin - 1e-6) {
      EXPECT_LT(std::hypot(cx[k] - vx[k], cy[k] - vy[k]), 1e-9) << k;
    }
  }
  EXPECT_NEAR(max_cmp, summary["max_cmp_outside_support_m"].get<double>(), 1e-9);
  EXPECT_GT(max_vrp, 0.01);
  EXPECT_GT(max_cmp, 0.01);
  EXPECT_LE(max_cmp, margin + 1e-9);
  EXPECT_LT(max_cop, 1e-9);
}

// Figure 2.24: the DCM each problem starts from, predicted by 2.39, is much closer to the DCM
// measured when the solution takes effect than the stale measurement used without prediction.
TEST(Figures, PredictionFigureShowsThePredictedDcmCloserThanTheStaleOne) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const MadeFigures f("fig2_24_dcm_prediction");
  ASSERT_EQ(f.code, 0) << f.err << f.log("fig2_24_dcm_prediction");
  const fs::path d = f.dir / "fig2_24_dcm_prediction";
  const CsvColumns csv = read_csv_columns(d / "dcm_prediction.csv");
  const std::vector<double> err = numbers(csv, "error_m"), tr = numbers(csv, "t_request"),
                            ta = numbers(csv, "t_apply");
  std::map<std::string, std::vector<double>> by_run;
  for (std::size_t k = 0; k < err.size(); ++k) {
    by_run[csv.at("run")[k]].push_back(err[k]);
    EXPECT_NEAR(ta[k] - tr[k], 0.05, 1e-9);  // the configs' solve_latency
  }
  const auto rms = [](const std::vector<double>& v) {
    double s = 0;
    for (double e : v) s += e * e;
    return std::sqrt(s / static_cast<double>(v.size()));
  };
  const nlohmann::json with = read_json(d / "with_prediction" / "summary.json");
  // Every solve but the start-up one (taken at t = 0, in effect at once) is a request.
  EXPECT_EQ(by_run["with_prediction"].size(), with["solves"].get<std::size_t>() - 1);
  ASSERT_GT(by_run["without_prediction"].size(), 50u);
  EXPECT_LT(rms(by_run["with_prediction"]), 0.01);
  EXPECT_LT(rms(by_run["with_prediction"]), 0.5 * rms(by_run["without_prediction"]));
}

// Figure 2.25: both sets of footholds in one CSV, each the run's own summary.json; without the
// DCM prediction the steps land behind those with it (the dissertation's "shifted backward").
TEST(Figures, FootholdFigureHasBothSetsAndTheUnpredictedStepsLandBehind) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const MadeFigures f("fig2_25_footholds");
  ASSERT_EQ(f.code, 0) << f.err << f.log("fig2_25_footholds");
  const fs::path d = f.dir / "fig2_25_footholds";
  const CsvColumns feet = read_csv_columns(d / "footholds_footholds.csv");
  const nlohmann::json with = read_json(d / "with_prediction" / "summary.json");
  const nlohmann::json without = read_json(d / "without_prediction" / "summary.json");
  const std::vector<double> wx = numbers(feet, "with_prediction_x"),
                            ox = numbers(feet, "without_prediction_x"),
                            oy = numbers(feet, "without_prediction_y");
  ASSERT_EQ(wx.size(), 6u);
  double mean_dx = 0;
  for (std::size_t k = 0; k < wx.size(); ++k) {
    EXPECT_DOUBLE_EQ(wx[k], with["steps"][k]["achieved"][0].get<double>());
    EXPECT_DOUBLE_EQ(ox[k], without["steps"][k]["achieved"][0].get<double>());
    EXPECT_DOUBLE_EQ(oy[k], without["steps"][k]["achieved"][1].get<double>());
    mean_dx += (ox[k] - wx[k]) / static_cast<double>(wx.size());
  }
  EXPECT_LT(mean_dx, -0.05);
}

}  // namespace
}  // namespace fmpc::experiments
