// The MIQCPs the MPC exports in closed loop (--export-cbf, MpcControllerOptions::export_cbf_dir)
// on the stairs and cinder-block walks, checked independently of the loop. The CBF files read
// back and solved by our branch-and-bound as `fmpc solve` does give the file's optimum to 1e-8,
// which lies in the interval [bound, objective] the loop's own solve proved (the loop stops at
// a gap of 1e-6 relative to the objective itself, mpc::default_bnb_settings, and its objectives
// are within that of the optimum). For windows of m = 2 and 3 (separate and
// shared sin/cos binaries, 2.32-2.34) the optimum equals the best over the assignments of the
// binaries, each fixed convex problem solved by our interior point and by Ipopt
// (miqp::enumerate_binaries), to 1e-6 relative, and the two enumerations agree per assignment.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/cbf_reader.hpp"
#include "fmpc/miqp/enumerate_binaries.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/mpc/mpc_problem.hpp"
#include "fmpc/mpc/walking_controller.hpp"

namespace fmpc::mpc {
namespace {

namespace fe = fmpc::experiments;
namespace fs = std::filesystem;
using reachability::SinCosBinaries;

// One problem the loop built and solved, and the file it was exported to.
struct Exported {
  fs::path file;
  MpcProblem problem;
  miqp::MipStatus status = miqp::MipStatus::numerical_error;
  double loop_objective = 0.0;
  double loop_bound = 0.0;  ///< the loop's proven lower bound (MpcSolution::best_bound)
  long loop_nodes = 0;
  Eigen::VectorXd loop_x;        ///< the loop's solution vector
  double omega_departure = 0.0;  ///< max over the window of |ω/ω_0 − 1| (ω_0 = √(g/z_0))
};

struct ExportedRun {
  std::vector<Exported> problems;
  double plan_duration = 0.0;
};

// Runs the whole closed-loop walk of data/sims/NAME with a window of m steps and the given
// sin/cos binaries, every MIQCP exported as CBF into `dir`; returns what each solve saw.
ExportedRun run_and_export(const std::string& name, int m, SinCosBinaries binaries,
                           const fs::path& dir) {
  const fe::ClosedLoopConfig c =
      fe::load_closed_loop_config(std::string(FMPC_SOURCE_DIR) + "/data/sims/" + name);
  EXPECT_NE(c.mpc(), nullptr) << name;
  MpcControllerOptions o = *c.mpc();
  o.settings.weights.steps = m;
  o.settings.options.binaries = binaries;
  o.export_cbf_dir = dir.string();
  MpcWalkingController ctl(o, c.terrain);
  const double omega0 = std::sqrt(dynamics::kGravity / c.robot.com_height);
  std::vector<Exported> out;
  // The controller names its files mpc_NNNNN.cbf by the count of problems observed, in order.
  ctl.set_observer([&](const MpcProblem& p, const MpcSolution& sol, const SolveRecord&) {
    char file[32];
    std::snprintf(file, sizeof(file), "mpc_%05zu.cbf", out.size());
    Exported e;
    e.file = dir / file;
    e.problem = p;
    e.status = sol.status;
    e.loop_objective = sol.objective;
    e.loop_bound = sol.best_bound;
    e.loop_nodes = sol.nodes;
    e.loop_x = sol.x;
    for (Eigen::Index k = 0; k < p.omega().size(); ++k)
      e.omega_departure = std::max(e.omega_departure, std::abs(p.omega()(k) / omega0 - 1.0));
    out.push_back(std::move(e));
  });
  fe::RunOptions ro;
  ro.record_timeseries = false;
  ro.measure_timings = false;
  const fe::ClosedLoopResult r = fe::run_closed_loop(c, ctl, ro);
  EXPECT_FALSE(r.summary.fell) << name << " m " << m;
  EXPECT_EQ(r.summary.failed_solves, 0) << name << " m " << m;
  return ExportedRun{std::move(out), c.plan.duration()};
}

// Three full-window problems of a run: the first (the start-up solve, the largest cost of the
// walk), the costliest after the first second (mid-walk, a transfer onto a new tier) and the
// costliest in the second half of the plan (the way down).
std::vector<const Exported*> pick(const std::vector<Exported>& run, std::size_t m,
                                  double duration) {
  std::vector<const Exported*> out;
  auto costliest_after = [&](double t) {
    const Exported* best = nullptr;
    for (const Exported& e : run) {
      if (e.problem.steps.size() != m || e.status != miqp::MipStatus::optimal) continue;
      if (e.problem.t0 < t || std::find(out.begin(), out.end(), &e) != out.end()) continue;
      if (!best || e.loop_objective > best->loop_objective) best = &e;
    }
    if (best) out.push_back(best);
  };
  costliest_after(0.0);
  costliest_after(1.0);
  costliest_after(0.5 * duration);
  return out;
}

// B&B settings whose gap closes far below the 1e-6 relative agreement checked (the relative
// gap is measured against max(1, |objective − r|), so it is absolute for these small costs).
miqp::BnbSettings exact_bnb() {
  miqp::BnbSettings s;
  s.rel_gap = 1e-12;
  s.abs_gap = 1e-13;
  s.ipm.eps_abs = 1e-11;
  s.ipm.eps_rel = 1e-11;
  return s;
}

// The convex solvers of the enumeration at tight tolerances, tightest first: for an assignment
// that stops short of `solved` at one tolerance (the iterates stall there on some), the next,
// all far below the 1e-6 relative agreement checked. Ipopt starts at 1e-11; our IPM at 1e-10
// (at 1e-11 three quarters of its solves stall at about 2e-11). `levels` counts the
// assignments solved (or, IPM only, certified infeasible) at each tolerance.
constexpr double kTolerances[4] = {1e-11, 1e-10, 1e-9, 1e-8};

struct TightSolver {
  bool ipopt = false;
  std::array<long, 4>* levels = nullptr;
  double* seconds = nullptr;  ///< accumulated wall-clock time of the solves (for the report)
  miqp::Result operator()(const miqp::Problem& p) const {
    const auto start = std::chrono::steady_clock::now();
    miqp::Result r = solve(p);
    if (seconds)
      *seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  }
  miqp::Result solve(const miqp::Problem& p) const {
    miqp::Result r;
    for (int k = ipopt ? 0 : 1; k < 4; ++k) {
      if (ipopt) {
        miqp::IpoptSettings s;
        s.tol = kTolerances[k];
        r = miqp::solve_ipopt(p, s);
      } else {
        miqp::IpmSettings s;
        s.eps_abs = s.eps_rel = kTolerances[k];
        r = miqp::solve_ipm(p, s);
      }
      if (r.status == miqp::Status::solved ||
          (!ipopt && r.status == miqp::Status::primal_infeasible)) {
        ++(*levels)[static_cast<std::size_t>(k)];
        break;
      }
    }
    return r;
  }
};

// Index of the family whose first variable is `first` (-1 when none).
int family_starting_at(const std::vector<miqp::BinaryFamily>& fams, int first) {
  for (std::size_t f = 0; f < fams.size(); ++f)
    if (fams[f].one_hot && fams[f].vars.front() == first) return static_cast<int>(f);
  return -1;
}

// The families the exported file holds are the problem's segment families: per window step
// with a rotation, its S and C families (separate) or its one family (shared), each of L
// consecutive binaries in segment order. Returns, per such step, the (S, C) family indices
// (C = S when shared).
std::vector<std::pair<int, int>> segment_families(const std::vector<miqp::BinaryFamily>& fams,
                                                  const MpcProblem& mp, SinCosBinaries binaries) {
  std::vector<std::pair<int, int>> out;
  std::size_t expected = 0;
  for (std::size_t i = 0; i < mp.steps.size(); ++i) {
    const StepVars& v = mp.steps[i];
    if (v.first_binary < 0) continue;
    const int L = mp.sin_cos[i].segments();
    const int s = family_starting_at(fams, v.first_binary);
    const int c =
        binaries == SinCosBinaries::separate ? family_starting_at(fams, v.first_binary + L) : s;
    EXPECT_GE(s, 0);
    EXPECT_GE(c, 0);
    if (s < 0 || c < 0) return {};
    for (int f : {s, c}) {
      EXPECT_EQ(static_cast<int>(fams[static_cast<std::size_t>(f)].vars.size()), L);
      for (int l = 0; l < L; ++l)
        EXPECT_EQ(fams[static_cast<std::size_t>(f)].vars[static_cast<std::size_t>(l)],
                  fams[static_cast<std::size_t>(f)].vars.front() + l);
    }
    out.emplace_back(s, c);
    expected += binaries == SinCosBinaries::separate ? 2 : 1;
  }
  EXPECT_EQ(fams.size(), expected) << "every binary of the file is a segment binary";
  return out;
}

// Pruning of separate S and C binaries, exact by the segment structure (2.32-2.34, the rows of
// reachability::add_piecewise_sin_cos): with S_l = 1 the yaw lies in segment l, [φ_l, φ_{l+1}],
// and with C_k = 1 in segment k. For |l − k| >= 2 the two segments are disjoint: infeasible.
// For |l − k| = 1 the yaw is their common breakpoint φ, where both chords of sin (and of cos)
// pass through sin φ (cos φ); that point, with the same continuous values, is feasible for
// S_l = C_l = 1 too (the unselected segments' big-M rows admit every point of the exact
// disjunction), so that assignment's optimum is no higher. The minimum over all assignments is
// therefore attained with S and C on the same segment: the L diagonal choices per step are
// kept (L^r instead of L^{2r} assignments for r rotating steps). The test below checks this on
// a problem enumerated in full.
std::function<bool(const std::vector<int>&)> same_segment(
    const std::vector<std::pair<int, int>>& pairs) {
  return [pairs](const std::vector<int>& choice) {
    for (const auto& [s, c] : pairs)
      if (choice[static_cast<std::size_t>(s)] != choice[static_cast<std::size_t>(c)]) return false;
    return true;
  };
}

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

struct Case {
  std::string config;
  int m;
  SinCosBinaries binaries;
};

// Names the case in test output (config, m, binaries) instead of its bytes.
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.config << " m = " << c.m << " " << to_string(c.binaries);
}

class ExportedMiqcp : public ::testing::TestWithParam<Case> {};

TEST_P(ExportedMiqcp, FileGivesTheLoopsObjectiveAndEnumerationByIpmAndIpoptAgrees) {
  const Case& cs = GetParam();
  const fs::path dir =
      fs::temp_directory_path() / ("fmpc_exported_miqcp_" + std::to_string(::getpid()) + "_" +
                                   std::to_string(cs.m) + std::string(to_string(cs.binaries)));
  fs::remove_all(dir);
  const ExportedRun run = run_and_export(cs.config, cs.m, cs.binaries, dir);
  const std::vector<const Exported*> picked =
      pick(run.problems, static_cast<std::size_t>(cs.m), run.plan_duration);
  ASSERT_EQ(picked.size(), 3u) << "full windows of m = " << cs.m;
  // For m = 3 the start-up and the way down (Ipopt's 25 solves per problem are most of the
  // time); the mid-walk problem of the cinder blocks is enumerated in full by the pruning test.
  const std::vector<const Exported*> checked =
      cs.m == 2 ? picked : std::vector<const Exported*>{picked[0], picked[2]};
  for (const Exported* e : checked) {
    ASSERT_TRUE(fs::exists(e->file)) << e->file;
    // The time-varying ω of the terrain's height changes is in the problem (2.11, 2.21).
    EXPECT_GT(e->omega_departure, 0.05) << e->file;
    const miqp::Problem back = miqp::read_cbf(e->file.string());
    ASSERT_EQ(back.num_vars(), e->problem.problem.num_vars() + 1);  // + the epigraph variable
    const auto t0 = std::chrono::steady_clock::now();
    // (a) The file solved as `fmpc solve FILE` does (miqp's default settings) and at tight gaps.
    const miqp::BnbResult dflt = miqp::solve_bnb(back);
    const miqp::BnbResult tight = miqp::solve_bnb(back, exact_bnb());
    ASSERT_EQ(dflt.status, miqp::MipStatus::optimal) << e->file;
    ASSERT_EQ(tight.status, miqp::MipStatus::optimal) << e->file;
    EXPECT_LE(back.constraint_violation(tight.x).scaled, 1e-8) << e->file;
    // (b) Every assignment of the binaries, each fixed problem by our IPM and by Ipopt.
    const std::vector<miqp::BinaryFamily> fams = miqp::binary_families(back);
    const auto pairs = segment_families(fams, e->problem, cs.binaries);
    ASSERT_FALSE(pairs.empty());
    miqp::BinaryEnumerationSettings es;
    if (cs.binaries == SinCosBinaries::separate) es.keep = same_segment(pairs);
    std::array<long, 4> ipm_levels{}, ipopt_levels{};
    double ipm_s = 0.0, ipopt_s = 0.0;
    const miqp::BinaryEnumeration by_ipm =
        miqp::enumerate_binaries(back, TightSolver{false, &ipm_levels, &ipm_s}, es);
    const miqp::BinaryEnumeration by_ipopt =
        miqp::enumerate_binaries(back, TightSolver{true, &ipopt_levels, &ipopt_s}, es);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const long kept = by_ipm.assignments - by_ipm.skipped;
    // How far the loop's steps are from the file's optimal ones (reported).
    double step_gap = 0.0;
    for (const StepVars& v : e->problem.steps)
      step_gap = std::max(
          step_gap, std::hypot(e->loop_x[v.px] - tight.x[v.px], e->loop_x[v.py] - tight.x[v.py]));
    // Per assignment: both solvers agree where both solved it; every kept assignment is solved
    // by at least one of them or certified infeasible by the IPM (Ipopt's "infeasible" is a
    // local verdict without a certificate), so the union covers the whole enumeration.
    long both = 0, uncovered = 0;
    double worst_pair = 0.0, best_union = std::numeric_limits<double>::infinity();
    for (long k = 0; k < by_ipm.assignments; ++k) {
      const std::size_t u = static_cast<std::size_t>(k);
      if (es.keep && !es.keep(by_ipm.choice_of(k))) continue;
      const miqp::Status a = by_ipm.statuses[u], b = by_ipopt.statuses[u];
      const bool a_ok = a == miqp::Status::solved || a == miqp::Status::primal_infeasible;
      const bool b_ok = b == miqp::Status::solved;
      if (!a_ok && !b_ok) ++uncovered;
      if (a_ok && b_ok) {
        ++both;
        EXPECT_EQ(a, b) << e->file << " assignment " << k;
        worst_pair = std::max(worst_pair, rel(by_ipm.objectives[u], by_ipopt.objectives[u]));
      }
      for (double v : {by_ipm.objectives[u], by_ipopt.objectives[u]})
        if (std::isfinite(v)) best_union = std::min(best_union, v);
    }
    std::printf(
        "%s m %d %s %s (t0 %.2f s, %ld loop nodes, steps %.1e m from the optimum): loop %.10e "
        "(bound %.10e), fmpc solve "
        "%.10e, tight B&B %.10e, enumeration IPM %.10e, Ipopt %.10e; assignments %ld, kept %ld "
        "(IPM solved %ld infeasible %ld failed %ld; Ipopt solved %ld infeasible %ld failed %ld; "
        "both %ld); rel. diff. to tight B&B: loop %.1e, fmpc solve %.1e, IPM %.1e, Ipopt %.1e; "
        "IPM vs Ipopt per assignment max %.1e; IPM at 1e-11/1e-10/1e-9/1e-8: %ld/%ld/%ld/%ld, "
        "Ipopt %ld/%ld/%ld/%ld; %.2f s (IPM %.2f s, Ipopt %.2f s)\n",
        cs.config.c_str(), cs.m, std::string(to_string(cs.binaries)).c_str(),
        e->file.filename().c_str(), e->problem.t0, e->loop_nodes, step_gap, e->loop_objective,
        e->loop_bound, dflt.objective, tight.objective, by_ipm.objective, by_ipopt.objective,
        by_ipm.assignments, kept, by_ipm.solved, by_ipm.infeasible, by_ipm.failed, by_ipopt.solved,
        by_ipopt.infeasible, by_ipopt.failed, both, rel(e->loop_objective, tight.objective),
        rel(dflt.objective, tight.objective), rel(by_ipm.objective, tight.objective),
        rel(by_ipopt.objective, tight.objective), worst_pair, ipm_levels[0], ipm_levels[1],
        ipm_levels[2], ipm_levels[3], ipopt_levels[0], ipopt_levels[1], ipopt_levels[2],
        ipopt_levels[3], secs, ipm_s, ipopt_s);
    EXPECT_EQ(uncovered, 0) << e->file;
    EXPECT_LE(worst_pair, 1e-6) << e->file;
    // Each solver alone finds the optimum, at the same assignment.
    EXPECT_NEAR(by_ipm.objective, tight.objective, 1e-6 * tight.objective) << e->file;
    EXPECT_NEAR(by_ipopt.objective, tight.objective, 1e-6 * tight.objective) << e->file;
    EXPECT_EQ(by_ipm.choice, by_ipopt.choice) << e->file;
    EXPECT_NEAR(best_union, tight.objective, 1e-6 * tight.objective) << e->file;
    // `fmpc solve` gives the file's optimum.
    EXPECT_NEAR(dflt.objective, tight.objective, 1e-8 * tight.objective) << e->file;
    // The loop's solve (its own gap: 1e-6 relative to |objective|) proved an interval that
    // holds the file's optimum, and its objective is within that gap of the optimum.
    EXPECT_LE(e->loop_bound, tight.objective * (1.0 + 1e-8)) << e->file;
    EXPECT_GE(e->loop_objective, tight.objective * (1.0 - 1e-8)) << e->file;
    EXPECT_LE(e->loop_objective - tight.objective, 1e-6 * tight.objective) << e->file;
  }
  fs::remove_all(dir);
}

// The pruning of same_segment checked on an exported problem enumerated in full: with separate
// S and C binaries every assignment whose S and C segments are two or more apart is certified
// infeasible, every adjacent one costs at least the best diagonal one of its step, and the
// minimum over all L^4 assignments is the minimum over the L^2 kept ones.
TEST(ExportedMiqcpPruning, SegmentPruningIsExactOnAFullEnumeration) {
  const fs::path dir =
      fs::temp_directory_path() / ("fmpc_exported_miqcp_pruning_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const ExportedRun run =
      run_and_export("escher_mpc_cinder_blocks.yaml", 3, SinCosBinaries::separate, dir);
  const std::vector<const Exported*> picked = pick(run.problems, 3, run.plan_duration);
  ASSERT_GE(picked.size(), 2u);
  const Exported& e = *picked[1];  // mid-walk
  const miqp::Problem back = miqp::read_cbf(e.file.string());
  const std::vector<miqp::BinaryFamily> fams = miqp::binary_families(back);
  const auto pairs = segment_families(fams, e.problem, SinCosBinaries::separate);
  ASSERT_EQ(pairs.size(), 2u);
  std::array<long, 4> levels{};
  const miqp::BinaryEnumeration full = miqp::enumerate_binaries(back, TightSolver{false, &levels});
  const int L = fams.front().choices();
  ASSERT_EQ(full.assignments, static_cast<long>(std::pow(L, 4)));
  EXPECT_EQ(full.failed, 0);
  double best_kept = std::numeric_limits<double>::infinity();
  long far = 0, adjacent = 0;
  const auto keep = same_segment(pairs);
  for (long code = 0; code < full.assignments; ++code) {
    const std::vector<int> c = full.choice_of(code);
    const std::size_t u = static_cast<std::size_t>(code);
    if (keep(c)) {
      ASSERT_EQ(full.statuses[u], miqp::Status::solved) << code;
      best_kept = std::min(best_kept, full.objectives[u]);
      continue;
    }
    int widest = 0;
    for (const auto& [sf, cf] : pairs)
      widest = std::max(
          widest, std::abs(c[static_cast<std::size_t>(sf)] - c[static_cast<std::size_t>(cf)]));
    if (widest >= 2) {
      ++far;
      EXPECT_EQ(full.statuses[u], miqp::Status::primal_infeasible) << code;
      continue;
    }
    ++adjacent;
    // Its diagonal neighbour: each step's C moved onto its S segment.
    std::vector<int> d = c;
    for (const auto& [sf, cf] : pairs)
      d[static_cast<std::size_t>(cf)] = d[static_cast<std::size_t>(sf)];
    long dcode = 0, radix = 1;
    for (std::size_t f = 0; f < d.size(); ++f) {
      dcode += d[f] * radix;
      radix *= fams[f].choices();
    }
    if (full.statuses[u] == miqp::Status::solved)
      EXPECT_GE(full.objectives[u], full.objectives[static_cast<std::size_t>(dcode)] * (1.0 - 1e-7))
          << code;
    else
      EXPECT_EQ(full.statuses[u], miqp::Status::primal_infeasible) << code;
  }
  std::printf(
      "%s: %ld assignments, %ld kept (diagonal), %ld adjacent, %ld two or more apart; solved "
      "%ld, infeasible %ld; full minimum %.12e, kept minimum %.12e\n",
      e.file.filename().c_str(), full.assignments, full.assignments - far - adjacent, adjacent, far,
      full.solved, full.infeasible, full.objective, best_kept);
  EXPECT_NEAR(full.objective, best_kept, 1e-9 * best_kept);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    StairsAndCinderBlocks, ExportedMiqcp,
    ::testing::Values(Case{"escher_mpc_stairs.yaml", 2, SinCosBinaries::separate},
                      Case{"escher_mpc_stairs.yaml", 3, SinCosBinaries::separate},
                      Case{"escher_mpc_stairs.yaml", 3, SinCosBinaries::shared},
                      Case{"escher_mpc_cinder_blocks.yaml", 2, SinCosBinaries::separate},
                      Case{"escher_mpc_cinder_blocks.yaml", 3, SinCosBinaries::separate},
                      Case{"escher_mpc_cinder_blocks.yaml", 3, SinCosBinaries::shared}),
    [](const ::testing::TestParamInfo<Case>& info) {
      const std::string c =
          info.param.config.find("stairs") != std::string::npos ? "Stairs" : "CinderBlocks";
      return c + "M" + std::to_string(info.param.m) +
             (info.param.binaries == SinCosBinaries::shared ? "Shared" : "Separate");
    });

}  // namespace
}  // namespace fmpc::mpc
