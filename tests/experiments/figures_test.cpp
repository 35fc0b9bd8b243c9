// fmpc figures: the selected figures are made from fresh runs, each folder keeps its data, and
// the index lists each figure with its status and the command that made it. The chapter 2
// figures are checked on the CSV they are drawn from: against the runs' own summary.json, the
// ω dynamics 2.11 by finite differences, the closed-form reach circles (2.26-2.27), the
// reverse-time DCM of the plans recomputed here, and the behaviour each figure is there to show.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"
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
        "fig2_21_mpc_push_forward", "fig2_5_omega_height", "fig2_6_reach_set",
        "fig2_7_preview_window", "fig2_9_step_adjustment", "fig2_9b_push_step_adjustment",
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

// Independent references for the planned chapter 2 figures: the CoP/VRP reference of 2.16 from
// a plan's timeline (each swing on the stance foot's CoP point, 0.02 m inside the sole centre;
// each transfer a quintic blend) and its reverse-time DCM (Heun steps of ERRATA 2.21 backward
// from the plan's end at rest, constant ω of the ESCHER-like CoM height), written here as
// explicit loops.
Eigen::Vector2d cop_of(const dynamics::FootPose& f, dynamics::Side side, double offset = 0.02) {
  const dynamics::RobotDescription robot = dynamics::escher_like();
  const double c = std::cos(f.yaw), s = std::sin(f.yaw);
  const double lx = robot.sole_center_x();
  const double ly = robot.sole_center_y() + (side == dynamics::Side::left ? -offset : offset);
  return f.position.head<2>() + Eigen::Vector2d(c * lx - s * ly, s * lx + c * ly);
}

Eigen::Vector2d vrp_of(const dynamics::FootstepPlan& plan, double t) {
  const std::size_t n = plan.steps.size();
  const Eigen::Vector2d start = 0.5 * (cop_of(plan.initial_left, dynamics::Side::left) +
                                       cop_of(plan.initial_right, dynamics::Side::right));
  const Eigen::Vector2d end =
      0.5 * (cop_of(plan.foot_before(dynamics::Side::left, n), dynamics::Side::left) +
             cop_of(plan.foot_before(dynamics::Side::right, n), dynamics::Side::right));
  Eigen::Vector2d previous = start;
  for (const dynamics::Phase& ph : dynamics::timeline(plan)) {
    const Eigen::Vector2d target =
        ph.kind == dynamics::PhaseKind::final_transfer ? end : cop_of(ph.stance, ph.stance_side);
    if (t < ph.t_end) {
      if (ph.kind == dynamics::PhaseKind::swing) return target;
      const double tau = std::clamp((t - ph.t_begin) / (ph.t_end - ph.t_begin), 0.0, 1.0);
      const double beta = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
      return (1.0 - beta) * previous + beta * target;
    }
    previous = target;
  }
  return end;
}

// The reverse-time DCM at the times t_0 < ... < t_N (a grid of step dt): backward from the
// plan's end to t_N on the grid t_N + j dt, then down the given times.
std::vector<Eigen::Vector2d> reverse_dcm(const dynamics::FootstepPlan& plan,
                                         const std::vector<double>& times, double dt) {
  const double omega = std::sqrt(9.81 / dynamics::escher_like().com_height);
  const double T = plan.duration();
  const Eigen::Vector2d rest = vrp_of(plan, T + 1.0);
  // One backward Heun step from ξ at t1 (VRP y1) to t0 (VRP y0).
  const auto heun = [&](const Eigen::Vector2d& xi, const Eigen::Vector2d& y1,
                        const Eigen::Vector2d& y0, double h) {
    const Eigen::Vector2d pred = xi - h * omega * (xi - y1);
    return Eigen::Vector2d(xi - 0.5 * h * (omega * (xi - y1) + omega * (pred - y0)));
  };
  const double tN = times.back();
  Eigen::Vector2d xi = rest;
  if (tN < T - 1e-12) {
    const int n = std::max(1, static_cast<int>(std::ceil((T - tN) / dt)));
    Eigen::Vector2d y_next = rest;
    for (int k = n; k >= 1; --k) {
      const Eigen::Vector2d y = vrp_of(plan, tN + (k - 1) * dt);
      xi = heun(xi, y_next, y, dt);
      y_next = y;
    }
  }
  std::vector<Eigen::Vector2d> out(times.size());
  out.back() = xi;
  for (std::size_t k = times.size() - 1; k-- > 0;) {
    xi = heun(xi, vrp_of(plan, times[k + 1]), vrp_of(plan, times[k]), dt);
    out[k] = xi;
  }
  return out;
}

// Table 2.1 plan 1 (data/mpc/plan_1.yaml): 4 x 0.2 m, 0.25 m wide, 1.5 s steps.
dynamics::FootstepPlan plan_1() {
  dynamics::GaitTiming t;
  t.swing_time = 1.125;
  t.transfer_time = 0.375;
  t.final_transfer_time = 0.375;
  return dynamics::straight_walking(4, 0.2, 0.25, t);
}

// Figure 2.9: plan 1 solved with the steps free (R_f = 10) and held (R_f = 1e6). The CSV's
// VRP references and reverse-time DCM references are reproduced from the CSV's footholds by
// the independent loops above; the held steps stay on the plan, the free ones move inward
// (the dissertation's "some degree of lateral step adjustment") and the planned lateral sway
// of the DCM (its peak-to-peak y after the first second) shrinks.
TEST(Figures, StepAdjustmentFigureOverlaysThePlanWithTheStepsFreeAndFixed) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const MadeFigures f("fig2_9_step_adjustment");
  ASSERT_EQ(f.code, 0) << f.err << f.log("fig2_9_step_adjustment");
  const fs::path d = f.dir / "fig2_9_step_adjustment";
  EXPECT_TRUE(fs::exists(d / "step_adjustment.png"));
  const CsvColumns feet = read_csv_columns(d / "step_adjustment_footholds.csv");
  const CsvColumns dcm = read_csv_columns(d / "step_adjustment_dcm.csv");
  const dynamics::FootstepPlan nominal = plan_1();
  const std::vector<double> nx = numbers(feet, "nominal_x"), ny = numbers(feet, "nominal_y");
  ASSERT_EQ(nx.size(), nominal.steps.size());
  const std::vector<double> t = numbers(dcm, "t");
  ASSERT_GT(t.size(), 50u);
  std::map<std::string, double> sway;
  for (const std::string run : {"free", "fixed"}) {
    const std::vector<double> x = numbers(feet, run + "_x"), y = numbers(feet, run + "_y");
    dynamics::FootstepPlan solved = nominal;
    for (std::size_t k = 0; k < nx.size(); ++k) {
      EXPECT_NEAR(nx[k], nominal.steps[k].position.x(), 1e-12);
      EXPECT_NEAR(ny[k], nominal.steps[k].position.y(), 1e-12);
      solved.steps[k].position.head<2>() = Eigen::Vector2d(x[k], y[k]);
      const double moved = std::hypot(x[k] - nx[k], y[k] - ny[k]);
      if (run == "fixed" || k >= 2) {
        EXPECT_LT(moved, 1e-4) << run << " step " << k;
      }
    }
    if (run == "free") {
      for (std::size_t k = 0; k < 2; ++k) {  // the window's steps move toward the centre line
        const double inward = std::abs(ny[k]) - std::abs(y[k]);
        EXPECT_GT(inward, 0.01) << "step " << k;
        EXPECT_LT(inward, 0.07) << "step " << k;
      }
    }
    const std::vector<double> vx = numbers(dcm, run + "_vrp_ref_x"),
                              vy = numbers(dcm, run + "_vrp_ref_y"),
                              rx = numbers(dcm, run + "_dcm_ref_x"),
                              ry = numbers(dcm, run + "_dcm_ref_y"),
                              py = numbers(dcm, run + "_dcm_y");
    const std::vector<Eigen::Vector2d> ref = reverse_dcm(solved, t, 0.05);
    double vrp_err = 0, ref_err = 0, y_lo = 1, y_hi = -1;
    for (std::size_t k = 0; k < t.size(); ++k) {
      vrp_err = std::max(vrp_err, (vrp_of(solved, t[k]) - Eigen::Vector2d(vx[k], vy[k])).norm());
      ref_err = std::max(ref_err, (ref[k] - Eigen::Vector2d(rx[k], ry[k])).norm());
      if (t[k] < 1.0) continue;  // the sway of the window steps' swings
      y_lo = std::min(y_lo, py[k]);
      y_hi = std::max(y_hi, py[k]);
    }
    EXPECT_LT(vrp_err, 1e-9) << run;
    EXPECT_LT(ref_err, 1e-9) << run;
    sway[run] = y_hi - y_lo;
  }
  EXPECT_LT(sway["free"], sway["fixed"] - 0.005) << "less lateral sway with the steps free";
}

// Figure 2.6: every boundary point of every lens lies on the MPC's reach constraint (2.38)
// with equality, checked against the closed-form circles of 2.26-2.27 (ERRATA) built here
// from the ESCHER-like reach limits, placed at the stance foot and rotated exactly (a fixed
// stance foot) or by the chords of the piecewise-linear sin/cos of 2.32 (L = 5 over the
// nominal yaw ± 0.6 rad) at the solved yaw (a stance that is a window step). The solved steps
// lie in their lenses and reach the boundary.
TEST(Figures, ReachSetFigureBoundaryLiesOnTheTwoCircleConstraint) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const MadeFigures f("fig2_6_reach_set");
  ASSERT_EQ(f.code, 0) << f.err << f.log("fig2_6_reach_set");
  const fs::path d = f.dir / "fig2_6_reach_set";
  EXPECT_TRUE(fs::exists(d / "reach_set.png"));
  const nlohmann::json plan = read_json(d / "plan" / "plan.json");
  const CsvColumns lenses = read_csv_columns(d / "reach_set_lenses.csv");
  const CsvColumns boundary = read_csv_columns(d / "reach_set_boundary.csv");
  // Poses by plan.json index ("initial" per side, else the step number).
  const auto pose = [&](const std::string& key, const std::string& index, const std::string& side) {
    for (const auto& st : plan[key])
      if (st["index"] == index && (index != "initial" || st["side"] == side))
        return std::array<double, 3>{st["x"].get<double>(), st["y"].get<double>(),
                                     st["yaw"].get<double>()};
    ADD_FAILURE() << "no " << key << " " << index << " " << side;
    return std::array<double, 3>{0, 0, 0};
  };
  const std::vector<std::string> stance = lenses.at("stance"), side = lenses.at("side"),
                                 step = lenses.at("step");
  ASSERT_GE(stance.size(), 2u);
  const std::vector<double> lens_of = numbers(boundary, "lens"), bx = numbers(boundary, "x"),
                            by = numbers(boundary, "y");
  ASSERT_GT(bx.size(), 100u);
  bool rotated = false;
  double closest = 1.0;
  for (std::size_t i = 0; i < stance.size(); ++i) {
    // 2.26-2.27 (ERRATA): x̃, ỹ the middles, a = ỹ − y_min, b = x_max − x̃, r = (a² + b²)/(2a),
    // centres [x̃, y_min + r] and [x̃, y_max − r]; ESCHER-like limits x ∈ [−0.25, 0.65],
    // lateral [0.15, 0.45] toward the swing side (negated for a right step).
    const double sign = side[i] == "left" ? 1.0 : -1.0;
    const double x_min = -0.25, x_max = 0.65;
    const double y_min = sign > 0 ? 0.15 : -0.45, y_max = sign > 0 ? 0.45 : -0.15;
    const double xt = 0.5 * (x_min + x_max), yt = 0.5 * (y_min + y_max);
    const double a = yt - y_min, b = x_max - xt, r = (a * a + b * b) / (2 * a);
    const Eigen::Vector2d local[2] = {{xt, y_min + r}, {xt, y_max - r}};
    std::array<double, 3> st{};
    double c = 0, s = 0;
    if (stance[i].rfind("initial", 0) == 0) {
      st = pose("nominal_steps", "initial", stance[i] == "initial left" ? "left" : "right");
      c = std::cos(st[2]);
      s = std::sin(st[2]);
    } else {
      const std::string k = stance[i].substr(6, stance[i].size() - 7);  // "steps[K]"
      st = pose("optimized_steps", k, "");
      const double nominal_yaw = pose("nominal_steps", k, "")[2];
      // Chords of sin and cos on 5 equal segments of nominal ± 0.6 rad (2.32).
      const double lo = nominal_yaw - 0.6, w = 1.2 / 5;
      const int l = std::clamp(static_cast<int>(std::floor((st[2] - lo) / w)), 0, 4);
      const double p0 = lo + l * w, p1 = p0 + w, u = (st[2] - p0) / w;
      c = (1 - u) * std::cos(p0) + u * std::cos(p1);
      s = (1 - u) * std::sin(p0) + u * std::sin(p1);
      rotated = rotated || std::abs(st[2]) > 0.1;
      EXPECT_EQ(lenses.at("rotation")[i], "piecewise");
    }
    Eigen::Matrix2d rot;
    rot << c, -s, s, c;
    const Eigen::Vector2d at(st[0], st[1]);
    const Eigen::Vector2d c0 = at + rot * local[0], c1 = at + rot * local[1];
    EXPECT_NEAR(numbers(lenses, "radius")[i], r, 1e-12);
    EXPECT_NEAR(numbers(lenses, "centre0_x")[i], c0.x(), 1e-9);
    EXPECT_NEAR(numbers(lenses, "centre1_y")[i], c1.y(), 1e-9);
    std::size_t points = 0;
    double worst = 0;
    for (std::size_t k = 0; k < bx.size(); ++k) {
      if (lens_of[k] != static_cast<double>(i)) continue;
      ++points;
      const Eigen::Vector2d p(bx[k], by[k]);
      worst = std::max(worst, std::abs(std::max((p - c0).norm(), (p - c1).norm()) - r));
    }
    EXPECT_GT(points, 100u) << i;
    EXPECT_LT(worst, 1e-9) << "lens " << i;
    const std::array<double, 3> solved = pose("optimized_steps", step[i], "");
    const Eigen::Vector2d q(solved[0], solved[1]);
    const double outside = std::max((q - c0).norm(), (q - c1).norm()) - r;
    EXPECT_LT(outside, 1e-6) << "step " << step[i] << " inside its lens";
    closest = std::min(closest, std::abs(outside));
  }
  EXPECT_TRUE(rotated) << "one lens has a rotated (window-step) stance";
  EXPECT_LT(closest, 1e-5) << "a solved step reaches its lens boundary (constraint active)";
}

// Figure 2.7: the same solve for initial DCM offsets of 0-9 cm. With the window ending after
// the double support of step m + 1 the final DCM is the nominal plan's reverse-time DCM there
// for every offset; with the sliding window it is that of the plan with the adjusted step, and
// moves with it. Both references are the independent loops above.
TEST(Figures, PreviewWindowFigureFinalDcmMovesOnlyWithTheSlidingWindow) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const MadeFigures f("fig2_7_preview_window");
  ASSERT_EQ(f.code, 0) << f.err << f.log("fig2_7_preview_window");
  const fs::path d = f.dir / "fig2_7_preview_window";
  EXPECT_TRUE(fs::exists(d / "preview_window.png"));
  const CsvColumns fin = read_csv_columns(d / "preview_window_final.csv");
  const std::vector<std::string> window = fin.at("window");
  ASSERT_EQ(window.size(), 8u);
  const std::vector<double> oy = numbers(fin, "offset_y"), t0 = numbers(fin, "t0"),
                            te = numbers(fin, "t_end"), fx = numbers(fin, "final_dcm_x"),
                            fy = numbers(fin, "final_dcm_y"), dx = numbers(fin, "step0_dx"),
                            dy = numbers(fin, "step0_dy");
  dynamics::GaitTiming timing;
  timing.swing_time = 1.125;
  timing.transfer_time = 0.375;
  timing.final_transfer_time = 0.375;
  const dynamics::FootstepPlan nominal = dynamics::straight_walking(6, 0.3, 0.25, timing);
  std::map<std::string, std::pair<double, double>> spread;  // min, max of final DCM y
  for (std::size_t i = 0; i < window.size(); ++i) {
    EXPECT_EQ(fin.at("step0_index")[i], "0");
    dynamics::FootstepPlan p = nominal;
    if (window[i] == "sliding") p.steps[0].position.head<2>() += Eigen::Vector2d(dx[i], dy[i]);
    const int n = static_cast<int>(std::lround((te[i] - t0[i]) / 0.05));
    std::vector<double> grid;
    for (int k = 0; k <= n; ++k) grid.push_back(t0[i] + k * 0.05);
    const Eigen::Vector2d ref = reverse_dcm(p, grid, 0.05).back();
    EXPECT_LT((ref - Eigen::Vector2d(fx[i], fy[i])).norm(), 1e-9) << window[i] << " " << oy[i];
    EXPECT_NEAR(te[i], window[i] == "fixed" ? 0.375 + 2 * 1.5 : 0.875 + 1.5, 1e-9);
    auto& sp = spread.try_emplace(window[i], 1e9, -1e9).first->second;
    sp = {std::min(sp.first, fy[i]), std::max(sp.second, fy[i])};
    if (oy[i] > 0.08) {
      EXPECT_GT(std::hypot(dx[i], dy[i]), 0.02) << "the largest offset adjusts";
    }
  }
  EXPECT_LT(spread["fixed"].second - spread["fixed"].first, 1e-9);
  EXPECT_GT(spread["sliding"].second - spread["sliding"].first, 0.005);
}

// The closed-loop companion of Figure 2.9: the same 210 N lateral push with the CMP on the CoP,
// with step adjustment (the step moves outward and the robot recovers) and with the steps pinned
// (it falls); the CSV's footholds are the runs' own summary.json steps.
TEST(Figures, PushStepAdjustmentFigureOverlaysARecoveryAndAFallWithPinnedSteps) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const MadeFigures f("fig2_9b_push_step_adjustment");
  ASSERT_EQ(f.code, 0) << f.err << f.log("fig2_9b_push_step_adjustment");
  const fs::path d = f.dir / "fig2_9b_push_step_adjustment";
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
