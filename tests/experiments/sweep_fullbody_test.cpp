// The closed_loop sweep case on the rigid body (data/sweeps/fullbody_push_base.yaml): a tiny
// push sweep end to end whose bisection bracket is confirmed by independent `fmpc sim` runs, a
// rigid-body case resumed from the journal without being recomputed, a case that cannot be
// built failing with its config error, and the reduced-order twin sharing the full body's
// capturability bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fmpc/dynamics/capturability_push_bound.hpp"
#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/sweep.hpp"
#include "fmpc/experiments/sweep_cases.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "support/files.hpp"
#include "support/sweep_runs.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

const std::string kSweeps = std::string(FMPC_SOURCE_DIR) + "/data/sweeps";
const std::string kBase = kSweeps + "/fullbody_push_base.yaml";

using fmpc_test::read_text;
using fmpc_test::TempDir;
using fmpc_test::with_single_push;

// A closed_loop sweep spec over the shipped base scenario written to dir/name: the kind and
// the base file, then `body` (its parameters and, where it has one, its bisection).
fs::path write_spec(const fs::path& dir, const std::string& name, const std::string& body) {
  const fs::path spec = dir / name;
  std::ofstream(spec) << "kind: closed_loop\nbase_file: " << kBase << "\n" << body;
  return spec;
}

// results.csv as rows of column -> text.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  const auto split = [](const std::string& s) {
    // The controller names are quoted and hold commas: honour the quotes.
    std::vector<std::string> out(1);
    bool quoted = false;
    for (char ch : s) {
      if (ch == '"') {
        quoted = !quoted;
      } else if (ch == ',' && !quoted) {
        out.emplace_back();
      } else {
        out.back() += ch;
      }
    }
    return out;
  };
  const std::vector<std::string> header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

int cli(const std::vector<std::string>& args, std::string* out_text = nullptr) {
  std::ostringstream o, e;
  const int rc = run_cli(args, o, e);
  if (out_text) *out_text = o.str() + e.str();
  if (rc != 0) ADD_FAILURE() << "fmpc " << args[0] << " exit " << rc << ": " << e.str();
  return rc;
}

// A `fmpc sim` config of the shipped base with the step adjustment variant and one push of
// `force` N toward `deg` (the base's `push` as a `pushes` element), the URDF path made absolute.
fs::path sim_config(const fs::path& dir, double force, double deg) {
  YAML::Node c = with_single_push(kBase, force, deg);
  c["robot"] = std::string(FMPC_SOURCE_DIR) + "/data/robots/atlas.urdf";
  c["controller"]["step_adjustment"] = "plan_inversion";
  const fs::path f = dir / ("push_" + std::to_string(static_cast<int>(deg)) + "_" +
                            std::to_string(static_cast<int>(std::lround(force))) + ".yaml");
  std::ofstream(f) << YAML::Dump(c);
  return f;
}

bool sim_fell(const fs::path& config, const fs::path& out) {
  cli({"sim", config.string(), "--out", out.string(), "--no-plot"});
  std::ifstream in(out / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  return j.at("fell").get<bool>();
}

// 1 variant x 2 directions with a coarse bisection: each row's bracket holds when the runs are
// repeated by `fmpc sim` from a config file (the config reader, the push on the base and the
// fall criteria of a plain run, not the sweep's own record): the found force is recovered and
// the smallest failing one falls.
TEST(SweepFullBody, TinyRigidBodySweepBracketIsConfirmedByFmpcSim) {
  const TempDir tmp;
  const fs::path dir = tmp.path();
  const fs::path spec =
      write_spec(dir, "tiny.yaml",
                 "parameters:\n"
                 "  variant:\n"
                 "    variants:\n"
                 "      step_adjustment: {controller: {step_adjustment: plan_inversion}}\n"
                 "  push.direction_deg: [0, 90]\n"
                 "bisection:\n"
                 "  name: max_push_n\n"
                 "  parameter: push.magnitude\n"
                 "  low: 0.0\n"
                 "  high: 1600.0\n"
                 "  tolerance: 200.0\n"
                 "  success: {field: fell, equals: false}\n"
                 "  fraction_of: capture_bound_push_n\n");
  const fs::path out = dir / "out";
  ASSERT_EQ(cli({"sweep", spec.string(), "--out", out.string(), "--jobs", "2"}), 0);
  const auto rows = read_csv(out / "results.csv");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) {
    ASSERT_EQ(row.at("max_push_n_status"), "bracketed") << row.at("push.direction_deg");
    EXPECT_EQ(row.at("simulator"), "rigid_body");
    EXPECT_EQ(row.count("error"), 0u);
    const double deg = std::stod(row.at("push.direction_deg"));
    const double lo = std::stod(row.at("max_push_n"));
    const double hi = std::stod(row.at("max_push_n_fail"));
    EXPECT_LE(hi - lo, 200.0);
    EXPECT_GT(lo, 0.0) << "the base walk with a small push must be recovered";
    // The bound exists for a single horizontal push in a swing, and the fraction is over it.
    const double bound = std::stod(row.at("capture_bound_push_n"));
    EXPECT_GT(bound, 0.0);
    EXPECT_NEAR(std::stod(row.at("max_push_n_fraction")), lo / bound, 1e-12);
    EXPECT_FALSE(sim_fell(sim_config(dir, lo, deg), dir / ("sim_lo_" + row.at("case"))))
        << deg << " deg at " << lo << " N";
    EXPECT_TRUE(sim_fell(sim_config(dir, hi, deg), dir / ("sim_hi_" + row.at("case"))))
        << deg << " deg at " << hi << " N";
  }
}

// A rigid-body sweep killed after its first case (the journal holds that line only) resumes
// by computing the second case alone, and its table is the uninterrupted run's, byte for byte.
TEST(SweepFullBody, ARigidBodyCaseResumesWithoutRecomputing) {
  const TempDir tmp;
  const fs::path dir = tmp.path();
  const fs::path spec =
      write_spec(dir, "two.yaml", "parameters:\n  push.magnitude: [100.0, 150.0]\n");
  const fs::path full = dir / "full";
  ASSERT_EQ(cli({"sweep", spec.string(), "--out", full.string(), "--jobs", "1"}), 0);
  const std::string journal = read_text(full / "journal.jsonl");
  const std::size_t first_end = journal.find('\n');
  ASSERT_NE(first_end, std::string::npos);
  ASSERT_NE(journal.find('\n', first_end + 1), std::string::npos) << "two journal lines";

  // The state of a run killed after the first fsynced case: its folder without the table.
  const fs::path cut = dir / "cut";
  fs::create_directories(cut);
  for (const char* f : {"manifest.json", "spec.yaml"})
    fs::copy_file(full / f, cut / f, fs::copy_options::overwrite_existing);
  std::ofstream(cut / "journal.jsonl", std::ios::binary) << journal.substr(0, first_end + 1);
  std::string printed;
  ASSERT_EQ(
      cli({"sweep", spec.string(), "--out", cut.string(), "--jobs", "1", "--resume"}, &printed), 0);
  EXPECT_NE(printed.find("1 cases computed, 1 resumed"), std::string::npos) << printed;
  EXPECT_EQ(read_text(cut / "results.csv"), read_text(full / "results.csv"));
  // The resumed invocation timed one case only: the other came from the journal.
  std::ifstream timings(cut / "timings.jsonl");
  int lines = 0;
  for (std::string line; std::getline(timings, line);) lines += line.empty() ? 0 : 1;
  EXPECT_EQ(lines, 1);
}

// A case whose plan the robot cannot reach is refused with the rigid-body reader's error before
// any case runs; run on its own, the case becomes a row with that error (the sweep goes on).
// The refusal leaves the spec intact: the case run after it still sees the base scenario.
TEST(SweepFullBody, ACaseThatCannotBeBuiltFailsWithItsConfigError) {
  const TempDir tmp;
  const fs::path dir = tmp.path();
  const fs::path spec =
      write_spec(dir, "reach.yaml", "parameters:\n  plan.step_length: [0.3, 0.9]\n");
  const SweepSpec s = load_sweep_spec(spec.string());
  try {
    validate_sweep(s, SweepCaseRegistry::builtin());
    ADD_FAILURE() << "accepted a plan out of reach";
  } catch (const ConfigError& e) {
    // The reader names the step (plan.steps[0]), not the swept key, so the error is at the
    // plan's line in the base scenario, with the case's parameters.
    EXPECT_EQ(e.file(), kBase);
    EXPECT_EQ(e.key(), "plan.steps[0]") << e.what();
    const std::string what = e.what();
    EXPECT_NE(what.find("within the robot's reach"), std::string::npos) << what;
    EXPECT_NE(what.find("case 1: plan.step_length=0.9"), std::string::npos) << what;
  }
  const SweepCaseKind& kind = *SweepCaseRegistry::builtin().find("closed_loop");
  const SweepRow row = run_sweep_case(s, kind, 1);
  const SweepValue* error = find_field(row.fields, "error");
  ASSERT_NE(error, nullptr);
  EXPECT_NE(std::get<std::string>(*error).find("within the robot's reach"), std::string::npos)
      << std::get<std::string>(*error);
}

// A shipped base scenario as a `fmpc sim` config with its `push` set to `force` N toward `deg`.
ClosedLoopConfig base_with_push(const std::string& file, double force, double deg) {
  return parse_closed_loop_config(with_single_push(file, force, deg), file, kSweeps);
}

// The reduced-order twin plans with the full body's reduced model (the URDF's mass and standing
// CoM height), so both simulators' rows divide by the same capturability bound.
TEST(SweepFullBody, TheReducedOrderTwinSharesTheFullBodysBound) {
  for (const double deg : {0.0, 135.0, 270.0}) {
    const ClosedLoopConfig rigid = base_with_push(kBase, 100.0, deg);
    const ClosedLoopConfig twin =
        base_with_push(kSweeps + "/fullbody_push_base_reduced.yaml", 100.0, deg);
    ASSERT_TRUE(rigid.rigid_body.has_value());
    ASSERT_FALSE(twin.rigid_body.has_value());
    // The twin's CoM height is the URDF's standing one rounded to 1e-5 m.
    EXPECT_NEAR(twin.robot.com_height, rigid.robot.com_height, 1e-5);
    EXPECT_DOUBLE_EQ(twin.robot.mass, rigid.robot.mass);
    const double dir = deg * std::numbers::pi / 180.0;
    const auto pa = capture_bound_problem(rigid, dir);
    const auto pb = capture_bound_problem(twin, dir);
    ASSERT_TRUE(pa && pb);
    EXPECT_EQ(pa->steps.size(), 4u);  // the pushed step 1 and the three after it
    const int n = static_cast<int>(pa->steps.size());
    const dynamics::PushBound ba = dynamics::max_capturable_push(*pa, n);
    const dynamics::PushBound bb = dynamics::max_capturable_push(*pb, n);
    ASSERT_TRUE(ba.capturable && bb.capturable);
    EXPECT_NEAR(ba.force, bb.force, 1e-3 * bb.force) << deg;
  }
}

// The shipped full-body spec and its twin are valid: every case builds (frames, reach, terrain)
// and both have 56 cases (7 variants x 8 directions); so is the checked search over directions.
TEST(SweepFullBody, ShippedSpecsAreValid) {
  for (const char* name : {"fullbody_push_variants.yaml", "fullbody_push_variants_reduced.yaml"}) {
    const std::string path = kSweeps + "/" + name;
    const SweepSpec spec = load_sweep_spec(path);
    EXPECT_EQ(spec.case_count(), 56u) << path;
    EXPECT_NO_THROW(validate_sweep(spec, SweepCaseRegistry::builtin())) << path;
  }
  // The checked search of the step adjustment variant in the 8 directions.
  const SweepSpec verify = load_sweep_spec(kSweeps + "/fullbody_push_verify_directions.yaml");
  EXPECT_EQ(verify.case_count(), 8u);
  ASSERT_TRUE(verify.bisection.has_value());
  EXPECT_EQ(verify.bisection->verify_count, 5);
  EXPECT_NO_THROW(validate_sweep(verify, SweepCaseRegistry::builtin()));
}

// Case `index` of a shipped spec as the closed_loop kind reads it: the case's scenario (with the
// bisection's push force when given) and its `push` made the only element of `pushes`.
ClosedLoopConfig shipped_case(const SweepSpec& spec, std::size_t index,
                              std::optional<double> force = std::nullopt) {
  YAML::Node c = sweep_case_config(spec, sweep_case(spec, index), force);
  YAML::Node pushes(YAML::NodeType::Sequence);
  pushes.push_back(c["push"]);
  c.remove("push");
  c["pushes"] = pushes;
  return parse_closed_loop_config(c, spec.base_file,
                                  fs::path(spec.base_file).parent_path().string());
}

// A case's swept value of `name` as text ("" when the case has no such parameter).
std::string parameter_of(const SweepSpec& spec, std::size_t index, const std::string& name) {
  const SweepCase c = sweep_case(spec, index);
  const SweepValue* v = find_field(c.parameters, name);
  return v ? sweep_value_text(*v) : std::string();
}

std::string variant_of(const SweepSpec& spec, std::size_t index) {
  return parameter_of(spec, index, "variant");
}

double direction_of(const SweepSpec& spec, std::size_t index) {
  return std::stod(parameter_of(spec, index, "push.direction_deg"));
}

// The first case of `variant` at `deg` degrees in a shipped spec.
std::size_t case_of(const SweepSpec& spec, const std::string& variant, double deg) {
  for (std::size_t i = 0; i < spec.case_count(); ++i)
    if (variant_of(spec, i) == variant && direction_of(spec, i) == deg) return i;
  ADD_FAILURE() << "no case " << variant << " at " << deg << " deg in " << spec.file;
  return 0;
}

// What each variant of Figure 3.8 switches on (dissertation section 3.6: feedback alone, with
// angular momentum, with swing speed-up, with step adjustment, with speed-up and step adjustment,
// and with all three), and the swing the speed-up may shorten down to.
struct VariantClaim {
  const char* name;
  bool angular_momentum;
  wbc::SpeedUpMode speed_up;
  wbc::StepAdjustmentMode step_adjustment;
};
constexpr wbc::SpeedUpMode kNoSpeedUp = wbc::SpeedUpMode::none;
constexpr wbc::SpeedUpMode kSpeedUp = wbc::SpeedUpMode::dynamics;
constexpr wbc::StepAdjustmentMode kFixed = wbc::StepAdjustmentMode::none;
constexpr wbc::StepAdjustmentMode kAdjust = wbc::StepAdjustmentMode::plan_inversion;
const VariantClaim kClaims[] = {
    {"feedback_only", false, kNoSpeedUp, kFixed},
    {"step_adjustment", false, kNoSpeedUp, kAdjust},
    {"step_adjustment_am", true, kNoSpeedUp, kAdjust},
    {"speed_up", false, kSpeedUp, kFixed},
    {"speed_up_step_adjustment", false, kSpeedUp, kAdjust},
    {"angular_momentum", true, kNoSpeedUp, kFixed},
    {"all", true, kSpeedUp, kAdjust},
};

// Every case of both shipped specs configures the strategies its variant names, the same ones
// on the full body and on the reduced-order twin (like for like), and the capturability bound
// the row divides by models the same strategies: the CMP allowed outside the soles (none without
// angular momentum, the robot's margin for the variant with it), footholds fixed at the plan
// without step adjustment, and a free touchdown of the pushed step only with the speed-up.
TEST(SweepFullBody, EachVariantConfiguresTheStrategiesItNamesOnBothSimulators) {
  std::map<std::string, std::string> names_on_full_body;
  for (const char* file : {"fullbody_push_variants.yaml", "fullbody_push_variants_reduced.yaml"}) {
    const SweepSpec spec = load_sweep_spec(kSweeps + "/" + file);
    std::map<std::string, int> seen;
    for (std::size_t i = 0; i < spec.case_count(); ++i) {
      const std::string variant = variant_of(spec, i);
      const VariantClaim* claim = nullptr;
      for (const VariantClaim& c : kClaims)
        if (variant == c.name) claim = &c;
      ASSERT_NE(claim, nullptr) << file << ": unexpected variant " << variant;
      ++seen[variant];
      const ClosedLoopConfig config = shipped_case(spec, i);
      const wbc::IcpControllerOptions* icp = config.icp();
      ASSERT_NE(icp, nullptr) << file << " case " << i;
      EXPECT_EQ(icp->angular_momentum, claim->angular_momentum) << file << " " << variant;
      EXPECT_EQ(icp->speed_up, claim->speed_up) << file << " " << variant;
      EXPECT_EQ(icp->step_adjustment, claim->step_adjustment) << file << " " << variant;
      EXPECT_EQ(icp->adjusted_steps, 2) << file << " " << variant;
      // Both specs let the speed-up shorten the base's 0.6 s swings to 0.4 s.
      if (claim->speed_up != kNoSpeedUp) {
        EXPECT_EQ(icp->min_swing_time, 0.4) << variant;
      }
      // Like for like: the variant's name encodes its strategies and both simulators agree.
      const std::string name = icp->variant_name() + " min_swing " +
                               std::to_string(icp->min_swing_time) + " cmp_expand " +
                               std::to_string(icp->cmp_expand);
      if (config.rigid_body) {
        names_on_full_body[variant] = name;
      } else {
        EXPECT_EQ(name, names_on_full_body[variant]) << variant;
      }

      const double margin = capture_cmp_margin(config);
      const double expected_margin = !claim->angular_momentum ? 0.0
                                     : claim->step_adjustment == kAdjust
                                         ? config.robot.cmp_margin_plan_inversion
                                         : config.robot.cmp_margin;
      EXPECT_EQ(margin, expected_margin) << file << " " << variant;
      const auto problem =
          capture_bound_problem(config, direction_of(spec, i) * std::numbers::pi / 180.0);
      ASSERT_TRUE(problem) << file << " " << variant;
      for (const dynamics::PushBoundStep& step : problem->steps)
        EXPECT_EQ(step.fixed_offset.has_value(), claim->step_adjustment == kFixed) << variant;
      EXPECT_EQ(problem->touchdown_min < problem->touchdown_max, claim->speed_up != kNoSpeedUp)
          << file << " " << variant;
    }
    // Every variant in all 8 directions.
    EXPECT_EQ(seen.size(), std::size(kClaims)) << file;
    for (const auto& [variant, count] : seen) EXPECT_EQ(count, 8) << file << " " << variant;
  }
}

// `fmpc sim --max-push` needs a walking controller with a plan: a rigid-body drop (no plan, no
// steps to push in) is refused with exit code 2 before any simulation.
TEST(SweepFullBody, MaxPushRefusesARigidBodyRunWithoutAWalkingController) {
  const TempDir tmp;
  const fs::path out = tmp.path();
  std::ostringstream o, e;
  const int rc = run_cli({"sim", std::string(FMPC_SOURCE_DIR) + "/data/sims/drop_atlas.yaml",
                          "--out", out.string(), "--max-push", "90"},
                         o, e);
  EXPECT_EQ(rc, 2) << o.str() << e.str();
  EXPECT_NE(e.str().find("--max-push: expected a walking controller"), std::string::npos)
      << e.str();
  EXPECT_FALSE(fs::exists(out / "max_push.json"));
}

// Sensed touchdown time of `step` on the reduced-order simulator: the first row of the time
// series at which the runner counts it as completed.
double reduced_touchdown(const ClosedLoopResult& r, std::size_t step) {
  const auto& cols = r.timeseries.columns;
  const std::size_t n = cols.size();
  const std::size_t t = 0;
  const auto done = static_cast<std::size_t>(
      std::find(cols.begin(), cols.end(), "steps_completed") - cols.begin());
  EXPECT_LT(done, n);
  for (std::size_t row = 0; row * n < r.timeseries.values.size(); ++row)
    if (r.timeseries.values[row * n + done] >= static_cast<double>(step + 1))
      return r.timeseries.values[row * n + t];
  return std::numeric_limits<double>::infinity();
}

// The end of `step`'s swing in the plan (its nominal touchdown).
double nominal_touchdown(const ClosedLoopConfig& c, std::size_t step) {
  for (const dynamics::Phase& ph : dynamics::timeline(c.plan))
    if (ph.step_index == step && ph.kind == dynamics::PhaseKind::swing) return ph.t_end;
  ADD_FAILURE() << "no swing of step " << step;
  return 0.0;
}

// Largest |planned - nominal| (x-y) over the landed steps of a run: how far the controller moved
// its footholds (on the rigid body `max_step_adjustment_m` also holds the foot's landing error).
double max_planned_adjustment(const ClosedLoopSummary& s) {
  double m = 0.0;
  for (const StepRecord& step : s.steps)
    if (step.landed) m = std::max(m, (step.planned - step.nominal).head<2>().norm());
  return m;
}

// On the reduced-order twin, a forward push that feedback alone does not survive and both
// variants with angular momentum recover: angular momentum alone keeps every foothold and every
// touchdown of the plan and moves the CMP out of the soles within the robot's margin; `all` moves
// footholds, lands the pushed step early (the speed-up) and takes the CMP beyond anything the
// smaller margin allows (plan inversion's larger one). The CMP polygon is the support polygon
// with every edge moved out by the margin d, so the CMP may lie up to d / sin(θ/2) from a vertex
// of interior angle θ: at most √2 d, the support being a sole rectangle or the hull of two.
TEST(SweepFullBody, OnTheReducedTwinAngularMomentumAloneKeepsThePlanAndAllUsesEveryStrategy) {
  const SweepSpec spec = load_sweep_spec(kSweeps + "/fullbody_push_variants_reduced.yaml");
  const double force = 1000.0;
  std::map<std::string, ClosedLoopResult> runs;
  std::map<std::string, ClosedLoopConfig> configs;
  for (const char* variant : {"feedback_only", "angular_momentum", "all"}) {
    configs.emplace(variant, shipped_case(spec, case_of(spec, variant, 0.0), force));
    runs.emplace(variant, run_closed_loop(configs.at(variant)));
  }
  const dynamics::RobotDescription& robot = configs.at("all").robot;
  const double corner = std::sqrt(2.0);
  const ClosedLoopSummary& fb = runs.at("feedback_only").summary;
  EXPECT_TRUE(fb.fell);
  EXPECT_EQ(fb.max_cmp_outside_support_m, 0.0);

  const ClosedLoopSummary& am = runs.at("angular_momentum").summary;
  ASSERT_FALSE(am.fell) << am.fall_reason;
  EXPECT_EQ(max_planned_adjustment(am), 0.0);
  EXPECT_LE(am.max_step_adjustment_m, 1e-12);  // the reduced model lands where commanded
  EXPECT_GT(am.max_cmp_outside_support_m, 0.5 * robot.cmp_margin);
  EXPECT_LE(am.max_cmp_outside_support_m, corner * robot.cmp_margin + 1e-9);
  const ClosedLoopConfig& am_config = configs.at("angular_momentum");
  for (std::size_t k = 0; k < am_config.plan.steps.size(); ++k)
    EXPECT_NEAR(reduced_touchdown(runs.at("angular_momentum"), k), nominal_touchdown(am_config, k),
                am_config.control_dt + 1e-9)
        << "step " << k;

  const ClosedLoopSummary& all = runs.at("all").summary;
  ASSERT_FALSE(all.fell) << all.fall_reason;
  EXPECT_GT(max_planned_adjustment(all), 0.02);
  EXPECT_GT(all.max_cmp_outside_support_m, corner * robot.cmp_margin + 0.01);
  EXPECT_LE(all.max_cmp_outside_support_m, corner * robot.cmp_margin_plan_inversion + 1e-9);
  // The pushed step 1 lands early, but not before its shortest allowed swing.
  const ClosedLoopConfig& all_config = configs.at("all");
  const double early = nominal_touchdown(all_config, 1) - reduced_touchdown(runs.at("all"), 1);
  EXPECT_GT(early, 0.01);
  EXPECT_LE(early, all_config.plan.steps[1].swing_time - 0.4 + all_config.control_dt);
}

// One full-body run of each new variant, pushed forward by a force the shipped sweep's bisection
// evaluated and saw recovered (625 N for angular momentum alone, above feedback alone's 453 N;
// 1000 N for all three): angular momentum alone never moves a foothold or a touchdown target,
// `all` moves footholds by centimetres and brings the pushed step's touchdown forward during
// its swing.
TEST(SweepFullBody, OnTheFullBodyAngularMomentumAloneKeepsThePlanAndAllAdjustsAndSpeedsUp) {
  const SweepSpec spec = load_sweep_spec(kSweeps + "/fullbody_push_variants.yaml");
  const ClosedLoopSummary am =
      run_closed_loop_summary(shipped_case(spec, case_of(spec, "angular_momentum", 0.0), 625.0));
  ASSERT_FALSE(am.fell) << am.fall_reason;
  EXPECT_EQ(max_planned_adjustment(am), 0.0);
  for (const StepRecord& step : am.steps) {
    ASSERT_TRUE(step.landed && step.lift_off_touchdown_s && step.commanded_touchdown_s);
    EXPECT_EQ(*step.commanded_touchdown_s, *step.lift_off_touchdown_s) << step.index;
  }
  const ClosedLoopSummary all =
      run_closed_loop_summary(shipped_case(spec, case_of(spec, "all", 0.0), 1000.0));
  ASSERT_FALSE(all.fell) << all.fall_reason;
  EXPECT_GT(max_planned_adjustment(all), 0.02);
  ASSERT_GE(all.steps.size(), 2u);
  const StepRecord& pushed = all.steps[1];
  ASSERT_TRUE(pushed.landed && pushed.lift_off_touchdown_s && pushed.commanded_touchdown_s);
  EXPECT_LT(*pushed.commanded_touchdown_s, *pushed.lift_off_touchdown_s - 0.01);
}

}  // namespace
}  // namespace fmpc::experiments
