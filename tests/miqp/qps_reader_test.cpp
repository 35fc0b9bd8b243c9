// Tests of the QPS / MPS reader on hand-written files whose Problem is worked out by hand below.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "fmpc/miqp/qps_reader.hpp"
#include "fmpc/miqp/text_input.hpp"
#include "support/test_data.hpp"

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using fmpc_test::data_path;

/// The file's bytes as stored (read_text_file would inflate a gzip stream).
std::string raw_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Eigen::MatrixXd dense(const SparseMatrix& m) { return Eigen::MatrixXd(m); }

/// ½xᵀPx + qᵀx + r computed here, independently of Problem::objective.
double objective_at(const Problem& p, const Eigen::VectorXd& x) {
  return 0.5 * x.dot(dense(p.P) * x) + p.q.dot(x) + p.r;
}

/// Worked out by hand from tests/data/all_features_fixed.qps (see the file):
///  rows, in file order: COST (N, objective), EQ1 (E, rhs 4), EQ2 (E, rhs 2, range +3 -> [2, 5]),
///  EQ3 (E, rhs 1, range -2 -> [-1, 1]), LIM1 (L, rhs 8), LIM2 (L, rhs 6, range -4 -> [2, 6]),
///  GEQ1 (G, rhs -1), GEQ2 (G, rhs 3, range 2 -> [3, 5]), FREE (N, dropped).
///  Our rows: zero cone {EQ1}, then the nonnegative cone of the sides in file order, upper
///  before lower: EQ2:upper, EQ2:lower, EQ3:upper, EQ3:lower, LIM1, LIM2:upper, LIM2:lower,
///  GEQ1, GEQ2:upper, GEQ2:lower. A lower side l <= a'x is the row -a'x + s = -l.
void expect_all_features(const Problem& p) {
  ASSERT_EQ(p.num_vars(), 10);
  ASSERT_EQ(p.num_rows(), 11);
  EXPECT_EQ(p.name, "ALLFEAT");
  const std::vector<std::string> vars = {"X1", "X2", "X3", "X4", "X5",
                                         "X6", "X7", "X8", "X9", "X10"};
  EXPECT_EQ(p.var_names, vars);
  const std::vector<std::string> rows = {"EQ1",       "EQ2:upper",  "EQ2:lower",  "EQ3:upper",
                                         "EQ3:lower", "LIM1",       "LIM2:upper", "LIM2:lower",
                                         "GEQ1",      "GEQ2:upper", "GEQ2:lower"};
  EXPECT_EQ(p.row_names, rows);
  ASSERT_EQ(p.cones.size(), 2u);
  EXPECT_EQ(p.cones[0], (Cone{ConeType::zero, 1}));
  EXPECT_EQ(p.cones[1], (Cone{ConeType::nonnegative, 10}));

  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(11, 10);
  //        X1 X2 X3 X4 X5 X6 X7 X8 X9 X10
  A.row(0) << 1, 0, 0, -1, 0, 0, 0, 0, 0, 0;    // EQ1: x1 - x4 = 4
  A.row(1) << 0, 1, 0, 0, 0, 2, 0, 0, 0, 0;     // EQ2 <= 5
  A.row(2) << 0, -1, 0, 0, 0, -2, 0, 0, 0, 0;   // EQ2 >= 2
  A.row(3) << 0, 0, 1, 0, 0, 0, 0, 0, 4, 0;     // EQ3 <= 1
  A.row(4) << 0, 0, -1, 0, 0, 0, 0, 0, -4, 0;   // EQ3 >= -1
  A.row(5) << 2, 0, 0, 0, 1, 0, 0, 0, 0, 1;     // LIM1 <= 8 (FREE's entry 9 x1 dropped)
  A.row(6) << 0, 0, 1, 0, 0, 0, -1, 0, 0, 0;    // LIM2 <= 6
  A.row(7) << 0, 0, -1, 0, 0, 0, 1, 0, 0, 0;    // LIM2 >= 2
  A.row(8) << 0, -1, 0, 0, 1, 0, 0, 0, 0, 0;    // GEQ1: x2 - x5 >= -1
  A.row(9) << 0, 0, 3, 0, 0, 0, 0, 1, 0, 0;     // GEQ2 <= 5
  A.row(10) << 0, 0, -3, 0, 0, 0, 0, -1, 0, 0;  // GEQ2 >= 3
  EXPECT_EQ(dense(p.A), A);
  Eigen::VectorXd b(11);
  b << 4, 5, -2, 1, 1, 8, 6, -2, 1, 5, -3;
  EXPECT_EQ(p.b, b);

  Eigen::VectorXd q = Eigen::VectorXd::Zero(10);
  q[0] = 1.0, q[1] = -2.0, q[3] = 0.5;
  EXPECT_EQ(p.q, q);
  EXPECT_EQ(p.r, -7.5);  // RHS 7.5 on the objective row is minus the constant
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(10, 10);
  P(0, 0) = 2, P(0, 1) = P(1, 0) = 1, P(1, 1) = 4, P(3, 3) = 1;
  EXPECT_EQ(dense(p.P), P);

  Eigen::VectorXd lb(10), ub(10);
  lb << 0, -3, 2, -kInf, -kInf, -kInf, 0, 0, -2, -kInf;
  ub << 4, kInf, 2, kInf, kInf, -1, kInf, 1, 7, -3;
  EXPECT_EQ(p.lb, lb);  // X6 (UP -1) and X10 (UI -3): negative upper bound, lower -> -inf
  EXPECT_EQ(p.ub, ub);
  EXPECT_EQ(p.integer_vars, (std::vector<int>{2, 3, 7, 8, 9}));  // MARKER X3 X4, BV X8, LI/UI
}

TEST(QpsReader, FixedFormatFileGivesTheHandComputedProblem) {
  expect_all_features(read_qps(data_path("all_features_fixed.qps")));
}

TEST(QpsReader, FreeFormatWithQmatrixGivesTheSameProblem) {
  // Same problem written in free format, one entry per line, no set names, QMATRIX (both
  // triangles) instead of QUADOBJ (lower triangle): the P must come out identical.
  expect_all_features(read_qps(data_path("all_features_free.qps")));
}

TEST(QpsReader, QmatrixAndQuadobjGiveTheSameP) {
  const std::string head =
      "NAME T\nROWS\n N OBJ\n L C\nCOLUMNS\n X OBJ 1 C 1\n Y C 1\n Z C 1\nRHS\n R C 1\n";
  const Problem lower = parse_qps(head + "QUADOBJ\n X X 2\n Y X -1\n Z Y 0.5\n Z Z 3\nENDATA\n");
  const Problem full =
      parse_qps(head + "QMATRIX\n X X 2\n X Y -1\n Y X -1\n Y Z 0.5\n Z Y 0.5\n Z Z 3\nENDATA\n");
  Eigen::MatrixXd P(3, 3);
  P << 2, -1, 0, -1, 0, 0.5, 0, 0.5, 3;
  EXPECT_EQ(dense(lower.P), P);
  EXPECT_EQ(dense(full.P), P);
}

TEST(QpsReader, BlanksInsideNamesAreReadByColumnPosition) {
  // tests/data/spaces_fixed.qps: min x1 + 2 x2 + ½(x1² + x1 x2 + x2 x1)
  //   s.t. x1 + x2 <= 4 (row "LIM 1"), x1 >= 1 (row "LIM 2"), 0 <= x2 <= 3.
  const Problem p = read_qps(data_path("spaces_fixed.qps"));
  ASSERT_EQ(p.num_vars(), 2);
  EXPECT_EQ(p.var_names, (std::vector<std::string>{"X 1", "X 2"}));
  EXPECT_EQ(p.row_names, (std::vector<std::string>{"LIM 1", "LIM 2"}));
  Eigen::MatrixXd A(2, 2);
  A << 1, 1, -1, 0;
  EXPECT_EQ(dense(p.A), A);
  EXPECT_EQ(p.b, Eigen::Vector2d(4, -1));
  EXPECT_EQ(p.q, Eigen::Vector2d(1, 2));
  Eigen::Matrix2d P;
  P << 1, 0.5, 0.5, 0;
  EXPECT_EQ(dense(p.P), Eigen::MatrixXd(P));
  EXPECT_EQ(p.ub, Eigen::Vector2d(kInf, 3));
}

// HS21 as distributed with Maros-Meszaros: min 0.01 x1² + x2² - 100, optimum x = (2, 0) with
// f = 0.01·4 - 100 = -99.96 (the published optimum), the -100 coming from RHS OBJ.FUNC 100.
const char* kHs21 =
    "NAME          HS21\n"
    "ROWS\n"
    "  N OBJ.FUNC\n"
    "  G R------1\n"
    "COLUMNS\n"
    "    C------1  R------1  0.100000e+02\n"
    "    C------2  R------1  -.100000e+01\n"
    "RHS\n"
    "    RHS       OBJ.FUNC  0.100000e+03\n"
    "    RHS       R------1  0.100000e+02\n"
    "RANGES\n"
    "BOUNDS\n"
    " LO BOUNDS    C------1  0.200000e+01\n"
    " UP BOUNDS    C------1  0.500000e+02\n"
    " LO BOUNDS    C------2  -.500000e+02\n"
    " UP BOUNDS    C------2  0.500000e+02\n"
    "QUADOBJ\n"
    "    C------1  C------1  0.200000e-01\n"
    "    C------2  C------2  0.200000e+01\n"
    "ENDATA\n";

TEST(QpsReader, ObjectiveConstantComesFromTheObjectiveRowRhs) {
  const Problem p = parse_qps(kHs21, "HS21.QPS");
  EXPECT_EQ(p.r, -100.0);
  EXPECT_NEAR(objective_at(p, Eigen::Vector2d(2.0, 0.0)), -99.96, 1e-12);
  // the G row 10 x1 - x2 >= 10 is stored as -10 x1 + x2 + s = -10
  EXPECT_EQ(dense(p.A), (Eigen::MatrixXd(1, 2) << -10, 1).finished());
  EXPECT_EQ(p.b, Eigen::VectorXd::Constant(1, -10.0));
}

TEST(QpsReader, ObjsenseMaxNegatesTheObjective) {
  const std::string body =
      "ROWS\n N OBJ\n L C\nCOLUMNS\n X OBJ 3 C 1\nRHS\n R OBJ 2 C 1\nQUADOBJ\n X X -4\nENDATA\n";
  const Problem mn = parse_qps("NAME T\n" + body);
  const Problem mx = parse_qps("NAME T\nOBJSENSE\n    MAX\n" + body);
  const Problem mx_inline = parse_qps("NAME T\nOBJSENSE MAXIMIZE\n" + body);
  EXPECT_EQ(mn.q[0], 3.0);
  EXPECT_EQ(mn.r, -2.0);
  EXPECT_EQ(mx.q[0], -3.0);
  EXPECT_EQ(mx.r, 2.0);
  EXPECT_EQ(dense(mx.P)(0, 0), 4.0);
  EXPECT_EQ(dense(mx_inline.P), dense(mx.P));
  EXPECT_EQ(mx_inline.q, mx.q);
}

TEST(QpsReader, NegativeUpperBoundKeepsAnExplicitLowerBound) {
  const Problem p = parse_qps(
      "NAME T\nROWS\n N OBJ\nCOLUMNS\n X OBJ 1\n Y OBJ 1\nBOUNDS\n LO B X -5\n UP B X -1\n"
      " UP B Y -2\nENDATA\n");
  EXPECT_EQ(p.lb, Eigen::Vector2d(-5, -kInf));
  EXPECT_EQ(p.ub, Eigen::Vector2d(-1, -2));
  EXPECT_EQ(p.num_rows(), 0);
}

TEST(QpsReader, OnlyTheFirstRhsSetIsUsed) {
  const Problem p =
      parse_qps("NAME T\nROWS\n N OBJ\n L C\nCOLUMNS\n X C 1\nRHS\n R1 C 3\n R2 C 7\nENDATA\n");
  EXPECT_EQ(p.b[0], 3.0);
}

struct BadInput {
  const char* what;
  std::string text;
  int line;
  const char* message_part;
};

TEST(QpsReader, MalformedInputNamesTheLine) {
  const std::string rows = "NAME T\nROWS\n N OBJ\n L C\n";  // lines 1-4
  const std::vector<BadInput> cases = {
      {"truncated", rows + "COLUMNS\n X C 1\n", 7, "missing ENDATA"},
      {"unknown section", rows + "COLUMNS\n X C 1\nFOO\nENDATA\n", 7, "unknown section"},
      {"bad number", rows + "COLUMNS\n X C 1.5.2\nENDATA\n", 6, "1.5.2"},
      {"nan value", rows + "COLUMNS\n X C nan\nENDATA\n", 6, "finite number"},
      {"unknown row", rows + "COLUMNS\n X D 1\nENDATA\n", 6, "unknown row 'D'"},
      {"unknown column in bounds", rows + "COLUMNS\n X C 1\nBOUNDS\n UP B Y 1\nENDATA\n", 8,
       "unknown column 'Y'"},
      {"semi-continuous", rows + "COLUMNS\n X C 1\nBOUNDS\n SC B X 1\nENDATA\n", 8, "SC"},
      {"bad bound type", rows + "COLUMNS\n X C 1\nBOUNDS\n XX B X 1\nENDATA\n", 8, "bound type"},
      {"duplicate entry", rows + "COLUMNS\n X C 1\n X C 2\nENDATA\n", 7, "duplicate COLUMNS"},
      {"duplicate quad pair", rows + "COLUMNS\n X C 1\n Y C 1\nQUADOBJ\n X Y 1\n Y X 1\nENDATA\n",
       10, "duplicate QUADOBJ"},
      {"empty problem", rows + "COLUMNS\nENDATA\n", 6, "no columns"},
      {"missing COLUMNS", rows + "ENDATA\n", 5, "missing COLUMNS"},
      {"RHS before COLUMNS", rows + "RHS\n R C 1\nENDATA\n", 5, "after COLUMNS"},
      {"bad row type", "NAME T\nROWS\n Q OBJ\n", 3, "row type"},
      {"quadratic constraint", rows + "COLUMNS\n X C 1\nQSECTION C\n X X 1\nENDATA\n", 7,
       "quadratic constraints"},
      {"unsupported section", rows + "COLUMNS\n X C 1\nQCMATRIX C\nENDATA\n", 7, "unsupported"},
      {"data before ROWS", "NAME T\n X C 1\n", 2, "outside of a section"},
      {"unmatched marker", rows + "COLUMNS\n M 'MARKER' 'INTEND'\nENDATA\n", 6, "INTEND"},
      {"binary garbage in a data line", "NAME T\nROWS\n \x01\xff\x80 C\n", 3, "row type"},
      {"binary garbage as a header", "NAME T\nROWS\n\x01\xff\x80 C\n", 3, "unknown section"},
  };
  for (const BadInput& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      parse_qps(c.text, "bad.qps");
      ADD_FAILURE() << "no ParseError for " << c.what;
    } catch (const ParseError& e) {
      EXPECT_EQ(e.file(), "bad.qps");
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message_part), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("bad.qps:" + std::to_string(c.line) + ": ", 0), 0u)
          << e.what();
    }
  }
}

TEST(QpsReader, GzipFileReadsLikeThePlainOne) {
  const std::string plain = read_text_file(data_path("all_features_fixed.qps"));
  ASSERT_FALSE(plain.empty());
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string gz = (dir / "fmpc_qps_reader_test_all_features.qps.gz").string();
  {
    gzFile f = gzopen(gz.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    ASSERT_EQ(gzwrite(f, plain.data(), static_cast<unsigned>(plain.size())),
              static_cast<int>(plain.size()));
    ASSERT_EQ(gzclose(f), Z_OK);
  }
  EXPECT_NE(raw_bytes(gz), plain);  // really compressed
  expect_all_features(read_qps(gz));
  expect_all_features(read_problem(gz));  // dispatch on .qps.gz

  // A truncated gzip stream is a ParseError about the file, not a crash or a silent cut.
  const std::string bytes = raw_bytes(gz);
  const std::string cut = (dir / "fmpc_qps_reader_test_cut.qps.gz").string();
  {
    std::ofstream out(cut, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  EXPECT_THROW(read_qps(cut), ParseError);
  std::filesystem::remove(gz);
  std::filesystem::remove(cut);
}

TEST(QpsReader, MissingFileAndUnknownExtensionAreParseErrors) {
  try {
    read_qps("/nonexistent/dir/x.qps");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 0);
    EXPECT_EQ(e.file(), "/nonexistent/dir/x.qps");
  }
  EXPECT_THROW(read_problem(data_path("all_features_fixed.txt")), ParseError);
  expect_all_features(read_problem(data_path("all_features_fixed.qps")));
}

}  // namespace
}  // namespace fmpc::miqp
