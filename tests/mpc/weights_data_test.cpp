// The weight structs mpc::table_2_1 and mpc::table_2_2 hold the numbers of the dissertation's
// Tables 2.1 (planner, one row per plan) and 2.2 (controller), typed here from the tables
// (Q_ξ weighs the DCM velocity and R_ξ the DCM acceleration: Appendix B, ERRATA 2.25 vs 2.50).
#include <gtest/gtest.h>

#include <string>

#include "fmpc/mpc/mpc_problem.hpp"

namespace fmpc::mpc {
namespace {

void expect_same(const MpcWeights& table, const MpcWeights& w, const std::string& what) {
  EXPECT_DOUBLE_EQ(table.q_xi, w.q_xi) << what;
  EXPECT_DOUBLE_EQ(table.q_f, w.q_f) << what;
  EXPECT_DOUBLE_EQ(table.q_v, w.q_v) << what;
  EXPECT_DOUBLE_EQ(table.q_fp, w.q_fp) << what;
  EXPECT_DOUBLE_EQ(table.r_xi, w.r_xi) << what;
  EXPECT_DOUBLE_EQ(table.r_f, w.r_f) << what;
  EXPECT_DOUBLE_EQ(table.r_theta, w.r_theta) << what;
  EXPECT_EQ(table.steps, w.steps) << what;
}

MpcWeights row(double q_xi, double r_xi, double r_f, int steps) {
  MpcWeights w;
  w.q_xi = q_xi;
  w.q_f = 1.0e6;
  w.q_v = 100.0;
  w.q_fp = 5.0e-4;
  w.r_xi = r_xi;
  w.r_f = r_f;
  w.r_theta = 2.5;
  w.steps = steps;
  return w;
}

TEST(WeightsData, Table21RowsMatchTheStructs) {
  // Table 2.1: the three plans differ in R_f and the number of steps in the window.
  expect_same(row(1.0e-2, 5.0e-2, 10.0, 2), table_2_1(1), "plan 1");
  expect_same(row(1.0e-2, 5.0e-2, 5.0, 4), table_2_1(2), "plan 2");
  expect_same(row(1.0e-2, 5.0e-2, 2.0, 8), table_2_1(3), "plan 3");
}

TEST(WeightsData, Table22MatchesTheStruct) {
  // Table 2.2 (walking and push recovery; the cinder-block run raises R_f to 100, 2.6.2).
  expect_same(row(1.0e-4, 1.0e-3, 2.5, 1), table_2_2(), "table 2.2");
}

}  // namespace
}  // namespace fmpc::mpc
