// Tests of the CBF reader: a hand-written instance with every supported cone (expected Problem
// worked out by hand below), cone semantics checked on points, malformed files, and every CBLIB
// instance of ../shared/data/cblib_misocp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>

#include "fmpc/miqp/cbf_reader.hpp"
#include "fmpc/miqp/text_input.hpp"
#include "support/test_data.hpp"

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using fmpc_test::data_path;

std::string shared_dir() {
  const char* env = std::getenv("FMPC_SHARED_DIR");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string(FMPC_SHARED_DIR);
}

Eigen::MatrixXd dense(const SparseMatrix& m) { return Eigen::MatrixXd(m); }

/// tests/data/all_cones_v3.cbf (MAX, 10 variables, 9 CBF constraint rows), by hand, h = 1/√2:
///  VAR: x0 ∈ L+, x1 ∈ L-, x2 ∈ L=, x3 free, (x4, x5, x6) ∈ Q, (x7, x8, x9) ∈ QR.
///  CON (g = A_c x + b_c): g0 = x0 + 2 x3 - 1 ∈ L+, g1 = 3 x1 + 2 ∈ L-, g2 = x2 - x3 ∈ L=,
///  g3 = 5 x0 free (dropped), (g4, g5) = (x4 + 1, 2 x5) ∈ Q, (g6, g7, g8) = (x7, x8 + 3, x9) ∈ QR.
///  Our rows s = b - A x: [g0, -g1] nonnegative, [g2] zero, [g4, g5] SOC,
///  [(g6 + g7) h, (g6 - g7) h, g8] SOC, then the variable cones [x4, x5, x6] SOC and
///  [(x7 + x8) h, (x7 - x8) h, x9] SOC.
void expect_all_cones(const Problem& p) {
  const double h = 1.0 / std::sqrt(2.0);
  ASSERT_EQ(p.num_vars(), 10);
  ASSERT_EQ(p.num_rows(), 14);
  const std::vector<Cone> cones = {{ConeType::nonnegative, 2},  {ConeType::zero, 1},
                                   {ConeType::second_order, 2}, {ConeType::second_order, 3},
                                   {ConeType::second_order, 3}, {ConeType::second_order, 3}};
  EXPECT_EQ(p.cones, cones);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(14, 10);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(14);
  A(0, 0) = -1, A(0, 3) = -2, b[0] = -1;  // s0 = g0
  A(1, 1) = 3, b[1] = -2;                 // s1 = -g1
  A(2, 2) = -1, A(2, 3) = 1;              // s2 = g2
  A(3, 4) = -1, b[3] = 1;                 // s3 = g4
  A(4, 5) = -2;                           // s4 = g5
  A(5, 7) = -h, A(5, 8) = -h, b[5] = 3 * h;
  A(6, 7) = -h, A(6, 8) = h, b[6] = -3 * h;
  A(7, 9) = -1;
  A(8, 4) = -1, A(9, 5) = -1, A(10, 6) = -1;
  A(11, 7) = -h, A(11, 8) = -h;
  A(12, 7) = -h, A(12, 8) = h;
  A(13, 9) = -1;
  EXPECT_LT((dense(p.A) - A).lpNorm<Eigen::Infinity>(), 1e-15);
  EXPECT_LT((p.b - b).lpNorm<Eigen::Infinity>(), 1e-15);
  // MAX x0 - 2 x3 + 0.5 x9 + 4 becomes MIN -x0 + 2 x3 - 0.5 x9 - 4.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(10);
  q[0] = -1, q[3] = 2, q[9] = -0.5;
  EXPECT_EQ(p.q, q);
  EXPECT_EQ(p.r, -4.0);
  EXPECT_EQ(p.P.rows(), 10);
  EXPECT_EQ(p.P.nonZeros(), 0);
  Eigen::VectorXd lb = Eigen::VectorXd::Constant(10, -kInf);
  Eigen::VectorXd ub = Eigen::VectorXd::Constant(10, kInf);
  lb[0] = 0, ub[1] = 0, lb[2] = 0, ub[2] = 0;
  EXPECT_EQ(p.lb, lb);
  EXPECT_EQ(p.ub, ub);
  EXPECT_EQ(p.integer_vars, (std::vector<int>{0, 3}));
}

TEST(CbfReader, AllConesFileGivesTheHandComputedProblem) {
  expect_all_cones(read_cbf(data_path("all_cones_v3.cbf")));
}

TEST(CbfReader, VersionsOneTwoThreeReadAlike) {
  const std::string v3 = read_text_file(data_path("all_cones_v3.cbf"));
  const std::string v1 = read_text_file(data_path("all_cones_v1.cbf"));
  ASSERT_NE(v1, v3);
  expect_all_cones(parse_cbf(v1));
  std::string v2 = v3;
  v2.replace(v2.find("VER\n3"), 5, "VER\n2");
  expect_all_cones(parse_cbf(v2));
  expect_all_cones(read_problem(data_path("all_cones_v1.cbf")));
}

/// max over the SOC blocks of ‖u‖ - t, and min over the nonnegative rows, of s = b - A x.
struct ConeCheck {
  double soc_excess = -kInf;
  double nonneg_min = kInf;
};
ConeCheck check_cones(const Problem& p, const Eigen::VectorXd& x) {
  const Eigen::VectorXd s = p.b - p.A * x;
  ConeCheck c;
  int row = 0;
  for (const Cone& k : p.cones) {
    if (k.type == ConeType::second_order) {
      c.soc_excess = std::max(c.soc_excess, s.segment(row + 1, k.dim - 1).norm() - s[row]);
    } else if (k.type == ConeType::nonnegative) {
      c.nonneg_min = std::min(c.nonneg_min, s.segment(row, k.dim).minCoeff());
    }
    row += k.dim;
  }
  return c;
}

TEST(CbfReader, RotatedConeBecomesAnEquivalentSecondOrderCone) {
  // VAR (x0, x1, x2, x3) ∈ QR: 2 x0 x1 ≥ x2² + x3², x0, x1 ≥ 0.
  const Problem p = parse_cbf("VER\n3\nVAR\n4 1\nQR 4\n");
  ASSERT_EQ(p.cones, (std::vector<Cone>{{ConeType::second_order, 4}}));
  const Eigen::Vector4d inside(2.0, 1.0, 1.5, 1.0);    // 4 ≥ 3.25
  const Eigen::Vector4d boundary(2.0, 1.0, 1.6, 1.2);  // 4 = 2.56 + 1.44
  const Eigen::Vector4d outside(2.0, 1.0, 2.0, 0.1);   // 4 < 4.01
  const Eigen::Vector4d negative(-2.0, -1.0, 0.5, 0);  // 2 x0 x1 = 4 ≥ 0.25 but x0, x1 < 0
  EXPECT_LT(check_cones(p, inside).soc_excess, 0.0);
  EXPECT_NEAR(check_cones(p, boundary).soc_excess, 0.0, 1e-14);
  EXPECT_GT(check_cones(p, outside).soc_excess, 0.0);
  EXPECT_GT(check_cones(p, negative).soc_excess, 0.0);
}

TEST(CbfReader, LessThanRowsAreNegated) {
  // CON g = x0 - 3 ∈ L-  (x0 ≤ 3): s = 3 - x0 ≥ 0.
  const Problem p = parse_cbf(
      "VER\n1\nVAR\n1 1\nF 1\nCON\n1 1\nL- 1\nACOORD\n1\n0 0 1\n"
      "BCOORD\n1\n0 -3\n");
  EXPECT_GE(check_cones(p, Eigen::VectorXd::Constant(1, 2.9)).nonneg_min, 0.0);
  EXPECT_LT(check_cones(p, Eigen::VectorXd::Constant(1, 3.1)).nonneg_min, 0.0);
  EXPECT_EQ(p.lb.size(), 0);  // no bounded variable: no bounds at all
}

TEST(CbfReader, OneDimensionalQuadraticConesAreOrthants) {
  // Q¹ = {t ≥ 0}, QR² = {(a, b) ≥ 0}: stored as nonnegative rows (merged into one block).
  const Problem p = parse_cbf("VER\n3\nVAR\n3 2\nQ 1\nQR 2\n");
  EXPECT_EQ(p.cones, (std::vector<Cone>{{ConeType::nonnegative, 3}}));
  EXPECT_EQ(dense(p.A), -Eigen::MatrixXd::Identity(3, 3));
}

struct BadInput {
  const char* what;
  std::string text;
  int line;
  const char* message_part;
};

TEST(CbfReader, MalformedInputNamesTheLine) {
  const std::string head = "VER\n3\nVAR\n2 1\nF 2\n";  // lines 1-5
  const std::vector<BadInput> cases = {
      {"no VER first", "VAR\n2 1\nF 2\n", 1, "VER"},
      {"version 4", "VER\n4\n", 2, "version"},
      {"cone dims do not add up", "VER\n3\nVAR\n3 2\nF 1\nL+ 1\n", 6, "adding up to 3"},
      {"cone larger than declared", "VER\n3\nVAR\n2 1\nF 3\n", 5, "cone dimension"},
      {"truncated cone list", "VER\n3\nVAR\n4 2\nF 2\n", 6, "end of file"},
      {"fewer ACOORD entries than announced",
       head + "CON\n1 1\nL+ 1\nACOORD\n3\n0 0 1\n0 1 1\nBCOORD\n1\n0 1\n", 13, "ACOORD entry"},
      {"row index out of range", head + "CON\n1 1\nL+ 1\nACOORD\n1\n1 0 1\n", 11,
       "constraint index"},
      {"column index out of range", head + "OBJACOORD\n1\n2 1.0\n", 8, "variable index"},
      {"nan coefficient", head + "OBJACOORD\n1\n0 nan\n", 8, "finite number"},
      {"inf constant", head + "OBJBCOORD\ninf\n", 7, "finite number"},
      {"bad integer", head + "INT\n1\n0.5\n", 8, "variable index"},
      {"duplicate ACOORD", head + "CON\n1 1\nL+ 1\nACOORD\n2\n0 0 1\n0 0 2\n", 12,
       "duplicate ACOORD"},
      {"unsupported PSDCON", head + "PSDCON\n1\n2\n", 6, "PSDCON"},
      {"unsupported exponential cone", "VER\n3\nVAR\n3 1\nEXP 3\n", 5, "EXP"},
      {"unsupported power cones", "VER\n3\nPOWCONES\n1 2\n2\n1 1\n", 3, "POWCONES"},
      {"unknown keyword", head + "FOO\n", 6, "unknown CBF keyword"},
      {"unknown cone", "VER\n3\nVAR\n2 1\nZ 2\n", 5, "unknown cone"},
      {"missing VAR", "VER\n3\nOBJSENSE\nMIN\n", 5, "missing VAR"},
      {"empty problem", "VER\n3\nVAR\n0 0\n", 5, "no variables"},
      {"bad sense", "VER\n3\nOBJSENSE\nUP\n", 4, "MIN or MAX"},
      {"ACOORD before CON", head + "ACOORD\n0\n", 6, "after CON"},
      {"huge dimension", "VER\n3\nVAR\n99999999999 1\n", 4, "dimension"},
      {"keyword with extra words", "VER 3\n", 1, "keyword"},
  };
  for (const BadInput& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      parse_cbf(c.text, "bad.cbf");
      ADD_FAILURE() << "no ParseError for " << c.what;
    } catch (const ParseError& e) {
      EXPECT_EQ(e.file(), "bad.cbf");
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message_part), std::string::npos) << e.what();
    }
  }
}

TEST(CbfReader, CommentsAndBlankLinesAreSkipped) {
  const Problem p = parse_cbf("# c\n\nVER\n# c\n3\n\n\nVAR\n  2 1  \n# c\nL+ 2\r\n");
  EXPECT_EQ(p.lb, Eigen::Vector2d::Zero());
  EXPECT_EQ(p.num_rows(), 0);
}

/// Every CBLIB instance of the shared data set reads; n and the integer count match the
/// reference.csv columns (taken from each file's header by the data set's authors).
TEST(CbfReader, ReadsEveryCblibInstance) {
  const std::string dir = shared_dir() + "/data/cblib_misocp";
  if (!std::filesystem::is_directory(dir)) {
    GTEST_SKIP() << "CBLIB data not found at " << dir << " (set FMPC_SHARED_DIR)";
  }
  std::ifstream csv(dir + "/reference.csv");
  ASSERT_TRUE(csv.good()) << dir << "/reference.csv";
  std::string line;
  std::getline(csv, line);  // header: instance,variables,integers,constraints,sense,...
  std::map<std::string, std::pair<int, int>> expected;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::string name, vars, ints;
    std::getline(ss, name, ',');
    std::getline(ss, vars, ',');
    std::getline(ss, ints, ',');
    expected[name] = {std::stoi(vars), std::stoi(ints)};
  }
  int read = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    if (path.size() < 7 || path.substr(path.size() - 7) != ".cbf.gz") continue;
    SCOPED_TRACE(path);
    const Problem p = read_problem(path);
    const auto it = expected.find(p.name);
    ASSERT_NE(it, expected.end()) << p.name << " not in reference.csv";
    EXPECT_EQ(p.num_vars(), it->second.first);
    EXPECT_EQ(static_cast<int>(p.integer_vars.size()), it->second.second);
    EXPECT_EQ(p.A.cols(), p.num_vars());
    int dims = 0;
    for (const Cone& k : p.cones) dims += k.dim;
    EXPECT_EQ(dims, p.num_rows());
    EXPECT_TRUE(p.b.allFinite());
    ++read;
  }
  EXPECT_EQ(read, 120);
}

}  // namespace
}  // namespace fmpc::miqp
