/// @file cmd_figures.cpp
/// `fmpc figures --out DIR`: the dissertation-analog figure set regenerated from fresh runs of
/// the toolkit's own commands (plan, sim, timing, plan-icp, sweep + the polar/capturability
/// scripts), each in its own folder next to the data it was drawn from, with a markdown index
/// that lists every figure, its status and the command that made it.

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>

#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/process.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

const char* kFiguresUsage =
    "usage: fmpc figures --out DIR [--only ID[,ID...]] [--jobs N] [--python PATH] [--list]\n"
    "Regenerates the figure set from fresh runs, one folder per figure under DIR, each with\n"
    "the PNG and SVG and the CSV/JSON they were drawn from, and DIR/index.md listing every\n"
    "figure with its status and the command that made it. Push sweeps resume (their folders\n"
    "are kept), so a rerun only computes what is missing. --list prints the figure ids.\n"
    "Exit code 0 when every selected figure was made, 1 when some could not be (see\n"
    "index.md), 2 for usage errors.\n";

// One figure: one or more fmpc commands (figures that overlay several runs put each run in a
// subfolder of the figure's folder) and, where the command draws nothing itself, a plot script
// run on their output.
struct Figure {
  std::string id;
  std::string what;                                ///< dissertation analog
  std::vector<std::vector<std::string>> commands;  ///< fmpc arguments; "{OUT}": figure folder
  std::vector<std::string> plot;  ///< script and arguments ("{OUT}" as above); may be empty
};

// The chapter 2 figures drawn by scripts/plot_ch2.py from one or two runs each.
void add_chapter2_overlays(std::vector<Figure>& f, const std::string& data,
                           const std::string& scripts) {
  const std::string ch2 = scripts + "/plot_ch2.py";
  const auto sim = [&](const std::string& config, const std::string& sub) {
    return std::vector<std::string>{"sim", data + "/sims/" + config + ".yaml", "--out",
                                    "{OUT}/" + sub, "--no-plot"};
  };
  f.push_back(
      {"fig2_5_omega_height",
       "Figure 2.5: omega(t), CoM and VRP height over the cinder blocks, constant omega "
       "dashed",
       {{"plan", data + "/mpc/cinder_blocks.yaml", "--out", "{OUT}/time_varying", "--no-plot"},
        {"plan", data + "/mpc/cinder_blocks_constant_omega.yaml", "--out", "{OUT}/constant",
         "--no-plot"}},
       {ch2, "omega", "{OUT}/time_varying", "{OUT}/constant", "{OUT}/omega_height"}});
  const auto plan = [&](const std::string& config, const std::string& sub) {
    return std::vector<std::string>{"plan", data + "/mpc/" + config + ".yaml", "--out",
                                    "{OUT}/" + sub, "--no-plot"};
  };
  f.push_back({"fig2_6_reach_set",
               "Figure 2.6: the two-circle reach lenses of a plan's window steps (fixed and "
               "rotated stance), limits dotted, the solved steps on their boundary",
               {plan("reach_boundary", "plan")},
               {ch2, "reach", "{OUT}/plan", "{OUT}/reach_set"}});
  {
    // Figure 2.7: the same solve for several initial DCM offsets (more offset, more step
    // adjustment), with the 2.4.7 window and with a sliding one.
    Figure fig{"fig2_7_preview_window",
               "Figure 2.7: DCM and VRP for increasing step adjustment, window ending after "
               "step m + 1 (final DCM fixed) vs sliding window (final DCM moves)",
               {},
               {ch2, "window", "{OUT}/preview_window"}};
    std::string dirs[2];
    for (int w = 0; w < 2; ++w) {
      const std::string window = w == 0 ? "fixed" : "sliding";
      for (const char* dy : {"0", "0.03", "0.06", "0.09"}) {
        const std::string sub = window + "_" + dy;
        std::vector<std::string> cmd = plan("preview_window_" + window, sub);
        cmd.insert(cmd.end(), {"--dcm-offset", std::string("0,") + dy});
        fig.commands.push_back(cmd);
        dirs[w] += (dirs[w].empty() ? "" : ",") + std::string("{OUT}/") + sub;
      }
    }
    fig.plot.insert(fig.plot.end(), {"--fixed", dirs[0], "--sliding", dirs[1]});
    f.push_back(fig);
  }
  f.push_back(
      {"fig2_9_step_adjustment",
       "Figure 2.9: planned DCM of Table 2.1 plan 1 with the steps free and fixed "
       "(R_f = 1e6), footholds of both",
       {plan("plan_1", "steps_free"), plan("plan_1_fixed_steps", "steps_fixed")},
       {ch2, "plan_pair", "{OUT}/steps_free", "{OUT}/steps_fixed", "{OUT}/step_adjustment"}});
  f.push_back({"fig2_9b_push_step_adjustment",
               "Closed-loop companion of Figure 2.9: 210 N lateral push with and without step "
               "adjustment (CMP on the CoP)",
               {sim("escher_mpc_push_lateral_210n_no_cmp", "with_adjustment"),
                sim("escher_mpc_push_lateral_210n_no_cmp_fixed_steps", "fixed_steps")},
               {ch2, "overlay", "{OUT}/with_adjustment", "{OUT}/fixed_steps",
                "{OUT}/step_adjustment", "--labels", "with_adjustment,fixed_steps", "--title",
                "Figure 2.9 analog: 210 N lateral push, with and without step adjustment"}});
  f.push_back({"fig2_23_vrp_cmp",
               "Figure 2.23: 270 N forward push, VRP and CMP leaving the support (CMP margin)",
               {sim("escher_mpc_push_forward_270n", "run")},
               {ch2, "vrp_cmp", "{OUT}/run", "{OUT}/vrp_cmp"}});
  f.push_back({"fig2_24_dcm_prediction",
               "Figure 2.24: predicted initial DCM of each solve against the DCM when it takes "
               "effect (0.5 m walk)",
               {sim("escher_mpc_walk_0.5m", "with_prediction"),
                sim("escher_mpc_walk_0.5m_no_prediction", "without_prediction")},
               {ch2, "prediction", "{OUT}/with_prediction", "{OUT}/without_prediction",
                "{OUT}/dcm_prediction"}});
  f.push_back({"fig2_25_footholds",
               "Figure 2.25: footholds with and without DCM prediction in one figure",
               {sim("escher_mpc_walk_0.5m", "with_prediction"),
                sim("escher_mpc_walk_0.5m_no_prediction", "without_prediction")},
               {ch2, "overlay", "{OUT}/with_prediction", "{OUT}/without_prediction",
                "{OUT}/footholds", "--labels", "with_prediction,without_prediction", "--title",
                "Figure 2.25 analog: 0.5 m walk, feet with (black) and without (blue) DCM "
                "prediction"}});
}

// The chapter 5 figures drawn by scripts/plot_fullbody.py from rigid-body runs (the full stack:
// walking controller -> whole-body controller -> rigid-body simulator).
void add_chapter5_figures(std::vector<Figure>& f, const std::string& data,
                          const std::string& scripts) {
  const std::string script = scripts + "/plot_fullbody.py";
  const auto sim = [&](const std::string& config, const std::string& sub) {
    return std::vector<std::string>{"sim", data + "/sims/" + config + ".yaml", "--out",
                                    "{OUT}/" + sub, "--no-plot"};
  };
  f.push_back({"fig5_11_knee_height",
               "Figure 5.11: knee angles and CoM height, straight-leg walk against the bent-leg "
               "one (rigid body)",
               {sim("atlas_wbc_walk", "straight"), sim("atlas_wbc_walk_bent", "bent")},
               {script, "knee_height", "{OUT}/straight", "{OUT}/bent", "{OUT}/knee_height"}});
  f.push_back({"fig5_12_stairs",
               "Figure 5.12: up five 0.19685 m stairs, side view and knees (rigid body)",
               {sim("atlas_wbc_stairs", "run")},
               {script, "stairs", "{OUT}/run", "{OUT}/stairs"}});
  f.push_back({"fig5_push_recovery",
               "Push recovery on the full body: 350 N lateral push in swing, stepped out "
               "(rigid body)",
               {sim("atlas_wbc_push_lateral", "run")},
               {script, "push", "{OUT}/run", "{OUT}/push"}});
}

std::vector<Figure> figure_set(const std::string& data, const std::string& scripts) {
  const std::string atlas_weight = "1530.36";  // 156 kg x 9.81 m/s^2
  std::vector<Figure> f;
  for (int k = 1; k <= 3; ++k)
    f.push_back({"fig2_" + std::to_string(8 + k) + "_mpc_plan_" + std::to_string(k),
                 "Figure 2." + std::to_string(8 + k) + ": MPC footstep plan, Table 2.1 row " +
                     std::to_string(k),
                 {{"plan", data + "/mpc/plan_" + std::to_string(k) + ".yaml", "--out", "{OUT}"}},
                 {}});
  const std::vector<std::pair<std::string, std::string>> sims{
      {"fig2_13_mpc_walk", "escher_mpc_walk_0.5m"},
      {"fig2_14_mpc_turn", "escher_mpc_turn"},
      {"fig2_15_mpc_cinder_blocks", "escher_mpc_cinder_blocks"},
      {"fig2_19_mpc_push_lateral", "escher_mpc_push_lateral_210n"},
      {"fig2_20_mpc_push_two", "escher_mpc_push_lateral_180n_forward_220n"},
      {"fig2_21_mpc_push_forward", "escher_mpc_push_forward_270n"},
  };
  const std::vector<std::string> sim_titles{"Figure 2.13: walking, DCM/VRP traces",
                                            "Figure 2.14: turning",
                                            "Figure 2.15: cinder blocks",
                                            "Figure 2.19: 210 N lateral push recovery",
                                            "Figure 2.20: 180 N lateral + 220 N forward push",
                                            "Figure 2.21: 270 N forward push recovery"};
  for (std::size_t i = 0; i < sims.size(); ++i)
    f.push_back({sims[i].first,
                 sim_titles[i],
                 {{"sim", data + "/sims/" + sims[i].second + ".yaml", "--out", "{OUT}"}},
                 {}});
  add_chapter2_overlays(f, data, scripts);
  const std::vector<std::vector<std::string>> sweeps{
      {"fig3_8_push_variants", "Figure 3.8: max push, feedback variants", "variant",
       "speed,plan.step_length"},
      {"fig3_9_angular_momentum", "Figure 3.9: max push, angular momentum on/off",
       "controller.angular_momentum", "variant"},
      {"fig3_10_speed_up", "Figure 3.10: max push, dynamics vs optimization speed-up",
       "controller.speed_up", "speed,controller.angular_momentum"},
      {"fig3_11_step_adjustment", "Figure 3.11: max push, simple vs plan-inversion adjustment",
       "variant", "speed,plan.step_length"},
  };
  for (const auto& s : sweeps)
    f.push_back({s[0],
                 s[1],
                 {{"sweep", data + "/sweeps/" + s[0] + ".yaml", "--out", "{OUT}", "--resume",
                   "--progress", "lines"}},
                 {scripts + "/plot_push_polar.py", "{OUT}/results.csv", "{OUT}/" + s[0], "--series",
                  s[2], "--panels", s[3], "--scale", atlas_weight, "--unit", "body weights",
                  "--bound", "capture_bound_push_n", "--title", s[1]}});
  f.push_back({"fig4_7_timing",
               "Figure 4.7: step timing for a knee bound, 0.2/0.4/0.6 m steps",
               {{"timing", data + "/timing/slow_0.2m.yaml", data + "/timing/slow_0.4m.yaml",
                 data + "/timing/slow_0.6m.yaml", "--max-knee-bend",
                 "0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0,1.1,1.2,1.3,1.4", "--out", "{OUT}"}},
               {}});
  // Chapter 4, Figures 4.3-4.5 analogs: the feasibility geometry of flat and stair touchdowns
  // and the adjusted timings walked in the reduced-order loop (docs/step_timing.md).
  {
    const std::vector<std::string> geometry{"timing",
                                            data + "/timing/slow_0.6m.yaml",
                                            data + "/timing/slow_stairs_0.15m.yaml",
                                            "--max-knee-bend",
                                            "0.6,1.0",
                                            "--step",
                                            "all",
                                            "--geometry",
                                            "--no-plot",
                                            "--out",
                                            "{OUT}"};
    const std::vector<std::string> panels{"slow_0.6m:0:0.6", "slow_stairs_0.15m:0",
                                          "slow_stairs_0.15m:4"};
    std::vector<std::string> sections{scripts + "/plot_timing_geometry.py", "sections", "{OUT}",
                                      "1.0"};
    std::vector<std::string> regions{scripts + "/plot_timing_geometry.py", "regions", "{OUT}",
                                     "1.0"};
    sections.insert(sections.end(), panels.begin(), panels.end());
    regions.insert(regions.end(), panels.begin(), panels.end());
    f.push_back({"fig4_3_hip_region",
                 "Figure 4.3: hip feasible region between the feet, flat and stairs up/down",
                 {geometry},
                 sections});
    f.push_back({"fig4_4_com_region",
                 "Figure 4.4: CoM feasibility region and adjustment, flat and stairs up/down",
                 {geometry},
                 regions});
    std::string configs;
    for (const char* plan : {"0.6m", "stairs"})
      for (const char* c : {"icp", "mpc"})
        for (const char* kind : {"nominal", "adjusted"})
          configs += (configs.empty() ? "" : ",") + data + "/sims/atlas_" + c + "_timing_" + plan +
                     "_" + kind + ".yaml";
    // The MPC on the timing optimized for its own reference (fmpc timing --reference mpc).
    for (const char* plan : {"0.6m", "stairs"})
      configs += "," + data + "/sims/atlas_mpc_timing_" + plan + "_mpc_adjusted.yaml";
    f.push_back({"fig4_5_timing_loop",
                 "Figure 4.5: walking with nominal vs adjusted timing (knee bend in the loop)",
                 {{"timing", data + "/timing/slow_0.6m.yaml", "--max-knee-bend", "0.6", "--loop",
                   configs, "--no-plot", "--out", "{OUT}"}},
                 {scripts + "/plot_timing_loop.py", "{OUT}", "0.6", "1.0"}});
  }
  for (const char* plan :
       {"straight_4x0.2m", "turning_8x0.2rad", "stairs_3x0.3m", "cinder_blocks_8"})
    f.push_back({std::string("icp_plan_") + plan,
                 std::string("ICP/CMP reference of ") + plan + " (chapters 3-4 planner)",
                 {{"plan-icp", data + "/plans/" + plan + ".yaml", "--out", "{OUT}"}},
                 {}});
  f.push_back({"capturability",
               "N-step capture margins (Koolen et al.) over step time, reach, foot, CMP margin",
               {{"sweep", data + "/sweeps/capturability_atlas.yaml", "--out", "{OUT}", "--resume",
                 "--progress", "lines"}},
               {scripts + "/plot_capturability.py", "{OUT}/results.csv", "{OUT}/capturability"}});
  add_chapter5_figures(f, data, scripts);
  return f;
}

std::vector<std::string> substitute(const std::vector<std::string>& args, const std::string& out) {
  std::vector<std::string> r;
  for (std::string a : args) {
    for (std::size_t p = a.find("{OUT}"); p != std::string::npos; p = a.find("{OUT}"))
      a.replace(p, 5, out);
    r.push_back(a);
  }
  return r;
}

std::string shell_line(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) {
    const bool plain = a.find_first_of(" '\"$\\;&|<>*?()") == std::string::npos && !a.empty();
    s += (s.empty() ? "" : " ") + (plain ? a : "'" + a + "'");
  }
  return s;
}

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  if (!fs::exists(dir)) return names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".png" || ext == ".svg" || ext == ".csv" || ext == ".json"))
      names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

int cmd_figures(const CommandArgs& args, std::ostream& out, std::ostream& err) {
  Args a;
  a.option("out", true, "output folder (created if missing); required")
      .option("only", true, "comma list of figure ids (default: all; see --list)")
      .option("jobs", true, "threads for the sweeps (default: hardware threads)")
      .option("python", true, "interpreter with matplotlib (default /usr/bin/python3)")
      .option("list", false, "print the figure ids and exit")
      .option("help", false, "show this help");
  if (wants_help(args)) {
    out << kFiguresUsage << a.describe();
    return 0;
  }
  a.parse(args);
  const std::string scripts = scripts_dir().string();
  const std::string data = (fs::path(scripts).parent_path() / "data").string();
  const std::vector<Figure> all = figure_set(data, scripts);
  if (a.has("list")) {
    for (const Figure& f : all) out << f.id << "  " << f.what << "\n";
    return 0;
  }
  if (!a.has("out")) throw UsageError("--out DIR is required");
  if (!a.positional().empty()) throw UsageError("unexpected argument '" + a.positional()[0] + "'");
  std::set<std::string> only;
  if (a.has("only")) {
    std::stringstream ss(a.get("only", ""));
    for (std::string id; std::getline(ss, id, ',');) {
      if (std::none_of(all.begin(), all.end(), [&](const Figure& f) { return f.id == id; }))
        throw UsageError("--only: unknown figure '" + id + "' (see --list)");
      only.insert(id);
    }
  }
  const std::string python = a.get("python", "/usr/bin/python3");
  const int hw = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  const std::string jobs = std::to_string(a.get_int("jobs", hw));
  const fs::path root = a.get("out", "");
  fs::create_directories(root);

  std::ostringstream index;
  index << "# Figure set\n\nMade by `fmpc figures --out " << root.string()
        << "`. Each figure's folder holds its PNG/SVG, the CSV/JSON it was drawn from and "
           "`log.txt`.\n\n| id | figure | status | files | command |\n|---|---|---|---|---|\n";
  int failed = 0, made = 0;
  for (const Figure& f : all) {
    if (!only.empty() && only.count(f.id) == 0) continue;
    const fs::path dir = root / f.id;
    fs::create_directories(dir);
    const fs::path log = dir / "log.txt";
    err << "figures: " << f.id << " ..." << std::flush;
    const auto t0 = std::chrono::steady_clock::now();
    int code = 0;
    std::string command;
    for (const std::vector<std::string>& c : f.commands) {
      std::vector<std::string> cmd = substitute(c, dir.string());
      if (cmd.front() == "sweep") {
        cmd.push_back("--jobs");
        cmd.push_back(jobs);
      }
      command += (command.empty() ? "fmpc " : " && fmpc ") + shell_line(cmd);
      std::ofstream lout(log, std::ios::app);
      lout << "$ fmpc " << shell_line(cmd) << "\n";
      code = run_cli(cmd, lout, lout);
      if (code != 0) break;
    }
    if (code == 0 && !f.plot.empty()) {
      std::vector<std::string> plot = substitute(f.plot, dir.string());
      plot.insert(plot.begin(), python);
      { std::ofstream(log, std::ios::app) << "$ " << shell_line(plot) << "\n"; }
      code = run_process(plot, log.string());
      command += " && " + shell_line(plot);
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::vector<std::string> files = files_in(dir);
    const bool has_png = std::any_of(files.begin(), files.end(), [](const std::string& n) {
      return n.size() > 4 && n.substr(n.size() - 4) == ".png";
    });
    const bool ok = code == 0 && has_png;
    (ok ? made : failed) += 1;
    err << (ok ? " done" : " FAILED (exit " + std::to_string(code) + ", see log.txt)") << " ("
        << std::fixed << std::setprecision(1) << s << " s)\n";
    std::string listed;
    for (const std::string& n : files) listed += (listed.empty() ? "" : ", ") + n;
    index << "| " << f.id << " | " << f.what << " | "
          << (ok ? "made" : "**not made** (exit " + std::to_string(code) + ", log.txt)") << " | "
          << listed << " | `" << command << "` |\n";
  }
  {
    std::ofstream idx(root / "index.md");
    idx << index.str();
  }
  out << "figures: " << made << " made, " << failed
      << " not made; index: " << (root / "index.md").string() << "\n";
  return failed == 0 ? 0 : 1;
}

}  // namespace fmpc::experiments
