// A Maros-Meszaros subset solved by the interior point, checked against the published optimal
// objectives (../shared/data/maros_meszaros/reference.csv) with the benchmark's own acceptance
// rule: objective within 1e-6 relative and no constraint violated by more than 1e-6 (1 + |rhs|).
// Skipped with a message when the data folder is absent.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "fmpc/experiments/qp_bench.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace fmpc::miqp {
namespace {

namespace fs = std::filesystem;

std::string suite_dir() {
  const char* env = std::getenv("FMPC_SHARED_DIR");
  const std::string shared = env != nullptr ? env : FMPC_SHARED_DIR;
  return shared + "/data/maros_meszaros";
}

class MarosMeszaros : public ::testing::TestWithParam<std::string> {};

TEST_P(MarosMeszaros, IpmMatchesTheReferenceObjective) {
  const std::string dir = suite_dir();
  if (!fs::exists(dir + "/reference.csv"))
    GTEST_SKIP() << "Maros-Meszaros data not found at " << dir
                 << " (set FMPC_SHARED_DIR to the folder holding data/maros_meszaros)";
  static const std::map<std::string, double> refs =
      experiments::read_reference_csv(dir + "/reference.csv");
  const std::string name = GetParam();
  ASSERT_TRUE(refs.count(name)) << name << " has no reference";
  const Problem p = read_problem(dir + "/" + name + ".QPS");
  IpmSettings s;
  s.time_limit_s = 60.0;  // a safety net against hangs, not a timing check
  const Result r = solve_ipm(p, s);
  EXPECT_EQ(r.status, Status::solved) << name;
  const double ref = refs.at(name);
  const experiments::Acceptance a = experiments::accept(p, r, &ref);
  EXPECT_TRUE(a.objective_ok) << name << ": objective " << a.objective << ", reference " << ref;
  EXPECT_TRUE(a.feasible) << name << ": scaled violation " << a.violation;
}

// Small and medium problems from each of the three parts of the set (CUTE, Brunel, misc.),
// with equality rows, ranges, free and fixed variables and rank-deficient Q among them.
INSTANTIATE_TEST_SUITE_P(
    Subset, MarosMeszaros,
    ::testing::Values("HS21", "HS35", "HS35MOD", "HS51", "HS52", "HS53", "HS76", "HS118", "HS268",
                      "TAME", "ZECEVIC2", "QPTEST", "GENHS28", "LOTSCHD", "QAFIRO", "DUALC1",
                      "PRIMALC1", "QADLITTL", "QPCBLEND", "QSCAGR7", "QSC205", "CVXQP1_S",
                      "CVXQP2_S", "CVXQP3_S", "QRECIPE", "DPKLO1", "QBORE3D", "DUAL4"),
    [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace fmpc::miqp
