// The weight tables in data/weights/ (plain data for experiments/) agree with the structs that
// mpc::table_2_1 and mpc::table_2_2 build, field by field.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <string>

#include "fmpc/mpc/mpc_problem.hpp"

namespace fmpc::mpc {
namespace {

void expect_same(const YAML::Node& node, const MpcWeights& w, const std::string& what) {
  EXPECT_DOUBLE_EQ(node["q_xi"].as<double>(), w.q_xi) << what;
  EXPECT_DOUBLE_EQ(node["q_f"].as<double>(), w.q_f) << what;
  EXPECT_DOUBLE_EQ(node["q_v"].as<double>(), w.q_v) << what;
  EXPECT_DOUBLE_EQ(node["q_fp"].as<double>(), w.q_fp) << what;
  EXPECT_DOUBLE_EQ(node["r_xi"].as<double>(), w.r_xi) << what;
  EXPECT_DOUBLE_EQ(node["r_f"].as<double>(), w.r_f) << what;
  EXPECT_DOUBLE_EQ(node["r_theta"].as<double>(), w.r_theta) << what;
  EXPECT_EQ(node["steps"].as<int>(), w.steps) << what;
}

TEST(WeightsData, Table21RowsMatchTheStructs) {
  const YAML::Node doc =
      YAML::LoadFile(std::string(FMPC_SOURCE_DIR) + "/data/weights/table_2_1.yaml");
  const YAML::Node plans = doc["plans"];
  ASSERT_EQ(plans.size(), 3u);
  for (const YAML::Node& row : plans) {
    const int plan = row["plan"].as<int>();
    expect_same(row, table_2_1(plan), "plan " + std::to_string(plan));
  }
}

TEST(WeightsData, Table22MatchesTheStruct) {
  const YAML::Node doc =
      YAML::LoadFile(std::string(FMPC_SOURCE_DIR) + "/data/weights/table_2_2.yaml");
  expect_same(doc, table_2_2(), "table 2.2");
}

}  // namespace
}  // namespace fmpc::mpc
