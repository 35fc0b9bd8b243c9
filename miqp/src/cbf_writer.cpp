/// @file cbf_writer.cpp
/// CBF writer (format: H. A. Friberg, "CBLIB 2014: a benchmark library for conic mixed-integer
/// and continuous optimization", Math. Prog. Comp. 8, 2016). It writes the conventions that
/// cbf_reader.cpp reads: a constraint g = A_c x + b_c ∈ K with A_c = -A and b_c = b, so that
/// g = b - Ax = s, for the cones L= (zero), L+ (nonnegative) and Q (second order, t first).

#include "fmpc/miqp/cbf_writer.hpp"

#include <zlib.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

enum class VarCone { free, nonneg, nonpos, zero };

const char* name(VarCone c) {
  switch (c) {
    case VarCone::free:
      return "F";
    case VarCone::nonneg:
      return "L+";
    case VarCone::nonpos:
      return "L-";
    case VarCone::zero:
      return "L=";
  }
  return "F";
}

bool ends_with_gz(const std::string& path) {
  if (path.size() < 3) return false;
  std::string tail = path.substr(path.size() - 3);
  std::transform(tail.begin(), tail.end(), tail.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return tail == ".gz";
}

}  // namespace

std::string format_cbf(const Problem& p) {
  p.validate();
  for (int col = 0; col < p.P.outerSize(); ++col)
    for (SparseMatrix::InnerIterator it(p.P, col); it; ++it)
      if (it.value() != 0.0)
        throw std::invalid_argument(
            "Problem::P: expected no nonzero entry (CBF objectives are linear; use "
            "epigraph_form), got a nonzero at (" +
            std::to_string(it.row()) + ", " + std::to_string(col) + ")");
  const int n = p.num_vars();
  const bool bounded = p.lb.size() == n;
  const Eigen::VectorXd lb = bounded ? p.lb : Eigen::VectorXd::Constant(n, -kInf);
  const Eigen::VectorXd ub = bounded ? p.ub : Eigen::VectorXd::Constant(n, kInf);

  // Variable cones from the bounds that are 0 or infinite; the rest become rows.
  std::vector<VarCone> vc(n, VarCone::free);
  std::vector<std::pair<int, double>> lower_rows, upper_rows;  // x_j ≥ l, x_j ≤ u
  for (int j = 0; j < n; ++j) {
    const bool l0 = lb[j] == 0.0, u0 = ub[j] == 0.0;
    if (l0 && u0)
      vc[j] = VarCone::zero;
    else if (l0)
      vc[j] = VarCone::nonneg;
    else if (u0)
      vc[j] = VarCone::nonpos;
    if (!l0 && std::isfinite(lb[j])) lower_rows.emplace_back(j, lb[j]);
    if (!u0 && std::isfinite(ub[j])) upper_rows.emplace_back(j, ub[j]);
  }

  std::ostringstream os;
  os << "# written by fmpc::miqp::write_cbf\nVER\n3\n\nOBJSENSE\nMIN\n\n";
  // VAR: runs of equal cones.
  std::vector<std::pair<VarCone, int>> vruns;
  for (int j = 0; j < n; ++j) {
    if (!vruns.empty() && vruns.back().first == vc[j])
      ++vruns.back().second;
    else
      vruns.emplace_back(vc[j], 1);
  }
  os << "VAR\n" << n << " " << vruns.size() << "\n";
  for (const auto& [c, d] : vruns) os << name(c) << " " << d << "\n";
  os << "\n";

  if (!p.integer_vars.empty()) {
    std::vector<int> ints = p.integer_vars;
    std::sort(ints.begin(), ints.end());
    ints.erase(std::unique(ints.begin(), ints.end()), ints.end());
    os << "INT\n" << ints.size() << "\n";
    for (int j : ints) os << j << "\n";
    os << "\n";
  }

  // CON: the problem's cones (adjacent linear blocks of one type merged, as the reader does),
  // then the bound rows as one L+ block.
  const int m = p.num_rows();
  const int extra = static_cast<int>(lower_rows.size() + upper_rows.size());
  std::vector<std::pair<std::string, int>> cruns;
  for (const Cone& c : p.cones) {
    if (c.dim == 0) continue;
    const char* nm = c.type == ConeType::zero ? "L=" : c.type == ConeType::nonnegative ? "L+" : "Q";
    if (c.type != ConeType::second_order && !cruns.empty() && cruns.back().first == nm)
      cruns.back().second += c.dim;
    else
      cruns.emplace_back(nm, c.dim);
  }
  if (extra > 0) {
    if (!cruns.empty() && cruns.back().first == "L+")
      cruns.back().second += extra;
    else
      cruns.emplace_back("L+", extra);
  }
  if (m + extra > 0) {
    os << "CON\n" << m + extra << " " << cruns.size() << "\n";
    for (const auto& [nm, d] : cruns) os << nm << " " << d << "\n";
    os << "\n";
  }

  std::vector<std::pair<int, double>> obj;
  for (int j = 0; j < n; ++j)
    if (p.q[j] != 0.0) obj.emplace_back(j, p.q[j]);
  if (!obj.empty()) {
    os << "OBJACOORD\n" << obj.size() << "\n";
    for (const auto& [j, v] : obj) os << j << " " << num(v) << "\n";
    os << "\n";
  }
  if (p.r != 0.0) os << "OBJBCOORD\n" << num(p.r) << "\n\n";

  // ACOORD: g = -A x + b (row-major order for readability).
  Eigen::SparseMatrix<double, Eigen::RowMajor, int> R = p.A;
  std::ostringstream a;
  long nnz = 0;
  for (int i = 0; i < m; ++i)
    for (decltype(R)::InnerIterator it(R, i); it; ++it)
      if (it.value() != 0.0) {
        a << i << " " << it.col() << " " << num(-it.value()) << "\n";
        ++nnz;
      }
  int row = m;
  std::ostringstream bb;
  long nb = 0;
  for (int i = 0; i < m; ++i)
    if (p.b[i] != 0.0) {
      bb << i << " " << num(p.b[i]) << "\n";
      ++nb;
    }
  for (const auto& [j, l] : lower_rows) {  // g = x_j - l ≥ 0
    a << row << " " << j << " 1\n";
    ++nnz;
    bb << row << " " << num(-l) << "\n";
    ++nb;
    ++row;
  }
  for (const auto& [j, u] : upper_rows) {  // g = u - x_j ≥ 0
    a << row << " " << j << " -1\n";
    ++nnz;
    bb << row << " " << num(u) << "\n";
    ++nb;
    ++row;
  }
  if (nnz > 0) os << "ACOORD\n" << nnz << "\n" << a.str() << "\n";
  if (nb > 0) os << "BCOORD\n" << nb << "\n" << bb.str() << "\n";
  return os.str();
}

void write_cbf(const Problem& problem, const std::string& path) {
  const std::string text = format_cbf(problem);
  if (ends_with_gz(path)) {
    struct Closer {
      void operator()(gzFile_s* f) const { gzclose(f); }
    };
    std::unique_ptr<gzFile_s, Closer> f(gzopen(path.c_str(), "wb"));
    if (!f) throw std::runtime_error(path + ": cannot open for writing");
    const int wrote = gzwrite(f.get(), text.data(), static_cast<unsigned>(text.size()));
    if (wrote != static_cast<int>(text.size())) throw std::runtime_error(path + ": write failed");
    return;
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << text;
  if (!out) throw std::runtime_error(path + ": write failed");
}

Problem epigraph_form(const Problem& p) {
  p.validate();
  const int n = p.num_vars();
  bool zero = true;
  for (int col = 0; col < p.P.outerSize() && zero; ++col)
    for (SparseMatrix::InnerIterator it(p.P, col); it; ++it)
      if (it.value() != 0.0) zero = false;
  if (zero) return p;
  // Only the columns touched by P enter the factor.
  std::vector<int> cols;
  for (int col = 0; col < p.P.outerSize(); ++col)
    for (SparseMatrix::InnerIterator it(p.P, col); it; ++it)
      if (it.value() != 0.0) {
        cols.push_back(col);
        break;
      }
  const int k = static_cast<int>(cols.size());
  Eigen::MatrixXd Pk(k, k);
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b) Pk(a, b) = p.P.coeff(cols[a], cols[b]);
  // F rows: √λ_i v_iᵀ (a diagonal P gives F = √P exactly, skipping the eigensolver).
  std::vector<Eigen::VectorXd> frows;
  const bool diagonal =
      (Pk - Eigen::MatrixXd(Pk.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0;
  if (diagonal) {
    for (int a = 0; a < k; ++a) {
      Eigen::VectorXd r = Eigen::VectorXd::Zero(k);
      r[a] = std::sqrt(Pk(a, a));
      frows.push_back(r);
    }
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Pk);
    const double lmax = std::max(es.eigenvalues().maxCoeff(), 0.0);
    for (int i = 0; i < k; ++i) {
      const double l = es.eigenvalues()[i];
      if (l > 1e-14 * lmax) frows.push_back(std::sqrt(l) * es.eigenvectors().col(i));
    }
  }
  const int d = static_cast<int>(frows.size());
  Problem e = p;
  e.P.resize(n + 1, n + 1);
  e.P.setZero();
  e.q.conservativeResize(n + 1);
  e.q[n] = 1.0;
  if (e.lb.size() == n) {
    e.lb.conservativeResize(n + 1);
    e.ub.conservativeResize(n + 1);
    e.lb[n] = -kInf;
    e.ub[n] = kInf;
  }
  if (!e.var_names.empty()) e.var_names.push_back("epigraph_tau");
  // Rows of the cone (t, u) = b - A x: t = τ + ½, u = (F x, τ - ½).
  const int m = p.num_rows();
  std::vector<Triplet> t;
  for (int col = 0; col < p.A.outerSize(); ++col)
    for (SparseMatrix::InnerIterator it(p.A, col); it; ++it)
      t.emplace_back(static_cast<int>(it.row()), col, it.value());
  t.emplace_back(m, n, -1.0);  // t = ½ + τ
  for (int i = 0; i < d; ++i)
    for (int a = 0; a < k; ++a)
      if (frows[i][a] != 0.0) t.emplace_back(m + 1 + i, cols[a], -frows[i][a]);
  t.emplace_back(m + 1 + d, n, -1.0);  // τ - ½
  e.A.resize(m + d + 2, n + 1);
  e.A.setFromTriplets(t.begin(), t.end());
  e.b.conservativeResize(m + d + 2);
  e.b.tail(d + 2).setZero();
  e.b[m] = 0.5;
  e.b[m + 1 + d] = -0.5;
  e.cones.push_back({ConeType::second_order, d + 2});
  if (!e.row_names.empty())
    for (int i = 0; i < d + 2; ++i) e.row_names.push_back("epigraph_" + std::to_string(i));
  return e;
}

}  // namespace fmpc::miqp
