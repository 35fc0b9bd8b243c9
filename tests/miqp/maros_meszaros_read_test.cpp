// Reads all 132 Maros-Meszaros QPS files of ../shared/data/maros_meszaros and checks the sizes
// against the table of the set's own 00README.QP (M rows, N variables, NZ nonzeros of A, QNZ
// off-diagonal nonzeros of the lower triangle of Q), and HS21's objective constant.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "fmpc/miqp/qps_reader.hpp"

namespace fmpc::miqp {
namespace {

std::string mm_dir() {
  const char* env = std::getenv("FMPC_SHARED_DIR");
  const std::string shared =
      env != nullptr && *env != '\0' ? std::string(env) : std::string(FMPC_SHARED_DIR);
  return shared + "/data/maros_meszaros";
}

struct Sizes {
  long m = 0, n = 0, nz = 0, qn = 0, qnz = 0;
};

/// The README table: "NAME M N NZ QN QNZ OPT", names in lower case without '_'.
std::map<std::string, Sizes> readme_table(const std::string& path) {
  std::map<std::string, Sizes> table;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string name, opt;
    Sizes s;
    if (ss >> name >> s.m >> s.n >> s.nz >> s.qn >> s.qnz >> opt) table[name] = s;
  }
  return table;
}

std::string readme_key(std::string stem) {
  std::string key;
  for (char c : stem) {
    if (c != '_') key += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return key;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

TEST(MarosMeszarosRead, EveryProblemMatchesTheReadmeSizes) {
  const std::string dir = mm_dir();
  if (!std::filesystem::is_directory(dir)) {
    GTEST_SKIP() << "Maros-Meszaros data not found at " << dir << " (set FMPC_SHARED_DIR)";
  }
  const auto table = readme_table(dir + "/00README.QP");
  ASSERT_GE(table.size(), 132u);
  int read = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".QPS") continue;
    const std::string stem = entry.path().stem().string();
    SCOPED_TRACE(stem);
    const Problem p = read_qps(entry.path().string());
    const auto it = table.find(readme_key(stem));
    ASSERT_NE(it, table.end());
    Sizes want = it->second;
    EXPECT_EQ(p.num_vars(), want.n);
    // Ranged rows appear twice (":upper" and ":lower"); counting them once gives the file's M
    // and NZ.
    long rows = 0, nz = 0;
    std::vector<char> lower_side(static_cast<std::size_t>(p.num_rows()), 0);
    for (int i = 0; i < p.num_rows(); ++i) {
      lower_side[static_cast<std::size_t>(i)] =
          ends_with(p.row_names[static_cast<std::size_t>(i)], ":lower");
      rows += lower_side[static_cast<std::size_t>(i)] ? 0 : 1;
    }
    for (int j = 0; j < p.A.outerSize(); ++j) {
      for (SparseMatrix::InnerIterator a(p.A, j); a; ++a) {
        nz += lower_side[static_cast<std::size_t>(a.row())] ? 0 : 1;
      }
    }
    EXPECT_EQ(rows, want.m);
    // The README's NZ / QNZ disagree with the files for four problems; for those the counts
    // of nonzero entries come from the files themselves (counted with awk over the COLUMNS and
    // QUADOBJ sections, objective row and exact zeros left out): HUESTIS and HUES-MOD hold
    // 20000 nonzero A entries (README 19899), KSIP 19898 (README 18411), and LASER lists 771
    // exact zeros among its 3000 off-diagonal QUADOBJ entries (the reader drops exact zeros).
    const std::string key = readme_key(stem);
    if (key == "huestis" || key == "hues-mod") want.nz = 20000;
    if (key == "ksip") want.nz = 19898;
    if (key == "laser") want.qnz = 2229;
    EXPECT_EQ(nz, want.nz);
    long offdiag = 0;
    for (int j = 0; j < p.P.outerSize(); ++j) {
      for (SparseMatrix::InnerIterator e(p.P, j); e; ++e) offdiag += e.row() > e.col() ? 1 : 0;
    }
    EXPECT_EQ(offdiag, want.qnz);
    EXPECT_EQ(p.P.nonZeros(), SparseMatrix(p.P.transpose()).nonZeros());
    EXPECT_TRUE(p.q.allFinite());
    EXPECT_TRUE(std::isfinite(p.r));
    ++read;
  }
  EXPECT_EQ(read, 132);
}

TEST(MarosMeszarosRead, Hs21ObjectiveAtItsOptimumIsThePublishedValue) {
  const std::string path = mm_dir() + "/HS21.QPS";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found (set FMPC_SHARED_DIR)";
  const Problem p = read_qps(path);
  const Eigen::Vector2d x(2.0, 0.0);  // HS21's optimum
  const double f = 0.5 * x.dot(Eigen::MatrixXd(p.P) * x) + p.q.dot(x) + p.r;
  EXPECT_NEAR(f, -99.96, 1e-10);  // 0.01 x1² + x2² - 100, the published optimum
  // x = (2, 0) is feasible: 10 x1 - x2 >= 10 and the bounds.
  const Eigen::VectorXd s = p.b - p.A * x;
  EXPECT_GE(s.minCoeff(), -1e-12);
  EXPECT_TRUE((p.lb.array() <= x.array()).all() && (x.array() <= p.ub.array()).all());
}

}  // namespace
}  // namespace fmpc::miqp
