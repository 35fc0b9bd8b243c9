// The closed_loop sweep case on the rigid body (data/sweeps/fullbody_push_base.yaml): a tiny
// push sweep end to end whose bisection bracket is confirmed by independent `fmpc sim` runs, a
// rigid-body case resumed from the journal without being recomputed, a case that cannot be
// built failing with its config error, and the reduced-order twin sharing the full body's
// capturability bound.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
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
// and both have 40 cases (5 variants x 8 directions).
TEST(SweepFullBody, ShippedSpecsAreValid) {
  for (const char* name : {"fullbody_push_variants.yaml", "fullbody_push_variants_reduced.yaml"}) {
    const std::string path = kSweeps + "/" + name;
    const SweepSpec spec = load_sweep_spec(path);
    EXPECT_EQ(spec.case_count(), 40u) << path;
    EXPECT_NO_THROW(validate_sweep(spec, SweepCaseRegistry::builtin())) << path;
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

}  // namespace
}  // namespace fmpc::experiments
