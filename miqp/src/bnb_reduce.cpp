#include "bnb_reduce.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

namespace fmpc::miqp::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

Eigen::VectorXd Reduction::postsolve(const Eigen::Ref<const Eigen::VectorXd>& x_reduced) const {
  Eigen::VectorXd x, w;
  postsolve(x_reduced, x, w);
  return x;
}

void Reduction::postsolve(const Eigen::Ref<const Eigen::VectorXd>& x_reduced, Eigen::VectorXd& x,
                          Eigen::VectorXd& w) const {
  x.setZero(n_original);
  for (std::size_t i = 0; i < kept.size(); ++i) x[kept[i]] = x_reduced[static_cast<int>(i)];
  for (const auto& [removed, same] : aliases) x[removed] = x[same];
  for (const Epigraph& e : epigraphs) {
    w.noalias() = e.b_w - e.A_w * x;
    x[e.tau] = (w.squaredNorm() / e.d - e.b0 - e.bk) / (2.0 * e.alpha);
  }
}

Eigen::VectorXd Reduction::restrict(const Eigen::Ref<const Eigen::VectorXd>& x_original) const {
  Eigen::VectorXd x;
  restrict(x_original, x);
  return x;
}

void Reduction::restrict(const Eigen::Ref<const Eigen::VectorXd>& x_original,
                         Eigen::VectorXd& x) const {
  x.resize(reduced.num_vars());
  for (std::size_t i = 0; i < kept.size(); ++i) x[static_cast<int>(i)] = x_original[kept[i]];
  for (const Hull& h : hulls)
    for (std::size_t l = 0; l < h.z.size(); ++l)
      x[h.first + static_cast<int>(l)] = x_original[h.z[l]] * x_original[h.theta];
}

bool Reduction::round_disjunctions(Eigen::VectorXd& x) const {
  for (const Hull& h : hulls) {
    const double th = x[h.theta_r];
    const int L = static_cast<int>(h.z_r.size());
    int pick = L - 1;
    for (int l = 0; l < L; ++l)
      if (th <= h.hi[l]) {
        pick = l;
        break;
      }
    const double th_pick =
        std::clamp(th, h.lo[static_cast<std::size_t>(pick)], h.hi[static_cast<std::size_t>(pick)]);
    for (int l = 0; l < L; ++l) {
      x[h.z_r[l]] = l == pick ? 1.0 : 0.0;
      x[h.first + l] = l == pick ? th_pick : 0.0;
    }
    x[h.theta_r] = th_pick;
    for (const auto& [v, gh] : h.pieces_r) {
      const auto& piece = gh[static_cast<std::size_t>(pick)];
      x[v] = piece.first * th_pick + piece.second;
    }
  }
  return !hulls.empty();
}

void to_row_major(const SparseMatrix& A, RowMajorMatrix& R) {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  R.resize(m, n);
  const int nnz = static_cast<int>(A.nonZeros());
  R.resizeNonZeros(nnz);
  int* start = R.outerIndexPtr();  // zeroed by resize
  for (int j = 0; j < n; ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it) ++start[it.row() + 1];
  for (int i = 0; i < m; ++i) start[i + 1] += start[i];
  // Fill by increasing column, so each row is sorted; the start of row i serves as its cursor
  // (ending at the start of row i + 1) and is shifted back at the end.
  int* inner = R.innerIndexPtr();
  double* value = R.valuePtr();
  for (int j = 0; j < n; ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it) {
      const int k = start[it.row()]++;
      inner[k] = j;
      value[k] = it.value();
    }
  for (int i = m; i > 0; --i) start[i] = start[i - 1];
  start[0] = 0;
}

void triplets_to_csc(const std::vector<Triplet>& t, int rows, int cols, SparseMatrix& out,
                     SparseScratch& ws) {
  const int nt = static_cast<int>(t.size());
  // Two stable counting sorts (by row, then by column) put each column's entries in
  // increasing row order with duplicates in the order given, as setFromTriplets sums them.
  ws.start.assign(static_cast<std::size_t>(std::max(rows, cols)) + 1, 0);
  for (const Triplet& e : t) ++ws.start[static_cast<std::size_t>(e.row()) + 1];
  for (int i = 0; i < rows; ++i) ws.start[i + 1] += ws.start[i];
  ws.pos.resize(static_cast<std::size_t>(nt));
  for (int k = 0; k < nt; ++k) ws.pos[ws.start[t[k].row()]++] = k;
  ws.start.assign(static_cast<std::size_t>(std::max(rows, cols)) + 1, 0);
  for (const Triplet& e : t) ++ws.start[static_cast<std::size_t>(e.col()) + 1];
  for (int j = 0; j < cols; ++j) ws.start[j + 1] += ws.start[j];
  ws.order.resize(static_cast<std::size_t>(nt));
  for (int k : ws.pos) ws.order[ws.start[t[k].col()]++] = k;
  // ws.start[j] is now the end of column j.
  out.resize(rows, cols);
  out.resizeNonZeros(nt);
  int* outer = out.outerIndexPtr();
  int* inner = out.innerIndexPtr();
  double* value = out.valuePtr();
  int nnz = 0, k = 0;
  for (int j = 0; j < cols; ++j) {
    outer[j] = nnz;
    const int end = ws.start[j];
    const int first = nnz;
    for (; k < end; ++k) {
      const Triplet& e = t[ws.order[k]];
      if (nnz > first && inner[nnz - 1] == e.row()) {
        value[nnz - 1] = value[nnz - 1] + e.value();
      } else {
        inner[nnz] = e.row();
        value[nnz] = e.value();
        ++nnz;
      }
    }
  }
  outer[cols] = nnz;
  out.resizeNonZeros(nnz);
}

Reduction reduce_problem(const Problem& problem, bool hull) {
  Reduction red;
  ReduceWorkspace ws;
  reduce_problem(problem, hull, true, red, ws);
  return red;
}

void reduce_problem(const Problem& p, bool hull, bool want_log, Reduction& red,
                    ReduceWorkspace& ws) {
  using Member = ReduceWorkspace::Member;
  using Family = ReduceWorkspace::Family;
  using HullPlan = ReduceWorkspace::HullPlan;
  const int n = p.num_vars();
  const int m = p.num_rows();
  red.n_original = n;
  red.kept.clear();
  red.infeasible = false;
  red.epigraphs_removed = 0;
  red.singleton_rows_removed = 0;
  red.families_merged = 0;
  red.disjunctions_hulled = 0;
  red.aliases.clear();
  red.log.clear();
  std::size_t n_epigraphs = 0, n_hulls = 0;  // slots of red.epigraphs and red.hulls in use

  Eigen::VectorXd& lb = ws.lb;
  Eigen::VectorXd& ub = ws.ub;
  if (p.lb.size() == n)
    lb = p.lb;
  else
    lb.setConstant(n, -kInf);
  if (p.ub.size() == n)
    ub = p.ub;
  else
    ub.setConstant(n, kInf);
  std::vector<char>& is_int = ws.is_int;
  std::vector<char>& in_sos = ws.in_sos;
  is_int.assign(n, 0);
  in_sos.assign(n, 0);
  for (int j : p.integer_vars) is_int[j] = 1;
  for (const auto& g : p.sos1_groups)
    for (int j : g) in_sos[j] = 1;

  const RowMajorMatrix& R = ws.R;
  to_row_major(p.A, ws.R);
  std::vector<int>& col_count = ws.col_count;
  col_count.assign(n, 0);
  for (int j = 0; j < n; ++j) col_count[j] = static_cast<int>(p.A.col(j).nonZeros());
  std::vector<char>& p_empty = ws.p_empty;
  p_empty.assign(n, 1);
  for (int j = 0; j < p.P.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(p.P, j); it; ++it)
      if (it.value() != 0.0) p_empty[j] = p_empty[it.row()] = 0;
  auto row_nnz = [&](int i) { return static_cast<int>(R.row(i).nonZeros()); };

  std::vector<char>& drop_row = ws.drop_row;
  std::vector<char>& drop_var = ws.drop_var;
  drop_row.assign(m, 0);
  drop_var.assign(n, 0);
  const SparseMatrix* P = &p.P;  // ws.P once epigraph terms are added
  Eigen::VectorXd& q = ws.q;
  q = p.q;
  double r = p.r;
  auto log = [&red, want_log](const std::string& s) {
    if (want_log && red.log.size() < 200) red.log.push_back(s);
  };

  // ---- epigraph cones
  int row0 = 0;
  std::vector<Triplet>& p_add = ws.p_add;
  p_add.clear();
  for (const Cone& c : p.cones) {
    const int start = row0;
    row0 += c.dim;
    if (c.type != ConeType::second_order || c.dim < 3) continue;
    // τ: a column with its two nonzeros at the block's first row and one other row of it, both
    // rows holding nothing else.
    if (row_nnz(start) != 1) continue;
    RowMajorMatrix::InnerIterator it0(R, start);
    const int tau = static_cast<int>(it0.col());
    const double a0 = it0.value();
    if (col_count[tau] != 2 || is_int[tau] || in_sos[tau] || !p_empty[tau] || !(q[tau] > 0.0) ||
        std::isfinite(lb[tau]) || std::isfinite(ub[tau]) || !(a0 < 0.0))
      continue;
    int other = -1;
    for (int i = start + 1; i < start + c.dim; ++i) {
      if (row_nnz(i) != 1) continue;
      RowMajorMatrix::InnerIterator it(R, i);
      if (it.col() == tau) {
        other = i;
        if (it.value() != a0) other = -2;
        break;
      }
    }
    if (other < 0) continue;
    const double alpha = -a0;
    const double b0 = p.b[start], bk = p.b[other];
    const double d = b0 - bk;
    if (!(d > 0.0)) continue;
    if (n_epigraphs == red.epigraphs.size()) red.epigraphs.emplace_back();
    Reduction::Epigraph& e = red.epigraphs[n_epigraphs++];
    e.tau = tau;
    e.alpha = alpha;
    e.d = d;
    e.b0 = b0;
    e.bk = bk;
    std::vector<Triplet>& tw = ws.tw;
    std::vector<double>& bw = ws.bw;
    tw.clear();
    bw.clear();
    for (int i = start + 1; i < start + c.dim; ++i) {
      if (i == other) continue;
      const int wr = static_cast<int>(bw.size());
      bw.push_back(p.b[i]);
      for (RowMajorMatrix::InnerIterator it(R, i); it; ++it)
        tw.emplace_back(wr, it.col(), it.value());
    }
    e.A_w.resize(static_cast<int>(bw.size()), n);
    e.A_w.setFromTriplets(tw.begin(), tw.end());
    e.b_w = Eigen::Map<const Eigen::VectorXd>(bw.data(), static_cast<int>(bw.size()));
    // q_τ τ* = c‖w‖² − q_τ (b0 + bk)/(2α), c = q_τ/(2αd), ‖w‖² = xᵀA_wᵀA_w x − 2 b_wᵀA_w x +
    // b_wᵀb_w.
    const double cw = q[tau] / (2.0 * alpha * d);
    const SparseMatrix AtA = SparseMatrix(e.A_w.transpose()) * e.A_w;
    for (int j = 0; j < AtA.outerSize(); ++j)
      for (SparseMatrix::InnerIterator it(AtA, j); it; ++it)
        p_add.emplace_back(static_cast<int>(it.row()), j, 2.0 * cw * it.value());
    q -= 2.0 * cw * (e.A_w.transpose() * e.b_w);
    r += cw * e.b_w.squaredNorm() - q[tau] * (b0 + bk) / (2.0 * alpha);
    q[tau] = 0.0;
    for (int i = start; i < start + c.dim; ++i) drop_row[i] = 1;
    drop_var[tau] = 1;
    ++red.epigraphs_removed;
    if (want_log) {
      std::ostringstream os;
      os << "rows " << start << ".." << start + c.dim - 1 << ": epigraph cone of x" << tau
         << " replaced by a quadratic objective";
      log(os.str());
    }
  }
  red.epigraphs.resize(n_epigraphs);
  if (!p_add.empty()) {
    SparseMatrix add(n, n);
    add.setFromTriplets(p_add.begin(), p_add.end());
    ws.P = p.P + add;
    P = &ws.P;
  }

  // ---- singleton and empty nonnegative rows
  row0 = 0;
  for (const Cone& c : p.cones) {
    const int start = row0;
    row0 += c.dim;
    if (c.type == ConeType::second_order) continue;
    for (int i = start; i < start + c.dim; ++i) {
      if (drop_row[i]) continue;
      const int nz = row_nnz(i);
      const double bi = p.b[i];
      const double tol = 1e-9 * (1.0 + std::abs(bi));
      if (nz == 0) {
        if (c.type == ConeType::nonnegative ? bi < -tol : std::abs(bi) > tol) {
          red.infeasible = true;
          if (want_log)
            log("row " + std::to_string(i) + ": empty row with an infeasible right-hand side");
        }
        drop_row[i] = 1;
        ++red.singleton_rows_removed;
        continue;
      }
      if (nz != 1 || c.type != ConeType::nonnegative) continue;
      RowMajorMatrix::InnerIterator it(R, i);
      const int j = static_cast<int>(it.col());
      const double a = it.value();
      if (std::abs(a) < 1e-12 || drop_var[j]) continue;
      double limit = bi / a;
      if (a > 0) {
        if (is_int[j]) limit = std::floor(limit + 1e-9);
        ub[j] = std::min(ub[j], limit);
      } else {
        if (is_int[j]) limit = std::ceil(limit - 1e-9);
        lb[j] = std::max(lb[j], limit);
      }
      if (lb[j] > ub[j] + 1e-9 * (1.0 + std::abs(ub[j]))) red.infeasible = true;
      drop_row[i] = 1;
      ++red.singleton_rows_removed;
    }
  }
  if (want_log && red.singleton_rows_removed > 0)
    log(std::to_string(red.singleton_rows_removed) + " singleton or empty rows became bounds");

  // ---- linked SOS1 families
  std::vector<int>& alias =
      ws.alias;  // removed binary -> the binary whose column takes its entries
  alias.assign(n, -1);
  std::vector<HullPlan>& hull_plans = ws.hull_plans;
  std::size_t nh = 0;  // plans in use
  {
    auto binary = [&](int j) { return is_int[j] && lb[j] == 0.0 && ub[j] == 1.0; };
    // Rows per variable (the linear rows that are still in the problem).
    std::vector<std::vector<int>>& rows_of = ws.rows_of;
    if (rows_of.size() < static_cast<std::size_t>(n)) rows_of.resize(n);
    for (int j = 0; j < n; ++j) rows_of[j].clear();
    std::vector<int>& kind = ws.kind;  // 0 zero, 1 nonnegative, 2 second order
    kind.assign(m, 2);
    row0 = 0;
    for (const Cone& c : p.cones) {
      for (int i = row0; i < row0 + c.dim; ++i)
        kind[i] = c.type == ConeType::zero ? 0 : (c.type == ConeType::nonnegative ? 1 : 2);
      row0 += c.dim;
    }
    for (int i = 0; i < m; ++i) {
      if (drop_row[i]) continue;
      for (RowMajorMatrix::InnerIterator it(R, i); it; ++it)
        if (it.value() != 0.0) rows_of[it.col()].push_back(i);
    }
    std::vector<Family>& fams = ws.fams;
    std::size_t nf = 0;  // families recognized (slot nf is the candidate being read)
    for (int i = 0; i < m; ++i) {
      if (drop_row[i] || kind[i] != 0 || row_nnz(i) < 2) continue;
      if (nf == fams.size()) fams.emplace_back();
      Family& f = fams[nf];
      f.sum_row = i;
      f.theta = -1;
      f.nm = 0;
      bool ok = true;
      double coef = 0.0;
      for (RowMajorMatrix::InnerIterator it(R, i); it; ++it) {
        if (coef == 0.0) coef = it.value();
        if (it.value() != coef || !binary(static_cast<int>(it.col())) || in_sos[it.col()] ||
            !p_empty[it.col()] || q[it.col()] != 0.0)
          ok = false;
        if (f.nm == f.members.size()) f.members.emplace_back();
        Member& mb = f.members[f.nm++];
        mb.var = static_cast<int>(it.col());
        mb.lo = -kInf;
        mb.hi = kInf;
        mb.pieces.clear();
      }
      if (!ok || p.b[i] != coef) continue;
      // Each member: rows on (z, θ) give its interval, row pairs on (z, θ, v) its piece of v.
      for (std::size_t k = 0; k < f.nm; ++k) {
        Member& mb = f.members[k];
        auto& half = ws.half;  // v -> (a_v, a_θ, β at z = 1)
        half.clear();
        for (int r : rows_of[mb.var]) {
          if (r == i) continue;
          if (kind[r] != 1) {
            ok = false;
            break;
          }
          double az = 0.0, at = 0.0, av = 0.0;
          int v = -1;
          for (RowMajorMatrix::InnerIterator it(R, r); it; ++it) {
            const int j = static_cast<int>(it.col());
            if (j == mb.var) {
              az = it.value();
            } else if (f.theta < 0 && !is_int[j] && row_nnz(r) == 2) {
              f.theta = j;
              at = it.value();
            } else if (j == f.theta) {
              at = it.value();
            } else if (v < 0 && !is_int[j]) {
              v = j;
              av = it.value();
            } else {
              ok = false;
            }
          }
          if (!ok) break;
          const double beta = p.b[r] - az;  // the row at z = 1: a_v v + a_θ θ ≤ β
          if (v < 0) {
            if (at > 0)
              mb.hi = std::min(mb.hi, beta / at);
            else if (at < 0)
              mb.lo = std::max(mb.lo, beta / at);
            else
              ok = false;
          } else {
            half.push_back({v, {av, at, beta}});
          }
        }
        if (!ok || !(mb.lo < mb.hi) || !std::isfinite(mb.lo) || !std::isfinite(mb.hi)) {
          ok = false;
          break;
        }
        // Pairs (a_v, a_θ, β) and (−a_v, −a_θ, −β): v = gθ + h with g = −a_θ/a_v, h = β/a_v.
        std::vector<char>& used = ws.used;
        used.assign(half.size(), 0);
        for (std::size_t a = 0; a < half.size() && ok; ++a) {
          if (used[a]) continue;
          bool paired = false;
          for (std::size_t b = a + 1; b < half.size(); ++b) {
            if (used[b] || half[b].first != half[a].first) continue;
            const auto& x1 = half[a].second;
            const auto& x2 = half[b].second;
            const double tol = 1e-9 * (1.0 + std::abs(x1[2]));
            if (std::abs(x1[0] + x2[0]) <= 1e-12 * std::abs(x1[0]) &&
                std::abs(x1[1] + x2[1]) <= 1e-12 * (1.0 + std::abs(x1[1])) &&
                std::abs(x1[2] + x2[2]) <= tol && x1[0] != 0.0) {
              used[a] = used[b] = 1;
              paired = true;
              mb.pieces.push_back({half[a].first, {-x1[1] / x1[0], x1[2] / x1[0]}});
              break;
            }
          }
          if (!paired) {
            // The other side may hold for every θ (its tightest big-M is zero): a row on
            // (v, θ) alone, −a_v v − a_θ θ ≤ −β.
            const int v = half[a].first;
            const auto& x1 = half[a].second;
            for (int r2 : rows_of[v]) {
              if (kind[r2] != 1 || row_nnz(r2) != 2) continue;
              double bv = 0.0, bt = 0.0;
              for (RowMajorMatrix::InnerIterator it(R, r2); it; ++it) {
                if (it.col() == v) bv = it.value();
                if (it.col() == f.theta) bt = it.value();
              }
              if (bv != 0.0 && std::abs(x1[0] + bv) <= 1e-12 * std::abs(x1[0]) &&
                  std::abs(x1[1] + bt) <= 1e-12 * (1.0 + std::abs(x1[1])) &&
                  std::abs(x1[2] + p.b[r2]) <= 1e-9 * (1.0 + std::abs(x1[2]))) {
                used[a] = 1;
                paired = true;
                mb.pieces.push_back({v, {-x1[1] / x1[0], x1[2] / x1[0]}});
                break;
              }
            }
            if (!paired && x1[1] == 0.0 && x1[0] != 0.0) {
              // A flat piece (v constant, no θ in the row) whose other side is a bound of v
              // alone: that row was a singleton and became the bound above (the middle
              // segment of a cosine symmetric about its nominal yaw, c ≤ cos φ everywhere).
              // The bound holds for every θ, so the piece is v = β / a_v on the member.
              const double level = x1[2] / x1[0];
              const double other = x1[0] > 0.0 ? lb[v] : ub[v];
              if (std::isfinite(other) &&
                  std::abs(other - level) <= 1e-9 * (1.0 + std::abs(level))) {
                used[a] = 1;
                paired = true;
                mb.pieces.push_back({v, {0.0, level}});
              }
            }
          }
          ok = paired;
        }
        if (!ok) break;
        std::sort(mb.pieces.begin(), mb.pieces.end());
      }
      if (!ok || f.theta < 0) continue;
      const auto members_end = f.members.begin() + static_cast<std::ptrdiff_t>(f.nm);
      std::sort(f.members.begin(), members_end,
                [](const Member& a, const Member& b) { return a.lo < b.lo; });
      // Contiguous intervals, the same pieced variables, each piece continuous at breakpoints.
      for (std::size_t l = 0; l + 1 < f.nm && ok; ++l) {
        const Member& a = f.members[l];
        const Member& b = f.members[l + 1];
        const double phi = a.hi;
        if (std::abs(b.lo - phi) > 1e-9 * (1.0 + std::abs(phi)) ||
            a.pieces.size() != b.pieces.size())
          ok = false;
        for (std::size_t k = 0; k < a.pieces.size() && ok; ++k) {
          if (a.pieces[k].first != b.pieces[k].first) {
            ok = false;
            break;
          }
          const double va = a.pieces[k].second.first * phi + a.pieces[k].second.second;
          const double vb = b.pieces[k].second.first * phi + b.pieces[k].second.second;
          if (std::abs(va - vb) > 1e-9 * (1.0 + std::abs(va))) ok = false;
        }
      }
      if (ok) ++nf;
    }
    std::vector<char>& taken = ws.taken;
    std::vector<char>& secondary = ws.secondary;
    std::vector<int>& partner = ws.partner;
    taken.assign(nf, 0);
    secondary.assign(nf, 0);
    partner.assign(nf, -1);
    for (std::size_t a = 0; a < nf; ++a) {
      if (taken[a]) continue;
      for (std::size_t b = a + 1; b < nf; ++b) {
        if (taken[b] || fams[b].theta != fams[a].theta || fams[b].nm != fams[a].nm) continue;
        bool same = true;
        for (std::size_t l = 0; l < fams[a].nm && same; ++l) {
          const Member& x = fams[a].members[l];
          const Member& y = fams[b].members[l];
          if (std::abs(x.lo - y.lo) > 1e-9 * (1.0 + std::abs(x.lo)) ||
              std::abs(x.hi - y.hi) > 1e-9 * (1.0 + std::abs(x.hi)))
            same = false;
          for (const auto& px : x.pieces)
            for (const auto& py : y.pieces)
              if (px.first == py.first) same = false;  // each family pieces its own variables
        }
        if (!same) continue;
        for (std::size_t l = 0; l < fams[a].nm; ++l) {
          const int keep = fams[a].members[l].var, gone = fams[b].members[l].var;
          alias[gone] = keep;
          drop_var[gone] = 1;
          red.aliases.push_back({gone, keep});
        }
        drop_row[fams[b].sum_row] = 1;
        taken[a] = taken[b] = 1;
        partner[a] = static_cast<int>(b);
        secondary[b] = 1;
        ++red.families_merged;
        if (want_log) {
          std::ostringstream os;
          os << "rows " << fams[a].sum_row << " and " << fams[b].sum_row
             << ": SOS1 families on the same intervals of x" << fams[a].theta << " merged";
          log(os.str());
        }
        break;
      }
    }

    // Big-M disjunctions to their hull (see bnb_reduce.hpp).
    for (std::size_t a = 0; a < nf && hull; ++a) {
      if (secondary[a]) continue;
      std::array<const Family*, 2> parts{&fams[a], nullptr};
      const std::size_t nparts = partner[a] >= 0 ? 2 : 1;
      if (partner[a] >= 0) parts[1] = &fams[static_cast<std::size_t>(partner[a])];
      const std::size_t L = fams[a].nm;
      if (nh == hull_plans.size()) hull_plans.emplace_back();
      HullPlan& h = hull_plans[nh];
      h.rec.theta = fams[a].theta;
      h.rec.z.clear();
      h.rec.lo.clear();
      h.rec.hi.clear();
      for (std::size_t l = 0; l < L; ++l) {
        h.rec.z.push_back(fams[a].members[l].var);
        h.rec.lo.push_back(fams[a].members[l].lo);
        h.rec.hi.push_back(fams[a].members[l].hi);
      }
      std::vector<int>& pieced = ws.pieced;
      pieced.clear();
      h.npieces = 0;
      for (std::size_t fp = 0; fp < nparts; ++fp) {
        const Family* f = parts[fp];
        for (const auto& pc : f->members[0].pieces) {
          pieced.push_back(pc.first);
          if (h.npieces == h.pieces.size()) h.pieces.emplace_back();
          auto& [var, gh] = h.pieces[h.npieces++];
          var = pc.first;
          gh.clear();
          for (std::size_t l = 0; l < L; ++l) {
            const auto& ps = f->members[l].pieces;
            auto it = std::find_if(ps.begin(), ps.end(),
                                   [&](const auto& x) { return x.first == pc.first; });
            gh.push_back(it == ps.end() ? std::pair<double, double>{0.0, 0.0} : it->second);
          }
        }
      }
      // Every member row must be slack at z = 0 on every other member's piece (both ends of
      // it: the row is linear along the piece); otherwise the rows cut the union and the hull
      // of the union would be a relaxation of them, not a reformulation.
      bool valid = !drop_var[h.rec.theta];
      for (int v : pieced)
        if (drop_var[v]) valid = false;
      std::vector<int>& member_rows = ws.member_rows;
      member_rows.clear();
      for (std::size_t fp = 0; fp < nparts; ++fp) {
        const Family* f = parts[fp];
        for (std::size_t k = 0; k < L && valid; ++k) {
          const int zk = f->members[k].var;
          for (int rr : rows_of[zk]) {
            if (rr == f->sum_row) continue;
            member_rows.push_back(rr);
            for (std::size_t l = 0; l < L && valid; ++l) {
              if (l == k) continue;
              for (const double th : {h.rec.lo[l], h.rec.hi[l]}) {
                double lhs = 0.0;
                for (RowMajorMatrix::InnerIterator it(R, rr); it; ++it) {
                  const int j = static_cast<int>(it.col());
                  if (j == zk) continue;  // z_k = 0
                  if (j == h.rec.theta) {
                    lhs += it.value() * th;
                    continue;
                  }
                  const auto pit = std::find(pieced.begin(), pieced.end(), j);
                  if (pit == pieced.end()) {
                    valid = false;
                    break;
                  }
                  const auto& gh =
                      h.pieces[static_cast<std::size_t>(pit - pieced.begin())].second[l];
                  lhs += it.value() * (gh.first * th + gh.second);
                }
                if (!valid || lhs > p.b[rr] + 1e-9 * (1.0 + std::abs(p.b[rr]))) {
                  valid = false;
                  break;
                }
              }
            }
          }
        }
      }
      if (!valid) {
        if (want_log) {
          std::ostringstream os;
          os << "row " << fams[a].sum_row << ": big-M rows of the disjunction on x" << h.rec.theta
             << " cut into another member's piece; left as they are";
          log(os.str());
        }
        continue;
      }
      for (int rr : member_rows) drop_row[rr] = 1;
      if (want_log) {
        std::ostringstream os;
        os << "row " << fams[a].sum_row << ": disjunction on x" << h.rec.theta << " (" << L
           << " pieces of " << pieced.size() << " variables) replaced by its hull, "
           << member_rows.size() << " big-M rows removed";
        log(os.str());
      }
      ++nh;
    }
  }

  // ---- assemble the reduced problem
  std::vector<int>& new_index = ws.new_index;
  new_index.assign(n, -1);
  for (int j = 0; j < n; ++j)
    if (!drop_var[j]) {
      new_index[j] = static_cast<int>(red.kept.size());
      red.kept.push_back(j);
    }
  const int nr = static_cast<int>(red.kept.size());
  std::vector<int>& row_index = ws.row_index;
  row_index.assign(m, -1);
  int mr = 0;
  for (int i = 0; i < m; ++i)
    if (!drop_row[i]) row_index[i] = mr++;
  Problem& out = red.reduced;
  std::vector<Triplet>& ta = ws.ta;
  std::vector<Triplet>& tp = ws.tp;
  ta.clear();
  tp.clear();
  for (int j = 0; j < n; ++j) {
    const int col = alias[j] >= 0 ? new_index[alias[j]] : new_index[j];
    if (col < 0) continue;
    for (SparseMatrix::InnerIterator it(p.A, j); it; ++it)
      if (row_index[it.row()] >= 0) ta.emplace_back(row_index[it.row()], col, it.value());
    if (drop_var[j]) continue;
    for (SparseMatrix::InnerIterator it(*P, j); it; ++it)
      if (new_index[it.row()] >= 0) tp.emplace_back(new_index[it.row()], new_index[j], it.value());
  }
  // Hull rows: θ − Σ θ_l = 0 and v − Σ (g_l θ_l + h_l z_l) = 0 (zero cone), then
  // φ_l z_l − θ_l ≤ 0 and θ_l − φ_{l+1} z_l ≤ 0 (nonnegative cone).
  int n_extra = 0, zero_rows = 0, nonneg_rows = 0;
  for (std::size_t k = 0; k < nh; ++k) {
    const HullPlan& h = hull_plans[k];
    n_extra += static_cast<int>(h.rec.z.size());
    zero_rows += 1 + static_cast<int>(h.npieces);
    nonneg_rows += 2 * static_cast<int>(h.rec.z.size());
  }
  std::vector<double>& b_extra = ws.b_extra;
  b_extra.clear();
  {
    int row = mr, col = nr;
    for (std::size_t k = 0; k < nh; ++k) {
      const HullPlan& h = hull_plans[k];
      const int L = static_cast<int>(h.rec.z.size());
      if (n_hulls == red.hulls.size()) red.hulls.emplace_back();
      Reduction::Hull& rec = red.hulls[n_hulls++];
      rec.theta = h.rec.theta;
      rec.z.assign(h.rec.z.begin(), h.rec.z.end());
      rec.lo.assign(h.rec.lo.begin(), h.rec.lo.end());
      rec.hi.assign(h.rec.hi.begin(), h.rec.hi.end());
      rec.first = col;
      rec.theta_r = new_index[h.rec.theta];
      rec.z_r.clear();
      for (int z : h.rec.z) rec.z_r.push_back(new_index[z]);
      rec.pieces_r.resize(h.npieces);
      for (std::size_t pc = 0; pc < h.npieces; ++pc) {
        rec.pieces_r[pc].first = new_index[h.pieces[pc].first];
        rec.pieces_r[pc].second.assign(h.pieces[pc].second.begin(), h.pieces[pc].second.end());
      }
      ta.emplace_back(row, new_index[h.rec.theta], 1.0);
      for (int l = 0; l < L; ++l) ta.emplace_back(row, col + l, -1.0);
      b_extra.push_back(0.0);
      ++row;
      for (std::size_t pc = 0; pc < h.npieces; ++pc) {
        const auto& [v, gh] = h.pieces[pc];
        ta.emplace_back(row, new_index[v], 1.0);
        for (int l = 0; l < L; ++l) {
          if (gh[l].first != 0.0) ta.emplace_back(row, col + l, -gh[l].first);
          if (gh[l].second != 0.0) ta.emplace_back(row, new_index[h.rec.z[l]], -gh[l].second);
        }
        b_extra.push_back(0.0);
        ++row;
      }
      col += L;
    }
    col = nr;
    for (std::size_t k = 0; k < nh; ++k) {
      const HullPlan& h = hull_plans[k];
      const int L = static_cast<int>(h.rec.z.size());
      for (int l = 0; l < L; ++l) {
        ta.emplace_back(row, new_index[h.rec.z[l]], h.rec.lo[l]);
        ta.emplace_back(row, col + l, -1.0);
        b_extra.push_back(0.0);
        ++row;
        ta.emplace_back(row, col + l, 1.0);
        ta.emplace_back(row, new_index[h.rec.z[l]], -h.rec.hi[l]);
        b_extra.push_back(0.0);
        ++row;
      }
      col += L;
    }
  }
  red.hulls.resize(n_hulls);
  red.disjunctions_hulled = static_cast<int>(nh);
  const int nr_all = nr + n_extra;
  const int mr_all = mr + zero_rows + nonneg_rows;
  triplets_to_csc(ta, mr_all, nr_all, out.A, ws.sparse);
  triplets_to_csc(tp, nr_all, nr_all, out.P, ws.sparse);
  out.q.setZero(nr_all);
  out.lb.setConstant(nr_all, -kInf);
  out.ub.setConstant(nr_all, kInf);
  for (int k = 0; k < nr; ++k) {
    out.q[k] = q[red.kept[k]];
    out.lb[k] = lb[red.kept[k]];
    out.ub[k] = ub[red.kept[k]];
  }
  out.r = r;
  out.b.resize(mr_all);
  for (int i = 0; i < m; ++i)
    if (row_index[i] >= 0) out.b[row_index[i]] = p.b[i];
  for (std::size_t i = 0; i < b_extra.size(); ++i) out.b[mr + static_cast<int>(i)] = b_extra[i];
  out.cones.clear();
  row0 = 0;
  for (const Cone& c : p.cones) {
    int dim = 0;
    for (int i = row0; i < row0 + c.dim; ++i) dim += drop_row[i] ? 0 : 1;
    row0 += c.dim;
    if (dim == 0) continue;
    if (c.type != ConeType::second_order && !out.cones.empty() && out.cones.back().type == c.type)
      out.cones.back().dim += dim;
    else
      out.cones.push_back({c.type, dim});
  }
  auto append_cone = [&out](ConeType t, int dim) {
    if (dim == 0) return;
    if (!out.cones.empty() && out.cones.back().type == t)
      out.cones.back().dim += dim;
    else
      out.cones.push_back({t, dim});
  };
  append_cone(ConeType::zero, zero_rows);
  append_cone(ConeType::nonnegative, nonneg_rows);
  out.integer_vars.clear();
  for (int j : p.integer_vars)
    if (new_index[j] >= 0) out.integer_vars.push_back(new_index[j]);
  out.sos1_groups.resize(p.sos1_groups.size());
  for (std::size_t g = 0; g < p.sos1_groups.size(); ++g) {
    std::vector<int>& ng = out.sos1_groups[g];
    ng.clear();
    for (int j : p.sos1_groups[g])
      if (new_index[j] >= 0) ng.push_back(new_index[j]);
  }
  out.var_names.clear();
  if (p.var_names.size() == static_cast<std::size_t>(n)) {
    for (int j : red.kept) out.var_names.push_back(p.var_names[j]);
    for (const Reduction::Hull& h : red.hulls)
      for (std::size_t l = 0; l < h.z.size(); ++l)
        out.var_names.push_back(p.var_names[h.theta] + "_hull" + std::to_string(l));
  }
  out.row_names.clear();
  if (p.row_names.size() == static_cast<std::size_t>(m)) {
    for (int i = 0; i < m; ++i)
      if (row_index[i] >= 0) out.row_names.push_back(p.row_names[i]);
    for (int i = mr; i < mr_all; ++i) out.row_names.push_back("hull" + std::to_string(i - mr));
  }
  out.name = p.name;
}

}  // namespace fmpc::miqp::detail
