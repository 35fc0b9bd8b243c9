// The sweep engine in process: spec validation with file/line/key, bisection against the closed
// form of the capture margin, seeded Monte Carlo, identical results across reruns, thread counts
// and shards (merged), resume after a partial run and after a torn journal line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fmpc/experiments/cli.hpp"
#include "fmpc/experiments/sweep.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "support/files.hpp"
#include "support/sweep_runs.hpp"

namespace fmpc::experiments {
namespace {

namespace fs = std::filesystem;

using fmpc_test::count_lines;
using fmpc_test::read_text;
using fmpc_test::run_sweep_file;
using fmpc_test::TempDir;

// 3 x 2 x 2 parameter values x 2 seeds = 24 cases, each with a seeded Monte Carlo part.
const char* kGrid =
    "name: grid\n"
    "kind: capturability\n"
    "base:\n"
    "  omega: 3.2\n"
    "  max_steps: 3\n"
    "  samples: 500\n"
    "  sample_radius: 0.8\n"
    "parameters:\n"
    "  min_step_time: {from: 0.3, to: 0.7, count: 3}\n"
    "  max_step_length: [0.4, 0.6]\n"
    "  foot_radius: {from: 0.0, to: 0.05, step: 0.05}\n"
    "seeds: {first: 7, count: 2}\n";

// Closed form of the N-step capture margin: d_N = r + l b (1 - b^N) / (1 - b), b = e^{-w T}.
double margin(double omega, double step_time, double reach, double radius, int n) {
  const double b = std::exp(-omega * step_time);
  return radius + reach * b * (1.0 - std::pow(b, n)) / (1.0 - b);
}

TEST(SweepSpec, CasesAreTheProductOfParametersAndSeedsInSpecOrder) {
  TempDir dir;
  const SweepSpec spec = load_sweep_spec(dir.file("grid.yaml", kGrid));
  ASSERT_EQ(spec.case_count(), 24u);
  // Seeds fastest, the last parameter next, the first parameter slowest.
  const SweepCase c = sweep_case(spec, 13);  // 13 = ((1 * 2 + 1) * 2 + 0) * 2 + 1
  EXPECT_EQ(c.seed, 8);
  EXPECT_EQ(std::get<double>(c.parameters[0].value), 0.5);
  EXPECT_EQ(std::get<double>(c.parameters[1].value), 0.6);
  EXPECT_EQ(std::get<double>(c.parameters[2].value), 0.0);
  // The case seed depends on values and seed only.
  EXPECT_NE(sweep_case(spec, 12).case_seed, c.case_seed);
  EXPECT_EQ(sweep_case(spec, 13).case_seed, c.case_seed);
  const YAML::Node config = sweep_case_config(spec, c);
  EXPECT_EQ(config["max_step_length"].as<double>(), 0.6);
  EXPECT_EQ(config["omega"].as<double>(), 3.2);
  EXPECT_FALSE(spec.base["min_step_time"].IsDefined());  // the spec's base is untouched
}

TEST(SweepSpec, VariantsMergeTheirMappingsIntoTheBase) {
  TempDir dir;
  const std::string p = dir.file("v.yaml",
                                 "kind: capturability\n"
                                 "base: {omega: 3.2, foot_radius: 0.0, max_step_length: 0.5,\n"
                                 "       min_step_time: 0.4}\n"
                                 "parameters:\n"
                                 "  gait:\n"
                                 "    variants:\n"
                                 "      fast: {min_step_time: 0.3}\n"
                                 "      slow: {min_step_time: 1.0, max_step_length: 0.7}\n"
                                 "      bad: {min_step_time: -1.0}\n"
                                 "  foot_radius: [0.0, 0.1]\n");
  const SweepSpec spec = load_sweep_spec(p);
  ASSERT_EQ(spec.case_count(), 6u);
  const SweepCase slow = sweep_case(spec, 3);
  EXPECT_EQ(std::get<std::string>(slow.parameters[0].value), "slow");
  EXPECT_EQ(std::get<double>(slow.parameters[1].value), 0.1);
  const YAML::Node config = sweep_case_config(spec, slow);
  EXPECT_EQ(config["min_step_time"].as<double>(), 1.0);
  EXPECT_EQ(config["max_step_length"].as<double>(), 0.7);
  EXPECT_EQ(config["foot_radius"].as<double>(), 0.1);
  EXPECT_EQ(sweep_case_config(spec, sweep_case(spec, 0))["max_step_length"].as<double>(), 0.5);
  // The bad variant is named with its line.
  try {
    validate_sweep(spec, SweepCaseRegistry::builtin());
    ADD_FAILURE() << "accepted a negative step time";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), 9) << e.what();
    EXPECT_EQ(e.key(), "parameters.gait.variants.bad.min_step_time") << e.what();
  }
}

TEST(SweepSpec, GridEndsAreExact) {
  TempDir dir;
  const SweepSpec spec = load_sweep_spec(dir.file(
      "g.yaml", "kind: capturability\nparameters:\n  a: {from: 0.1, to: 0.7, count: 7}\n"));
  const auto& v = spec.parameters[0].values;
  ASSERT_EQ(v.size(), 7u);
  EXPECT_EQ(std::get<double>(v.front()), 0.1);
  EXPECT_EQ(std::get<double>(v.back()), 0.7);
}

struct BadSpec {
  const char* text;
  int line;
  const char* key;
};

TEST(SweepSpec, MalformedSpecsNameFileLineAndKey) {
  TempDir dir;
  const BadSpec cases[] = {
      {"kind: capturability\nparamters: {}\n", 2, "paramters"},
      {"kind: capturability\nparameters:\n  a:\n    from: 0\n    to: 1\n    count: 0\n", 6,
       "parameters.a.count"},
      {"kind: capturability\nparameters:\n  a: {from: 0, to: 1}\n", 3, "parameters.a"},
      {"kind: capturability\nparameters:\n  a: []\n", 3, "parameters.a"},
      {"kind: capturability\nseeds: [1, 1]\n", 2, "seeds[1]"},
      {"kind: capturability\nseeds: [1, -2]\n", 2, "seeds[1]"},
      {"kind: capturability\nbisection:\n  name: m\n  parameter: x\n  low: 1\n  high: 0\n"
       "  tolerance: 0.1\n  success: {field: f, equals: true}\n",
       6, "bisection.high"},
      {"kind: capturability\nbisection:\n  name: m\n  parameter: x\n  low: 0\n  high: 1\n"
       "  tolerance: 0.1\n  success: {field: f}\n",
       8, "bisection.success"},
      {"kind: capturability\nparameters:\n  x: [1]\nbisection:\n  name: m\n  parameter: x\n"
       "  low: 0\n  high: 1\n  tolerance: 0.1\n  success: {field: f, equals: true}\n",
       6, "bisection.parameter"},
      {"kind: capturability\nbase: [1, 2]\n", 2, "base"},
  };
  for (const BadSpec& b : cases) {
    const std::string path = dir.file("bad.yaml", b.text);
    try {
      load_sweep_spec(path);
      ADD_FAILURE() << "accepted:\n" << b.text;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.file(), path) << b.text;
      EXPECT_EQ(e.line(), b.line) << e.what();
      EXPECT_EQ(e.key(), b.key) << e.what();
    }
  }
}

TEST(SweepSpec, CaseErrorsPointAtTheSpecLineOfTheBaseKeyOrParameter) {
  TempDir dir;
  // A key the kind does not know, in the base scenario.
  const std::string p1 = dir.file("b1.yaml",
                                  "kind: capturability\n"
                                  "base:\n"
                                  "  omega: 3.2\n"
                                  "  min_step_time: 0.4\n"
                                  "  max_step_lenght: 0.5\n"
                                  "  foot_radius: 0.0\n");
  try {
    validate_sweep(load_sweep_spec(p1), SweepCaseRegistry::builtin());
    ADD_FAILURE() << "accepted an unknown base key";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), p1);
    EXPECT_EQ(e.line(), 3) << e.what();  // a missing key: at the mapping that should hold it
    EXPECT_EQ(e.key(), "base.max_step_length") << e.what();
  }
  // A swept value the kind refuses (a negative reach), at the parameter's line.
  const std::string p2 = dir.file("b2.yaml",
                                  "kind: capturability\n"
                                  "base: {omega: 3.2, min_step_time: 0.4, foot_radius: 0.0}\n"
                                  "parameters:\n"
                                  "  max_step_length: [0.4, -0.5]\n");
  try {
    validate_sweep(load_sweep_spec(p2), SweepCaseRegistry::builtin());
    ADD_FAILURE() << "accepted a negative reach";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), p2);
    EXPECT_EQ(e.line(), 4) << e.what();
    EXPECT_EQ(e.key(), "parameters.max_step_length") << e.what();
  }
  // An unknown case kind, at the kind line.
  const std::string p3 = dir.file("b3.yaml", "name: x\nkind: capturabilty\n");
  try {
    validate_sweep(load_sweep_spec(p3), SweepCaseRegistry::builtin());
    ADD_FAILURE() << "accepted an unknown kind";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), 2) << e.what();
    EXPECT_EQ(e.key(), "kind") << e.what();
  }
}

TEST(SweepCli, MalformedSpecExitsWithTwoAndNamesFileLineKey) {
  TempDir dir;
  const std::string p = dir.file("bad.yaml", "kind: capturability\nbase:\n  omega: .nan\n");
  std::ostringstream out, err;
  const int code = run_cli({"sweep", p, "--out", dir.sub("out")}, out, err);
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.str().find(p + ":3: base.omega: expected a finite number"), std::string::npos)
      << err.str();
}

TEST(SweepBisection, FindsTheCaptureMarginOfTheClosedForm) {
  TempDir dir;
  const std::string p = dir.file("bis.yaml",
                                 "kind: capturability\n"
                                 "base: {omega: 3.0, max_steps: 2, foot_radius: 0.04}\n"
                                 "parameters:\n"
                                 "  min_step_time: [0.3, 0.6]\n"
                                 "  max_step_length: [0.5]\n"
                                 "bisection:\n"
                                 "  name: max_offset_m\n"
                                 "  parameter: icp_offset\n"
                                 "  low: 0.0\n"
                                 "  high: 2.0\n"
                                 "  tolerance: 0.001\n"
                                 "  success: {field: captured, equals: true}\n");
  const SweepSpec spec = load_sweep_spec(p);
  const SweepCaseKind& kind = *SweepCaseRegistry::builtin().find("capturability");
  for (std::size_t i = 0; i < spec.case_count(); ++i) {
    const SweepRow row = run_sweep_case(spec, kind, i);
    const double t = i == 0 ? 0.3 : 0.6;
    const double d2 = margin(3.0, t, 0.5, 0.04, 2);
    const double lo = std::get<double>(*find_field(row.fields, "max_offset_m"));
    const double hi = std::get<double>(*find_field(row.fields, "max_offset_m_fail"));
    EXPECT_EQ(std::get<std::string>(*find_field(row.fields, "max_offset_m_status")), "bracketed");
    EXPECT_LE(lo, d2);
    EXPECT_GT(hi, d2);
    EXPECT_LE(hi - lo, 0.001);
    // 2 brackets + ceil(log2(2 / 0.001)) halvings.
    EXPECT_EQ(std::get<std::int64_t>(*find_field(row.fields, "max_offset_m_evaluations")), 13);
    // The summary kept is the one at the found value: captured there.
    EXPECT_EQ(std::get<bool>(*find_field(row.fields, "captured")), true);
    EXPECT_NEAR(std::get<double>(*find_field(row.fields, "margin_2_m")), d2, 1e-15);
  }
}

TEST(SweepBisection, ReportsBracketsThatDoNotHold) {
  TempDir dir;
  const char* head =
      "kind: capturability\n"
      "base: {omega: 3.0, max_steps: 1, foot_radius: 0.0, min_step_time: 0.4, "
      "max_step_length: 0.5}\n"
      "bisection:\n"
      "  name: m\n"
      "  parameter: icp_offset\n"
      "  tolerance: 0.01\n"
      "  success: {field: captured, equals: true}\n";
  const SweepCaseKind& kind = *SweepCaseRegistry::builtin().find("capturability");
  const SweepSpec low_fails =
      load_sweep_spec(dir.file("a.yaml", std::string(head) + "  low: 1.0\n  high: 2.0\n"));
  const SweepRow a = run_sweep_case(low_fails, kind, 0);
  EXPECT_EQ(std::get<std::string>(*find_field(a.fields, "m_status")), "fails_at_low");
  EXPECT_TRUE(std::holds_alternative<std::monostate>(*find_field(a.fields, "m")));
  const SweepSpec high_holds =
      load_sweep_spec(dir.file("b.yaml", std::string(head) + "  low: 0.0\n  high: 0.01\n"));
  const SweepRow b = run_sweep_case(high_holds, kind, 0);
  EXPECT_EQ(std::get<std::string>(*find_field(b.fields, "m_status")), "succeeds_at_high");
  EXPECT_EQ(std::get<double>(*find_field(b.fields, "m")), 0.01);
}

TEST(SweepCases, SampledFractionAgreesWithTheClosedFormAndFollowsTheSeed) {
  TempDir dir;
  const std::string p = dir.file("mc.yaml",
                                 "kind: capturability\n"
                                 "base: {omega: 3.2, min_step_time: 0.4, max_step_length: 0.4,\n"
                                 "       foot_radius: 0.05, max_steps: 1, samples: 20000,\n"
                                 "       sample_radius: 0.3}\n"
                                 "seeds: [1, 2]\n");
  const SweepSpec spec = load_sweep_spec(p);
  const SweepCaseKind& kind = *SweepCaseRegistry::builtin().find("capturability");
  const SweepRow r1 = run_sweep_case(spec, kind, 0), r2 = run_sweep_case(spec, kind, 1);
  const double d1 = margin(3.2, 0.4, 0.4, 0.05, 1);
  const double exact = (d1 / 0.3) * (d1 / 0.3);
  EXPECT_NEAR(std::get<double>(*find_field(r1.fields, "capturable_fraction")), exact, 1e-15);
  const double f1 = std::get<double>(*find_field(r1.fields, "sampled_capturable_fraction"));
  const double f2 = std::get<double>(*find_field(r2.fields, "sampled_capturable_fraction"));
  const double sigma = std::sqrt(exact * (1 - exact) / 20000.0);
  EXPECT_NEAR(f1, exact, 4 * sigma);
  EXPECT_NEAR(f2, exact, 4 * sigma);
  EXPECT_NE(f1, f2);  // another seed draws other samples
  const SweepRow again = run_sweep_case(spec, kind, 0);
  EXPECT_EQ(std::get<double>(*find_field(again.fields, "sampled_capturable_fraction")), f1);
}

TEST(SweepEngine, RerunsAndThreadCountsGiveIdenticalResultFiles) {
  TempDir dir;
  const std::string p = dir.file("grid.yaml", kGrid);
  const SweepReport a = run_sweep_file(p, dir.sub("a"), 1);
  run_sweep_file(p, dir.sub("b"), 1);
  run_sweep_file(p, dir.sub("c"), 3);
  EXPECT_TRUE(a.complete);
  EXPECT_EQ(a.computed, 24u);
  const std::string ra = read_text(dir.sub("a") + "/results.csv");
  EXPECT_EQ(count_lines(ra), 25u);
  EXPECT_EQ(ra, read_text(dir.sub("b") + "/results.csv"));
  EXPECT_EQ(ra, read_text(dir.sub("c") + "/results.csv"));
  EXPECT_EQ(read_text(dir.sub("a") + "/manifest.json"), read_text(dir.sub("c") + "/manifest.json"));
  EXPECT_EQ(read_text(dir.sub("a") + "/spec.yaml"), kGrid);
  // The table holds what the kind computes (margin closed form) for the case's parameters.
  std::istringstream lines(ra);
  std::string header, first;
  std::getline(lines, header);
  std::getline(lines, first);
  EXPECT_EQ(header.rfind("case,min_step_time,max_step_length,foot_radius,seed,case_seed,omega,", 0),
            0u)
      << header;
  EXPECT_EQ(first.rfind("0,0.3,0.4,0,7,", 0), 0u) << first;
}

TEST(SweepEngine, MergedShardsEqualOneRun) {
  TempDir dir;
  const std::string p = dir.file("grid.yaml", kGrid);
  run_sweep_file(p, dir.sub("one"), 2);
  std::vector<std::string> shards;
  for (int k = 3; k >= 1; --k) {  // any order
    const SweepReport r = run_sweep_file(p, dir.sub("s" + std::to_string(k)), 2, k, 3);
    EXPECT_EQ(r.shard_cases, 8u);
    shards.push_back(dir.sub("s" + std::to_string(k)));
  }
  std::ostringstream log;
  EXPECT_THROW(merge_sweep({shards[0], shards[1]}, dir.sub("merged"), log), std::invalid_argument);
  EXPECT_THROW(merge_sweep({shards[0], shards[0], shards[1]}, dir.sub("merged"), log),
               std::invalid_argument);
  merge_sweep(shards, dir.sub("merged"), log);
  EXPECT_EQ(read_text(dir.sub("merged") + "/results.csv"),
            read_text(dir.sub("one") + "/results.csv"));
  // The CLI merge does the same.
  std::ostringstream out, err;
  std::vector<std::string> args{"sweep", "merge", "--out", dir.sub("merged2")};
  args.insert(args.end(), shards.begin(), shards.end());
  EXPECT_EQ(run_cli(args, out, err), 0) << err.str();
  EXPECT_EQ(read_text(dir.sub("merged2") + "/results.csv"),
            read_text(dir.sub("one") + "/results.csv"));
}

TEST(SweepEngine, MergeRefusesAnIncompleteShardOrAnotherSpec) {
  TempDir dir;
  const std::string p = dir.file("grid.yaml", kGrid);
  run_sweep_file(p, dir.sub("s1"), 1, 1, 2);
  run_sweep_file(p, dir.sub("s2"), 1, 2, 2, false, 3);  // stopped after 3 of 12 cases
  std::ostringstream log;
  EXPECT_THROW(merge_sweep({dir.sub("s1"), dir.sub("s2")}, dir.sub("m"), log),
               std::invalid_argument);
  const std::string q = dir.file("other.yaml", std::string(kGrid) + "# another spec\n");
  run_sweep_file(q, dir.sub("t2"), 1, 2, 2);
  EXPECT_THROW(merge_sweep({dir.sub("s1"), dir.sub("t2")}, dir.sub("m"), log),
               std::invalid_argument);
}

TEST(SweepEngine, ResumeComputesOnlyTheMissingCases) {
  TempDir dir;
  const std::string p = dir.file("grid.yaml", kGrid);
  run_sweep_file(p, dir.sub("full"), 2);
  const SweepReport part = run_sweep_file(p, dir.sub("part"), 2, 1, 1, false, 10);
  EXPECT_FALSE(part.complete);
  EXPECT_FALSE(fs::exists(dir.sub("part") + "/results.csv"));
  // Without --resume the folder is refused; with it, 14 cases are computed.
  EXPECT_THROW(run_sweep_file(p, dir.sub("part"), 2), std::invalid_argument);
  const SweepReport rest = run_sweep_file(p, dir.sub("part"), 2, 1, 1, true);
  EXPECT_EQ(rest.resumed, 10u);
  EXPECT_EQ(rest.computed, 14u);
  EXPECT_EQ(count_lines(read_text(dir.sub("part") + "/journal.jsonl")), 24u);
  EXPECT_EQ(read_text(dir.sub("part") + "/results.csv"),
            read_text(dir.sub("full") + "/results.csv"));
  // Resuming a complete run computes nothing and keeps the table.
  const SweepReport none = run_sweep_file(p, dir.sub("part"), 2, 1, 1, true);
  EXPECT_EQ(none.computed, 0u);
  EXPECT_EQ(read_text(dir.sub("part") + "/results.csv"),
            read_text(dir.sub("full") + "/results.csv"));
}

TEST(SweepEngine, ResumeDropsATornLastLineAndRefusesAnotherSpec) {
  TempDir dir;
  const std::string p = dir.file("grid.yaml", kGrid);
  run_sweep_file(p, dir.sub("full"), 1);
  run_sweep_file(p, dir.sub("part"), 1, 1, 1, false, 5);
  {
    std::ofstream j(dir.sub("part") + "/journal.jsonl", std::ios::app | std::ios::binary);
    j << "{\"case\":5,\"fields\":{\"min_step";  // a write cut by a kill
  }
  const SweepReport rest = run_sweep_file(p, dir.sub("part"), 1, 1, 1, true);
  EXPECT_EQ(rest.resumed, 5u);
  EXPECT_EQ(rest.computed, 19u);
  EXPECT_EQ(read_text(dir.sub("part") + "/results.csv"),
            read_text(dir.sub("full") + "/results.csv"));
  const std::string q = dir.file("other.yaml", std::string(kGrid) + "# changed\n");
  EXPECT_THROW(run_sweep_file(q, dir.sub("part"), 1, 1, 1, true), std::invalid_argument);
  EXPECT_THROW(run_sweep_file(p, dir.sub("part"), 1, 1, 2, true),
               std::invalid_argument);  // other shard
}

TEST(SweepEngine, AKindErrorBecomesAnErrorRow) {
  SweepCaseRegistry reg;
  reg.add(SweepCaseKind{"odd_fails", "throws for odd x", [](const SweepCaseInput&) {},
                        [](const SweepCaseInput& in) -> SweepSummary {
                          const int x = in.config["x"].as<int>();
                          if (x % 2 == 1) throw std::runtime_error("odd x");
                          return {{"half", std::int64_t{x / 2}}};
                        }});
  EXPECT_THROW(reg.add(SweepCaseKind{"odd_fails", "", [](const SweepCaseInput&) {},
                                     [](const SweepCaseInput&) { return SweepSummary{}; }}),
               std::invalid_argument);
  TempDir dir;
  const std::string p = dir.file("k.yaml", "kind: odd_fails\nparameters:\n  x: [2, 3, 4]\n");
  SweepOptions o;
  o.out_dir = dir.sub("out");
  std::ostringstream log;
  const SweepReport r = run_sweep(load_sweep_spec(p), reg, o, log);
  EXPECT_EQ(r.errors, 1u);
  const std::string csv = read_text(dir.sub("out") + "/results.csv");
  EXPECT_NE(csv.find("case,x,seed,case_seed,half,error\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",odd x\n"), std::string::npos) << csv;
}

}  // namespace
}  // namespace fmpc::experiments
