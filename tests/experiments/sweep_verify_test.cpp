// The check of monotonicity after a bisection (bisection.hpp, `bisection.verify` of a sweep spec,
// `fmpc sim --max-push --verify`): on synthetic outcomes that are known functions of the value
// (a threshold with a failing band below it), the reported bracket is the one of the lowest
// crossing the evaluated values reveal, in closed form; a spec without `verify` keeps the plain
// bisection's columns; rows with verification resume and merge to the bytes of one run; and on
// the reduced-order simulator every force the check evaluated is confirmed by an independent run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "fmpc/experiments/bisection.hpp"
#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/closed_loop.hpp"
#include "fmpc/experiments/sweep.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "support/files.hpp"
#include "support/sweep_runs.hpp"

namespace fmpc::experiments {
namespace {

// Passes below `threshold` except inside the failing band [band_low, band_high).
struct Outcome {
  double threshold = 100.0;
  double band_low = std::numeric_limits<double>::infinity();
  double band_high = std::numeric_limits<double>::infinity();
  bool operator()(double x) const { return x < threshold && !(x >= band_low && x < band_high); }
};

// Runs the verified bisection and records every value it evaluated.
struct Recorded {
  BisectionResult result;
  std::vector<std::pair<double, bool>> calls;
};

Recorded search(const Outcome& f, double low, double high, double tol, int count, double spacing) {
  Recorded r;
  r.result = bisect_threshold(low, high, tol, BisectionVerify{count, spacing}, [&](double x) {
    const bool ok = f(x);
    r.calls.emplace_back(x, ok);
    return ok;
  });
  return r;
}

// What every verified result must satisfy, whatever the outcome function: each value evaluated
// once, `pass` passed and every evaluated value below it passed, `fail` is the lowest evaluated
// failure, and `largest_pass` the largest evaluated pass.
void expect_consistent(const Recorded& r) {
  const BisectionResult& b = r.result;
  EXPECT_EQ(b.evaluations, static_cast<int>(r.calls.size()));
  for (std::size_t i = 0; i < r.calls.size(); ++i)
    for (std::size_t j = i + 1; j < r.calls.size(); ++j)
      EXPECT_NE(r.calls[i].first, r.calls[j].first) << "evaluated twice";
  double lowest_fail = std::numeric_limits<double>::infinity();
  double largest_pass = -std::numeric_limits<double>::infinity();
  bool pass_evaluated = false;
  for (const auto& [x, ok] : r.calls) {
    if (ok) largest_pass = std::max(largest_pass, x);
    if (!ok) lowest_fail = std::min(lowest_fail, x);
    if (x == b.pass) pass_evaluated = ok;
  }
  if (b.outcome == BisectionOutcome::fails_at_low) return;
  EXPECT_TRUE(pass_evaluated) << b.pass;
  for (const auto& [x, ok] : r.calls)
    if (x <= b.pass) {
      EXPECT_TRUE(ok) << x << " fell below the reported " << b.pass;
    }
  EXPECT_EQ(b.largest_pass, largest_pass);
  EXPECT_EQ(b.monotone, lowest_fail > largest_pass);
  if (b.outcome == BisectionOutcome::bracketed) {
    EXPECT_EQ(b.fail, lowest_fail);
  }
}

TEST(BisectionVerify, AFailingBandBelowTheBisectionIsFoundAndBracketed) {
  // Bisection of [0, 200] to 1 visits 100, 50, 75, 87.5, ... and never enters [80, 85): it
  // ends at [99.21875, 100]. The check at 5 N spacing evaluates 94.22, 89.22, 84.22 (in the
  // band: falls) and 79.22, so the band's lower edge 80 is bracketed to the tolerance.
  const Outcome f{100.0, 80.0, 85.0};
  const Recorded r = search(f, 0.0, 200.0, 1.0, 4, 5.0);
  const BisectionResult& b = r.result;
  expect_consistent(r);
  EXPECT_EQ(b.outcome, BisectionOutcome::bracketed);
  EXPECT_FALSE(b.monotone);
  EXPECT_LT(b.pass, 80.0);
  EXPECT_GE(b.fail, 80.0);
  EXPECT_LE(b.fail - b.pass, 1.0);
  // The largest success is the plain bisection's: below 100 by less than the tolerance.
  EXPECT_LT(b.largest_pass, 100.0);
  EXPECT_GE(b.largest_pass, 99.0);
  // The check is repeated below the new result: 4 more values, all below the band.
  EXPECT_EQ(b.verify_evaluations, 8);
  EXPECT_EQ(b.verified_from, b.pass - 20.0);
  // 2 ends + 8 halvings of 200 to 1, 4 checks, 3 halvings of [79.22, 84.22] to 1, 4 checks.
  EXPECT_EQ(b.evaluations, 2 + 8 + 4 + 3 + 4);
}

// Failing bands one below the other, each within the check's reach of the next: the repeated
// check walks down through all of them and ends below the lowest one.
TEST(BisectionVerify, TheRepeatedCheckWalksDownThroughStackedBands) {
  // Fails at [95, 96), [89, 90), [83, 84) and from 100 up; passes elsewhere. The bisection
  // (to 0.25 in [0, 200]) ends at 99.8 without entering a band; its 8 checks 1 apart reach
  // 95.8, and the checks below each re-bracketed result reach into the next band down.
  const auto f = [](double x) {
    return x < 100.0 && !(x >= 95.0 && x < 96.0) && !(x >= 89.0 && x < 90.0) &&
           !(x >= 83.0 && x < 84.0);
  };
  Recorded r;
  r.result = bisect_threshold(0.0, 200.0, 0.25, BisectionVerify{8, 1.0}, [&](double x) {
    const bool ok = f(x);
    r.calls.emplace_back(x, ok);
    return ok;
  });
  expect_consistent(r);
  EXPECT_FALSE(r.result.monotone);
  EXPECT_LT(r.result.pass, 83.0);
  EXPECT_GE(r.result.fail, 83.0);
  EXPECT_LE(r.result.fail - r.result.pass, 0.25);
  EXPECT_GE(r.result.largest_pass, 99.75);
  // The last check: the 8 values 1 apart below the result all passed.
  EXPECT_EQ(r.result.verified_from, r.result.pass - 8.0);
  for (int k = 1; k <= 8; ++k) EXPECT_TRUE(f(r.result.pass - k));
}

TEST(BisectionVerify, AMonotoneOutcomeKeepsThePlainBisectionsBracket) {
  const Outcome f{100.0};
  const BisectionResult plain = bisect_threshold(0.0, 200.0, 1.0, f);
  const Recorded r = search(f, 0.0, 200.0, 1.0, 6, 2.0);
  expect_consistent(r);
  EXPECT_TRUE(r.result.monotone);
  EXPECT_EQ(r.result.pass, plain.pass);
  EXPECT_EQ(r.result.fail, plain.fail);
  EXPECT_EQ(r.result.largest_pass, plain.pass);
  EXPECT_EQ(r.result.evaluations, plain.evaluations + 6);
  // No check asked: the plain bisection, with nothing verified.
  const Recorded none = search(f, 0.0, 200.0, 1.0, 0, 0.0);
  EXPECT_EQ(none.result.evaluations, plain.evaluations);
  EXPECT_EQ(none.result.verify_evaluations, 0);
  EXPECT_TRUE(std::isnan(none.result.verified_from));
}

// The check sees only the values it evaluates: a band narrower than its spacing that falls
// between two of them is missed (monotone stays true), a finer check finds it.
TEST(BisectionVerify, ABandBetweenTheCheckedValuesIsMissedAndAFinerCheckFindsIt) {
  const Outcome f{100.0, 96.0, 96.5};
  // Checked values 99.22 - 2k: 97.22, 95.22, ... step over [96, 96.5).
  const Recorded coarse = search(f, 0.0, 200.0, 1.0, 4, 2.0);
  expect_consistent(coarse);
  EXPECT_TRUE(coarse.result.monotone);
  const Recorded fine = search(f, 0.0, 200.0, 0.1, 20, 0.25);
  expect_consistent(fine);
  EXPECT_FALSE(fine.result.monotone);
  EXPECT_LT(fine.result.pass, 96.0);
  EXPECT_GE(fine.result.fail, 96.0);
  EXPECT_LE(fine.result.fail - fine.result.pass, 0.1);
}

TEST(BisectionVerify, CheckedValuesStopAboveLow) {
  // Threshold 3 on [0, 8] to 0.5: the bisection ends at [2.5, 3]; of the checks 1.5, 0.5,
  // -0.5, ... only those above low = 0 (known to pass) are evaluated.
  const Recorded r = search(Outcome{3.0}, 0.0, 8.0, 0.5, 10, 1.0);
  expect_consistent(r);
  EXPECT_EQ(r.result.pass, 2.5);
  EXPECT_EQ(r.result.verify_evaluations, 2);
  EXPECT_EQ(r.result.verified_from, 0.5);
}

TEST(BisectionVerify, AFailureBelowAPassingHighEndBracketsIt) {
  // Passes at 200 (the high end) but falls in [50, 60): the checks 150, 100, 50 find it, and
  // [0, 50] (low is the largest pass below 50) is bisected to 1.
  const Outcome f{1000.0, 50.0, 60.0};
  const Recorded r = search(f, 0.0, 200.0, 1.0, 4, 50.0);
  expect_consistent(r);
  EXPECT_EQ(r.result.outcome, BisectionOutcome::bracketed);
  EXPECT_FALSE(r.result.monotone);
  EXPECT_EQ(r.result.largest_pass, 200.0);
  EXPECT_EQ(r.result.fail, 50.0);
  EXPECT_LT(r.result.pass, 50.0);
  EXPECT_GE(r.result.pass, 49.0);
  EXPECT_EQ(r.result.verify_evaluations, 3);  // 0 is not above low
  // Without a failure among the checks it stays "passes at high".
  const Recorded clean = search(f, 0.0, 200.0, 1.0, 4, 45.0);  // 155, 110, 65, 20
  EXPECT_EQ(clean.result.outcome, BisectionOutcome::passes_at_high);
  EXPECT_TRUE(clean.result.monotone);
}

TEST(BisectionVerify, FailingAtLowChecksNothing) {
  const Recorded r = search(Outcome{-1.0}, 0.0, 10.0, 1.0, 5, 1.0);
  EXPECT_EQ(r.result.outcome, BisectionOutcome::fails_at_low);
  EXPECT_EQ(r.result.evaluations, 1);
  EXPECT_TRUE(r.result.monotone);
}

// ---- the sweep engine ------------------------------------------------------------------------

using fmpc_test::read_text;
using fmpc_test::run_sweep_file;
using fmpc_test::TempDir;

// A case kind whose outcome is the Outcome above: `x` passes below `threshold` except in
// [band_low, band_high); the summary repeats x, so a row shows which run it kept.
SweepCaseRegistry band_registry() {
  SweepCaseRegistry reg;
  reg.add(SweepCaseKind{"band", "passes below threshold except in [band_low, band_high)",
                        [](const SweepCaseInput&) {},
                        [](const SweepCaseInput& in) -> SweepSummary {
                          Outcome f;
                          f.threshold = in.config["threshold"].as<double>();
                          if (in.config["band_low"]) {
                            f.band_low = in.config["band_low"].as<double>();
                            f.band_high = in.config["band_high"].as<double>();
                          }
                          const double x = in.config["x"].as<double>();
                          return {{"x", x}, {"passed", f(x)}};
                        }});
  return reg;
}

// 3 thresholds x 2 bands (none; 80-85 N below a 100 N threshold, etc.) x 2 seeds = 12 cases.
const char* kBandSpec =
    "kind: band\n"
    "base: {threshold: 100.0}\n"
    "parameters:\n"
    "  threshold: [100.0, 150.0, 300.0]\n"
    "  band:\n"
    "    variants:\n"
    "      none: {}\n"
    "      low: {band_low: 80.0, band_high: 85.0}\n"
    "seeds: [1, 2]\n"
    "bisection:\n"
    "  name: max_x\n"
    "  parameter: x\n"
    "  low: 0.0\n"
    "  high: 200.0\n"
    "  tolerance: 1.0\n"
    "  success: {field: passed, equals: true}\n";

double number(const SweepRow& row, const std::string& name) {
  return sweep_value_number(*find_field(row.fields, name)).value();
}

TEST(SweepVerify, RowsReportTheBracketBelowAFailingBandAndKeepTheRunAtIt) {
  TempDir dir;
  const SweepCaseRegistry reg = band_registry();
  const SweepSpec spec = load_sweep_spec(
      dir.file("band.yaml", std::string(kBandSpec) + "  verify: {count: 4, spacing: 5.0}\n"));
  ASSERT_EQ(spec.bisection->verify_count, 4);
  ASSERT_EQ(spec.bisection->verify_spacing, 5.0);
  const SweepCaseKind& kind = *reg.find("band");
  for (std::size_t i = 0; i < spec.case_count(); ++i) {
    const SweepRow row = run_sweep_case(spec, kind, i);
    ASSERT_EQ(find_field(row.fields, "error"), nullptr);
    const double threshold = std::get<double>(*find_field(row.fields, "threshold"));
    const bool band = std::get<std::string>(*find_field(row.fields, "band")) == "low";
    const std::string status = std::get<std::string>(*find_field(row.fields, "max_x_status"));
    const bool monotone = std::get<bool>(*find_field(row.fields, "max_x_monotone"));
    const std::int64_t checks =
        std::get<std::int64_t>(*find_field(row.fields, "max_x_verify_evaluations"));
    // 4 checks, and 4 more below the re-bracketed result when the first ones hit the band.
    EXPECT_EQ(checks, band && threshold == 100.0 ? 8 : 4);
    // The kept summary is the run at the reported value.
    EXPECT_EQ(number(row, "x"), number(row, "max_x"));
    EXPECT_EQ(std::get<bool>(*find_field(row.fields, "passed")), true);
    if (threshold > 200.0) {
      // Passes at the high end and at every check below it (far above the band).
      EXPECT_EQ(status, "succeeds_at_high");
      EXPECT_TRUE(monotone);
      EXPECT_EQ(number(row, "max_x"), 200.0);
      EXPECT_EQ(number(row, "max_x_verified_from"), 180.0);
      continue;
    }
    EXPECT_EQ(status, "bracketed") << i;
    const double lo = number(row, "max_x"), hi = number(row, "max_x_fail");
    EXPECT_LE(hi - lo, 1.0);
    // Closed form: the crossing is the threshold, or the band's lower edge when a check lands
    // in the band (threshold 100: checks 94.2, 89.2, 84.2 in [80, 85); 150 and 300: the checks
    // near 150 or 200 stay far above the band, which the bisection also stepped over).
    const double edge = band && threshold == 100.0 ? 80.0 : std::min(threshold, 200.0);
    EXPECT_LT(lo, edge) << i;
    EXPECT_GE(hi, edge) << i;
    EXPECT_EQ(monotone, !(band && threshold == 100.0)) << i;
    const double largest = number(row, "max_x_largest_success");
    EXPECT_LT(largest, std::min(threshold, 200.0));
    EXPECT_GE(largest, std::min(threshold, 200.0) - 1.0);
    EXPECT_EQ(number(row, "max_x_verified_from"), lo - 20.0);
  }
}

TEST(SweepVerify, ASpecWithoutVerifyKeepsThePlainColumns) {
  TempDir dir;
  const SweepCaseRegistry reg = band_registry();
  run_sweep_file(reg, dir.file("plain.yaml", kBandSpec), dir.sub("plain"), 1);
  const std::string csv = read_text(dir.sub("plain") + "/results.csv");
  EXPECT_EQ(csv.rfind("case,threshold,band,seed,case_seed,max_x,max_x_fail,max_x_status,"
                      "max_x_evaluations,x,passed\n",
                      0),
            0u)
      << csv;
  EXPECT_EQ(csv.find("monotone"), std::string::npos);
  const std::string manifest = read_text(dir.sub("plain") + "/manifest.json");
  EXPECT_EQ(manifest.find("verify"), std::string::npos) << manifest;
  // With verify: the check's columns follow the evaluations, and the manifest names the check.
  run_sweep_file(reg, dir.file("v.yaml", std::string(kBandSpec) + "  verify: 3\n"), dir.sub("v"),
                 1);
  const std::string vcsv = read_text(dir.sub("v") + "/results.csv");
  EXPECT_EQ(vcsv.rfind("case,threshold,band,seed,case_seed,max_x,max_x_fail,max_x_status,"
                       "max_x_evaluations,max_x_monotone,max_x_largest_success,"
                       "max_x_verified_from,max_x_verify_evaluations,x,passed\n",
                       0),
            0u)
      << vcsv;
  const nlohmann::json m = nlohmann::json::parse(read_text(dir.sub("v") + "/manifest.json"));
  EXPECT_EQ(m["bisection"]["verify"]["count"], 3);
  EXPECT_EQ(m["bisection"]["verify"]["spacing"], 1.0);  // the tolerance
}

TEST(SweepVerify, ResumedAndShardedRunsWithVerificationGiveTheBytesOfOneRun) {
  TempDir dir;
  const SweepCaseRegistry reg = band_registry();
  const std::string p =
      dir.file("band.yaml", std::string(kBandSpec) + "  verify: {count: 4, spacing: 5.0}\n");
  const SweepReport one = run_sweep_file(reg, p, dir.sub("one"), 1);
  EXPECT_EQ(one.not_monotone, 2u);  // threshold 100 with the band, 2 seeds
  const std::string expected = read_text(dir.sub("one") + "/results.csv");
  EXPECT_EQ(read_text(dir.sub("one") + "/results.csv"), expected);
  run_sweep_file(reg, p, dir.sub("threads"), 3);
  EXPECT_EQ(read_text(dir.sub("threads") + "/results.csv"), expected);
  // Stopped after 5 cases, then resumed.
  const SweepReport part = run_sweep_file(reg, p, dir.sub("part"), 2, 1, 1, false, 5);
  EXPECT_FALSE(part.complete);
  const SweepReport rest = run_sweep_file(reg, p, dir.sub("part"), 2, 1, 1, true);
  EXPECT_EQ(rest.resumed, 5u);
  EXPECT_EQ(rest.computed, 7u);
  EXPECT_EQ(read_text(dir.sub("part") + "/results.csv"), expected);
  // Three shards, merged in any order.
  std::vector<std::string> shards;
  const char* names[] = {"", "shard1", "shard2", "shard3"};
  for (int k = 3; k >= 1; --k) {
    run_sweep_file(reg, p, dir.sub(names[k]), 1, k, 3);
    shards.push_back(dir.sub(names[k]));
  }
  std::ostringstream log;
  merge_sweep(shards, dir.sub("merged"), log);
  EXPECT_EQ(read_text(dir.sub("merged") + "/results.csv"), expected);
}

struct BadSpec {
  const char* tail;
  int line;
  const char* key;
};

TEST(SweepVerify, MalformedVerifyNamesItsLineAndKey) {
  TempDir dir;
  const BadSpec cases[] = {
      {"  verify: 0\n", 17, "bisection.verify"},
      {"  verify: 2.5\n", 17, "bisection.verify"},
      {"  verify: {count: 2, spacing: -1.0}\n", 17, "bisection.verify.spacing"},
      {"  verify: {spacing: 1.0}\n", 17, "bisection.verify.count"},
      {"  verify: {count: 2, spacng: 1.0}\n", 17, "bisection.verify.spacng"},
      {"  verify: 5000\n", 17, "bisection.verify"},
  };
  for (const BadSpec& b : cases) {
    const std::string path = dir.file("bad.yaml", std::string(kBandSpec) + b.tail);
    try {
      load_sweep_spec(path);
      ADD_FAILURE() << "accepted: " << b.tail;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.file(), path) << b.tail;
      EXPECT_EQ(e.line(), b.line) << e.what();
      EXPECT_EQ(e.key(), b.key) << e.what();
    }
  }
}

// ---- the reduced-order simulator ------------------------------------------------------------

const std::string kSweeps = std::string(FMPC_SOURCE_DIR) + "/data/sweeps";

// The reduced-order twin of the full-body base with one push of `force` N toward `deg`.
ClosedLoopConfig reduced_with_push(double force, double deg) {
  const std::string file = kSweeps + "/fullbody_push_base_reduced.yaml";
  YAML::Node c = fmpc_test::with_single_push(file, force, deg);
  c["controller"]["step_adjustment"] = "plan_inversion";
  return parse_closed_loop_config(c, file, kSweeps);
}

// A reduced-order push sweep with the check: every force it reports (the maximum, the smallest
// failure, the largest success and each checked force below it) is confirmed by a separate run
// of the runner from a `fmpc sim` config, and the monotone column agrees with those runs.
TEST(SweepVerify, ReducedOrderChecksAreConfirmedByIndependentRuns) {
  TempDir dir;
  const std::string p = dir.file("red.yaml",
                                 "kind: closed_loop\n"
                                 "base_file: " +
                                     kSweeps +
                                     "/fullbody_push_base_reduced.yaml\n"
                                     "parameters:\n"
                                     "  variant:\n"
                                     "    variants:\n"
                                     "      step_adjustment: {controller: {step_adjustment: "
                                     "plan_inversion}}\n"
                                     "  push.direction_deg: [90, 270]\n"
                                     "bisection:\n"
                                     "  name: max_push_n\n"
                                     "  parameter: push.magnitude\n"
                                     "  low: 0.0\n"
                                     "  high: 4000.0\n"
                                     "  tolerance: 10.0\n"
                                     "  success: {field: fell, equals: false}\n"
                                     "  verify: {count: 3, spacing: 4.0}\n");
  const SweepSpec spec = load_sweep_spec(p);
  const SweepCaseKind& kind = *SweepCaseRegistry::builtin().find("closed_loop");
  for (std::size_t i = 0; i < spec.case_count(); ++i) {
    const SweepRow row = run_sweep_case(spec, kind, i);
    ASSERT_EQ(find_field(row.fields, "error"), nullptr)
        << std::get<std::string>(*find_field(row.fields, "error"));
    ASSERT_EQ(std::get<std::string>(*find_field(row.fields, "max_push_n_status")), "bracketed");
    const double deg = std::get<std::int64_t>(*find_field(row.fields, "push.direction_deg"));
    const double lo = number(row, "max_push_n"), hi = number(row, "max_push_n_fail");
    const double largest = number(row, "max_push_n_largest_success");
    const bool monotone = std::get<bool>(*find_field(row.fields, "max_push_n_monotone"));
    EXPECT_GE(std::get<std::int64_t>(*find_field(row.fields, "max_push_n_verify_evaluations")), 3);
    EXPECT_EQ(number(row, "max_push_n_verified_from"), lo - 12.0);
    const auto fell = [&](double force) {
      return run_closed_loop_summary(reduced_with_push(force, deg)).fell;
    };
    EXPECT_FALSE(fell(lo)) << deg << " deg, " << lo << " N";
    EXPECT_TRUE(fell(hi)) << deg << " deg, " << hi << " N";
    EXPECT_FALSE(fell(largest)) << deg << " deg, " << largest << " N";
    // The last check: the 3 forces 4 N apart below the maximum were recovered.
    for (int k = 1; k <= 3; ++k) EXPECT_FALSE(fell(lo - 4.0 * k)) << deg << " deg";
    // Monotone: the maximum is the plain bisection's; otherwise a recovered force above a fall.
    EXPECT_EQ(monotone, largest == lo) << deg;
    if (!monotone) {
      EXPECT_GT(largest, hi) << deg;
    }
  }
}

// `fmpc sim --max-push --verify` on the same scenario reports the check in max_push.json, and
// its forces are the runner's: recovered at the maximum, fallen at the smallest failure.
TEST(SweepVerify, MaxPushWithVerifyReportsTheCheck) {
  TempDir dir;
  YAML::Node c = YAML::Clone(YAML::LoadFile(kSweeps + "/fullbody_push_base_reduced.yaml"));
  c["controller"]["step_adjustment"] = "plan_inversion";
  c.remove("push");
  c["robot"] = std::string(FMPC_SOURCE_DIR) + "/data/robots/atlas_fullbody_standing.yaml";
  const std::string cfg = dir.file("red.yaml", YAML::Dump(c));
  std::ostringstream out, err;
  const int rc = run_cli({"sim", cfg, "--out", dir.sub("out"), "--max-push", "90", "--push-step",
                          "1", "--verify", "3", "--verify-spacing", "4"},
                         out, err);
  ASSERT_EQ(rc, 0) << err.str();
  const nlohmann::json j = nlohmann::json::parse(read_text(dir.sub("out") + "/max_push.json"));
  EXPECT_EQ(j["push"]["verify"]["count"], 3);
  const nlohmann::json& r = j["results"][0];
  EXPECT_GE(r["verify_runs"].get<int>(), 3);
  const double lo = r["max_force_n"], hi = r["min_failing_force_n"];
  const double largest = r["largest_recovered_force_n"];
  EXPECT_EQ(r["verified_from_n"].get<double>(), lo - 12.0);
  EXPECT_LE(hi - lo, 2.0);
  EXPECT_GE(largest, lo);
  EXPECT_EQ(r["monotone"].get<bool>(), largest == lo);
  EXPECT_FALSE(run_closed_loop_summary(reduced_with_push(lo, 90.0)).fell);
  EXPECT_TRUE(run_closed_loop_summary(reduced_with_push(hi, 90.0)).fell);
  // A negative count is a usage error (exit 2).
  std::ostringstream o2, e2;
  EXPECT_EQ(
      run_cli({"sim", cfg, "--out", dir.sub("bad"), "--max-push", "90", "--verify", "-1"}, o2, e2),
      2);
}

// The shipped full-body spec with the check builds every case and asks for the check.
TEST(SweepVerify, ShippedFullBodyVerifySpecIsValid) {
  const SweepSpec spec = load_sweep_spec(kSweeps + "/fullbody_push_verify.yaml");
  EXPECT_EQ(spec.case_count(), 3u);
  ASSERT_TRUE(spec.bisection.has_value());
  EXPECT_EQ(spec.bisection->verify_count, 5);
  EXPECT_EQ(spec.bisection->verify_spacing, 2.0);
  EXPECT_NO_THROW(validate_sweep(spec, SweepCaseRegistry::builtin()));
}

}  // namespace
}  // namespace fmpc::experiments
