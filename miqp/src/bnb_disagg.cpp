#include "bnb_disagg.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "bnb_propagate.hpp"

namespace fmpc::miqp::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kPasses = 4;
/// Largest number of blocks sharing one variable that is checked (pairwise exclusivity).
constexpr int kMaxBlocks = 64;

using RowMajor = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

bool fixed(double l, double u) { return u - l <= 1e-7 * std::max(1.0, std::abs(l)); }

}  // namespace

Eigen::VectorXd Disaggregation::restore(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Eigen::VectorXd out;
  restore(x, out);
  return out;
}

void Disaggregation::restore(const Eigen::Ref<const Eigen::VectorXd>& x,
                             Eigen::VectorXd& out) const {
  out = x.head(n_before);
  for (const Definition& d : definitions) {
    double rest = 0.0;
    for (const auto& [j, a] : d.terms) rest += a * out[j];
    out[d.w] = (d.b - rest) / d.a_w;
  }
}

Eigen::VectorXd Disaggregation::extend(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Eigen::VectorXd out;
  extend(x, out);
  return out;
}

void Disaggregation::extend(const Eigen::Ref<const Eigen::VectorXd>& x,
                            Eigen::VectorXd& out) const {
  out.resize(n_before + static_cast<int>(copies.size()));
  out.head(n_before) = x;
  for (std::size_t k = 0; k < copies.size(); ++k)
    out[n_before + static_cast<int>(k)] =
        std::round(x[copies[k].binary]) == 1.0 ? std::max(0.0, x[copies[k].t]) : 0.0;
}

Disaggregation disaggregate_shared_epigraphs(Problem& p, const std::vector<char>& is_int) {
  Disaggregation out;
  DisaggWorkspace ws;
  disaggregate_shared_epigraphs(p, is_int, true, out, ws);
  return out;
}

void disaggregate_shared_epigraphs(Problem& p, const std::vector<char>& is_int, bool want_log,
                                   Disaggregation& out, DisaggWorkspace& ws) {
  const int n = p.num_vars();
  const int m = p.num_rows();
  out.n_before = n;
  out.shared = 0;
  out.perspectives = 0;
  out.copies.clear();
  out.log.clear();
  out.definitions.clear();
  if (n == 0 || m == 0 || p.lb.size() != n || p.ub.size() != n) return;

  // Row kinds and the SOC block of each row.
  std::vector<int>& kind = ws.kind;  // kind 0 zero, 1 nonnegative, 2 second-order
  std::vector<int>& block = ws.block;
  std::vector<std::pair<int, int>>& blocks = ws.blocks;  // (first row, dim) of each SOC block
  kind.assign(m, 0);
  block.assign(m, -1);
  blocks.clear();
  {
    int row = 0;
    for (const Cone& c : p.cones) {
      const int k = c.type == ConeType::zero ? 0 : (c.type == ConeType::nonnegative ? 1 : 2);
      if (k == 2) blocks.emplace_back(row, c.dim);
      for (int i = row; i < row + c.dim; ++i) {
        kind[i] = k;
        if (k == 2) block[i] = static_cast<int>(blocks.size()) - 1;
      }
      row += c.dim;
    }
  }
  if (blocks.size() < 2) return;
  to_row_major(p.A, ws.R);
  const RowMajor& R = ws.R;
  const SparseMatrix& A = p.A;

  // Per variable: its zero rows, nonnegative rows and the second-order blocks it is in (a
  // column lists its rows in order, so its blocks come in increasing order: their count and
  // the first are enough).
  std::vector<std::vector<int>>& zero_rows = ws.zero_rows;
  if (zero_rows.size() < static_cast<std::size_t>(n)) zero_rows.resize(n);
  for (int j = 0; j < n; ++j) zero_rows[j].clear();
  std::vector<int>& nonneg_count = ws.nonneg_count;
  std::vector<int>& block_count = ws.block_count;
  std::vector<int>& first_block = ws.first_block;
  nonneg_count.assign(n, 0);
  block_count.assign(n, 0);
  first_block.assign(n, -1);
  for (int j = 0; j < n; ++j) {
    int last = -1;
    for (SparseMatrix::InnerIterator it(A, j); it; ++it) {
      if (it.value() == 0.0) continue;
      const int i = static_cast<int>(it.row());
      if (kind[i] == 0) {
        zero_rows[j].push_back(i);
      } else if (kind[i] == 1) {
        ++nonneg_count[j];
      } else if (block[i] != last) {
        last = block[i];
        if (block_count[j]++ == 0) first_block[j] = last;
      }
    }
  }
  // w is an auxiliary of block c: continuous, one defining zero row, otherwise only in c.
  auto aux_of = [&](int w) -> int {
    if (is_int[w] || zero_rows[w].size() != 1 || nonneg_count[w] != 0) return -1;
    if (block_count[w] != 1) return -1;
    return first_block[w];
  };
  auto coef = [&](int i, int j) { return R.coeff(i, j); };

  // The propagator is set up when a shared variable first needs its binaries probed.
  Propagator& prop = ws.prop;
  bool prop_ready = false;
  ws.l0.assign(p.lb.data(), p.lb.data() + n);
  ws.u0.assign(p.ub.data(), p.ub.data() + n);
  const std::vector<double>& l0 = ws.l0;
  const std::vector<double>& u0 = ws.u0;

  std::set<int> used_blocks;   // blocks already split (each belongs to one shared variable)
  std::vector<int> zero_rhs;   // rows whose constant moved onto the switching binary
  std::vector<Triplet> moved;  // (row, copy index, value)
  std::vector<std::pair<int, int>> remove;             // (row, t) entries taken out of A
  std::vector<std::pair<int, std::vector<int>>> sums;  // t and its copies
  std::vector<int>& aux_in_row = ws.aux_in_row;        // definition row -> its auxiliary (this t)
  aux_in_row.assign(m, -1);
  auto& groups = ws.groups;  // block -> rows of t (cone rows and definitions); ng in use

  for (int t = 0; t < n; ++t) {
    if (is_int[t] || !(p.q[t] > 0.0) || !(l0[t] >= 0.0) || std::isfinite(u0[t])) continue;
    if (p.P.col(t).nonZeros() != 0 || nonneg_count[t] != 0) continue;
    // Group t's rows by the second-order block they feed.
    std::size_t ng = 0;
    auto rows_of_block = [&](int c) -> std::vector<int>& {
      for (std::size_t g = 0; g < ng; ++g)
        if (groups[g].first == c) return groups[g].second;
      if (ng == groups.size()) groups.emplace_back();
      groups[ng].first = c;
      groups[ng].second.clear();
      return groups[ng++].second;
    };
    bool ok = true;
    for (SparseMatrix::InnerIterator it(A, t); it && ok; ++it) {
      if (it.value() == 0.0) continue;
      const int i = static_cast<int>(it.row());
      if (kind[i] == 2) {
        rows_of_block(block[i]).push_back(i);
        continue;
      }
      // A zero row with exactly one auxiliary of some block.
      int c = -1, w = -1, count = 0;
      for (RowMajor::InnerIterator jt(R, i); jt; ++jt) {
        const int j = static_cast<int>(jt.col());
        if (j == t || jt.value() == 0.0) continue;
        const int cj = aux_of(j);
        if (cj >= 0) {
          ++count;
          c = cj;
          w = j;
        }
      }
      if (kind[i] != 0 || count != 1) {
        ok = false;
        break;
      }
      rows_of_block(c).push_back(i);
      aux_in_row[i] = w;
    }
    if (!ok || ng < 2 || ng > static_cast<std::size_t>(kMaxBlocks)) continue;
    // In increasing block order (each block once).
    std::sort(groups.begin(), groups.begin() + static_cast<std::ptrdiff_t>(ng),
              [](const auto& a, const auto& b) { return a.first < b.first; });

    // Per block: the direction of t in the cone, the switching binary.
    std::vector<int> bin;
    std::vector<std::vector<int>> persp;  // per block: rows whose constant becomes b_i y
    std::vector<std::vector<int>> defs;   // per block: definition rows of its auxiliaries
    for (std::size_t g = 0; g < ng; ++g) {
      const int c = groups[g].first;
      const std::vector<int>& rows = groups[g].second;
      if (used_blocks.count(c)) {
        ok = false;
        break;
      }
      const auto [first, dim] = blocks[c];
      // dw/dt of the auxiliaries defined through t.
      std::map<int, double> dw;
      for (int i : rows)
        if (kind[i] == 0) {
          const int w = aux_in_row[i];
          dw[w] = -coef(i, t) / coef(i, w);
          if ((dw[w] > 0.0 && std::isfinite(u0[w])) || (dw[w] < 0.0 && std::isfinite(l0[w])))
            ok = false;  // the auxiliary's own bound would stop t from growing
        }
      Eigen::VectorXd d(dim);
      for (int r = 0; r < dim; ++r) {
        const int i = first + r;
        double v = -coef(i, t);
        for (const auto& [w, g] : dw) v -= coef(i, w) * g;
        d[r] = v;
      }
      const double dn = d.tail(dim - 1).norm();
      if (!ok || d[0] < dn - 1e-12 * std::max(1.0, dn)) {
        ok = false;
        break;
      }
      // Base variables of the block: those of its cone rows and of the auxiliaries' definition
      // rows, other than t and the auxiliaries themselves.
      std::set<int> aux, base;
      std::vector<int> def_rows;
      for (int r = 0; r < dim; ++r)
        for (RowMajor::InnerIterator jt(R, first + r); jt; ++jt) {
          const int j = static_cast<int>(jt.col());
          if (jt.value() == 0.0) continue;
          if (aux_of(j) == c) {
            aux.insert(j);
            def_rows.push_back(zero_rows[j][0]);
          } else {
            base.insert(j);
          }
        }
      // (An auxiliary appears in several cone rows: its definition row once.)
      std::sort(def_rows.begin(), def_rows.end());
      def_rows.erase(std::unique(def_rows.begin(), def_rows.end()), def_rows.end());
      for (int i : def_rows)
        for (RowMajor::InnerIterator jt(R, i); jt; ++jt)
          if (jt.value() != 0.0 && !aux.count(static_cast<int>(jt.col())))
            base.insert(static_cast<int>(jt.col()));
      base.erase(t);
      // Candidate binaries: in the block, or sharing a linear row with a base variable.
      std::set<int> cand;
      for (int j : base) {
        if (is_int[j] && l0[j] == 0.0 && u0[j] == 1.0) cand.insert(j);
        for (SparseMatrix::InnerIterator it(A, j); it; ++it) {
          if (kind[it.row()] == 2) continue;
          for (RowMajor::InnerIterator jt(R, static_cast<int>(it.row())); jt; ++jt) {
            const int y = static_cast<int>(jt.col());
            if (is_int[y] && l0[y] == 0.0 && u0[y] == 1.0) cand.insert(y);
          }
        }
      }
      int found = -1;
      for (int y : cand) {
        std::vector<double> l = l0, u = u0;
        u[y] = 0.0;
        if (!prop_ready) {
          prop.setup(p, is_int);
          prop_ready = true;
        }
        if (!prop.propagate(l, u, kPasses)) continue;
        bool all_fixed = true;
        for (int j : base)
          if (!fixed(l[j], u[j])) all_fixed = false;
        if (!all_fixed) continue;
        // The block at t = 0 with its base variables at their fixed values.
        Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
        for (int j : base) x[j] = l[j];
        x[t] = 0.0;
        bool in_bounds = true;
        for (int i : def_rows) {
          int w = -1;
          double rest = 0.0;
          for (RowMajor::InnerIterator jt(R, i); jt; ++jt) {
            const int j = static_cast<int>(jt.col());
            if (aux.count(j))
              w = j;
            else
              rest += jt.value() * x[j];
          }
          x[w] = (p.b[i] - rest) / coef(i, w);
          const double tol = 1e-9 * std::max(1.0, std::abs(x[w]));
          if (x[w] < l0[w] - tol || x[w] > u0[w] + tol) in_bounds = false;
        }
        Eigen::VectorXd s(dim);
        for (int r = 0; r < dim; ++r) {
          double v = p.b[first + r];
          for (RowMajor::InnerIterator jt(R, first + r); jt; ++jt) v -= jt.value() * x[jt.col()];
          s[r] = v;
        }
        const double sn = s.tail(dim - 1).norm();
        if (in_bounds && s[0] >= sn - 1e-9 * std::max(1.0, sn)) {
          found = y;
          // Perspective: when y = 0 fixes every base variable at zero, the block at y = 0
          // holds for t·d (d in the cone) with its constants dropped, so the constants may be
          // multiplied by y (the block at y = 1 is unchanged).
          bool zero = true;
          for (int j : base)
            if (std::abs(l[j]) > 1e-12 || std::abs(u[j]) > 1e-7) zero = false;
          for (int w : aux)
            if (l0[w] > 0.0 || u0[w] < 0.0) zero = false;
          std::vector<int> rows_b;
          if (zero) {
            for (int r = 0; r < dim; ++r)
              if (p.b[first + r] != 0.0) rows_b.push_back(first + r);
            for (int i : def_rows)
              if (p.b[i] != 0.0) rows_b.push_back(i);
          }
          persp.push_back(rows_b);
          defs.push_back(def_rows);
          break;
        }
      }
      if (found < 0) {
        ok = false;
        break;
      }
      bin.push_back(found);
    }
    if (!ok) continue;
    // At most one switching binary is one.
    for (std::size_t a = 0; a < bin.size() && ok; ++a) {
      std::vector<double> l = l0, u = u0;
      l[bin[a]] = 1.0;
      if (!prop.propagate(l, u, kPasses)) continue;  // y_a = 1 is impossible: trivially fine
      for (std::size_t b = 0; b < bin.size() && ok; ++b)
        if (b != a && (bin[b] == bin[a] || u[bin[b]] > 0.0)) ok = false;
    }
    if (!ok) continue;

    std::vector<int> idx;
    std::size_t k = 0;
    for (std::size_t g = 0; g < ng; ++g) {
      const int c = groups[g].first;
      const std::vector<int>& rows = groups[g].second;
      used_blocks.insert(c);
      const int y = bin[k];
      if (!persp[k].empty()) ++out.perspectives;
      for (int i : defs[k]) {  // postsolve recomputes the auxiliaries from the original rows
        Disaggregation::Definition def;
        def.b = p.b[i];
        for (RowMajor::InnerIterator jt(R, i); jt; ++jt) {
          if (jt.value() == 0.0) continue;
          const int j = static_cast<int>(jt.col());
          if (aux_of(j) == c && def.w < 0) {
            def.w = j;
            def.a_w = jt.value();
          } else {
            def.terms.emplace_back(j, jt.value());
          }
        }
        out.definitions.push_back(def);
      }
      for (int i : persp[k]) {
        moved.emplace_back(i, y, -p.b[i]);
        zero_rhs.push_back(i);
      }
      const int s_var = n + static_cast<int>(out.copies.size());
      out.copies.push_back({t, bin[k++]});
      idx.push_back(s_var);
      for (int i : rows) {
        moved.emplace_back(i, s_var, coef(i, t));
        remove.emplace_back(i, t);
      }
    }
    sums.emplace_back(t, idx);
    ++out.shared;
    if (want_log) {
      std::ostringstream os;
      os << "x" << t << " shared by " << idx.size() << " switched cones: split into copies";
      out.log.push_back(os.str());
    }
  }
  if (out.copies.empty()) return;

  // Rebuild A: t's entries in the blocks move to the copies; one row t - Σ s_k ≥ 0 per t.
  const int nc = static_cast<int>(out.copies.size());
  const int ns = static_cast<int>(sums.size());
  std::set<std::pair<int, int>> removed(remove.begin(), remove.end());
  std::vector<Triplet> trip;
  for (int j = 0; j < n; ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it)
      if (!removed.count({static_cast<int>(it.row()), j}))
        trip.emplace_back(static_cast<int>(it.row()), j, it.value());
  trip.insert(trip.end(), moved.begin(), moved.end());
  for (int r = 0; r < ns; ++r) {
    trip.emplace_back(m + r, sums[r].first, -1.0);
    for (int s_var : sums[r].second) trip.emplace_back(m + r, s_var, 1.0);
  }
  SparseMatrix A2(m + ns, n + nc);
  A2.setFromTriplets(trip.begin(), trip.end());
  A2.makeCompressed();
  p.A = A2;
  for (int i : zero_rhs) p.b[i] = 0.0;
  p.b.conservativeResize(m + ns);
  p.b.tail(ns).setZero();
  p.cones.push_back({ConeType::nonnegative, ns});
  p.q.conservativeResize(n + nc);
  p.q.tail(nc).setZero();
  p.P.conservativeResize(n + nc, n + nc);
  p.lb.conservativeResize(n + nc);
  p.lb.tail(nc).setZero();
  p.ub.conservativeResize(n + nc);
  p.ub.tail(nc).setConstant(kInf);
  if (!p.var_names.empty())
    for (int k = 0; k < nc; ++k)
      p.var_names.push_back(p.var_names[out.copies[k].t] + "_copy" + std::to_string(k));
  if (!p.row_names.empty())
    for (int r = 0; r < ns; ++r) p.row_names.push_back("disagg_" + std::to_string(sums[r].first));
}

}  // namespace fmpc::miqp::detail
