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
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n_original);
  for (std::size_t i = 0; i < kept.size(); ++i) x[kept[i]] = x_reduced[static_cast<int>(i)];
  for (const auto& [removed, same] : aliases) x[removed] = x[same];
  for (const Epigraph& e : epigraphs) {
    const Eigen::VectorXd w = e.b_w - e.A_w * x;
    x[e.tau] = (w.squaredNorm() / e.d - e.b0 - e.bk) / (2.0 * e.alpha);
  }
  return x;
}

Eigen::VectorXd Reduction::restrict(const Eigen::Ref<const Eigen::VectorXd>& x_original) const {
  Eigen::VectorXd x(reduced.num_vars());
  for (std::size_t i = 0; i < kept.size(); ++i) x[static_cast<int>(i)] = x_original[kept[i]];
  for (const Hull& h : hulls)
    for (std::size_t l = 0; l < h.z.size(); ++l)
      x[h.first + static_cast<int>(l)] = x_original[h.z[l]] * x_original[h.theta];
  return x;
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

Reduction reduce_problem(const Problem& p, bool hull) {
  Reduction red;
  const int n = p.num_vars();
  const int m = p.num_rows();
  red.n_original = n;
  Eigen::VectorXd lb = p.lb.size() == n ? p.lb : Eigen::VectorXd::Constant(n, -kInf);
  Eigen::VectorXd ub = p.ub.size() == n ? p.ub : Eigen::VectorXd::Constant(n, kInf);
  std::vector<char> is_int(n, 0), in_sos(n, 0);
  for (int j : p.integer_vars) is_int[j] = 1;
  for (const auto& g : p.sos1_groups)
    for (int j : g) in_sos[j] = 1;

  const Eigen::SparseMatrix<double, Eigen::RowMajor, int> R = p.A;
  std::vector<int> col_count(n, 0);
  for (int j = 0; j < n; ++j) col_count[j] = static_cast<int>(p.A.col(j).nonZeros());
  std::vector<char> p_empty(n, 1);
  for (int j = 0; j < p.P.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(p.P, j); it; ++it)
      if (it.value() != 0.0) p_empty[j] = p_empty[it.row()] = 0;
  auto row_nnz = [&](int i) { return static_cast<int>(R.row(i).nonZeros()); };

  std::vector<char> drop_row(m, 0), drop_var(n, 0);
  SparseMatrix P = p.P;
  Eigen::VectorXd q = p.q;
  double r = p.r;
  auto log = [&red](const std::string& s) {
    if (red.log.size() < 200) red.log.push_back(s);
  };

  // ---- epigraph cones
  int row0 = 0;
  std::vector<Triplet> p_add;
  for (const Cone& c : p.cones) {
    const int start = row0;
    row0 += c.dim;
    if (c.type != ConeType::second_order || c.dim < 3) continue;
    // τ: a column with its two nonzeros at the block's first row and one other row of it, both
    // rows holding nothing else.
    if (row_nnz(start) != 1) continue;
    decltype(R)::InnerIterator it0(R, start);
    const int tau = static_cast<int>(it0.col());
    const double a0 = it0.value();
    if (col_count[tau] != 2 || is_int[tau] || in_sos[tau] || !p_empty[tau] || !(q[tau] > 0.0) ||
        std::isfinite(lb[tau]) || std::isfinite(ub[tau]) || !(a0 < 0.0))
      continue;
    int other = -1;
    for (int i = start + 1; i < start + c.dim; ++i) {
      if (row_nnz(i) != 1) continue;
      decltype(R)::InnerIterator it(R, i);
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
    Reduction::Epigraph e;
    e.tau = tau;
    e.alpha = alpha;
    e.d = d;
    e.b0 = b0;
    e.bk = bk;
    std::vector<Triplet> tw;
    std::vector<double> bw;
    for (int i = start + 1; i < start + c.dim; ++i) {
      if (i == other) continue;
      const int wr = static_cast<int>(bw.size());
      bw.push_back(p.b[i]);
      for (decltype(R)::InnerIterator it(R, i); it; ++it) tw.emplace_back(wr, it.col(), it.value());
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
    red.epigraphs.push_back(std::move(e));
    ++red.epigraphs_removed;
    std::ostringstream os;
    os << "rows " << start << ".." << start + c.dim - 1 << ": epigraph cone of x" << tau
       << " replaced by a quadratic objective";
    log(os.str());
  }
  if (!p_add.empty()) {
    SparseMatrix add(n, n);
    add.setFromTriplets(p_add.begin(), p_add.end());
    P = P + add;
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
          log("row " + std::to_string(i) + ": empty row with an infeasible right-hand side");
        }
        drop_row[i] = 1;
        ++red.singleton_rows_removed;
        continue;
      }
      if (nz != 1 || c.type != ConeType::nonnegative) continue;
      decltype(R)::InnerIterator it(R, i);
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
  if (red.singleton_rows_removed > 0)
    log(std::to_string(red.singleton_rows_removed) + " singleton or empty rows became bounds");

  // ---- linked SOS1 families
  std::vector<int> alias(n, -1);  // removed binary -> the binary whose column takes its entries
  struct HullPlan {
    Reduction::Hull rec;  // θ, the members and their intervals (reduced indices filled later)
    std::vector<std::pair<int, std::vector<std::pair<double, double>>>> pieces;  // v -> (g, h)_l
  };
  std::vector<HullPlan> hull_plans;
  {
    struct Member {
      int var = -1;
      double lo = -kInf, hi = kInf;
      std::vector<std::pair<int, std::pair<double, double>>> pieces;  // v -> (g, h)
    };
    struct Family {
      int sum_row = -1, theta = -1;
      std::vector<Member> members;  // sorted by interval
    };
    auto binary = [&](int j) { return is_int[j] && lb[j] == 0.0 && ub[j] == 1.0; };
    // Rows per variable (the linear rows that are still in the problem).
    std::vector<std::vector<int>> rows_of(n);
    std::vector<int> kind(m, 2);  // 0 zero, 1 nonnegative, 2 second order
    row0 = 0;
    for (const Cone& c : p.cones) {
      for (int i = row0; i < row0 + c.dim; ++i)
        kind[i] = c.type == ConeType::zero ? 0 : (c.type == ConeType::nonnegative ? 1 : 2);
      row0 += c.dim;
    }
    for (int i = 0; i < m; ++i) {
      if (drop_row[i]) continue;
      for (decltype(R)::InnerIterator it(R, i); it; ++it)
        if (it.value() != 0.0) rows_of[it.col()].push_back(i);
    }
    std::vector<Family> fams;
    for (int i = 0; i < m; ++i) {
      if (drop_row[i] || kind[i] != 0 || row_nnz(i) < 2) continue;
      Family f;
      f.sum_row = i;
      bool ok = true;
      double coef = 0.0;
      for (decltype(R)::InnerIterator it(R, i); it; ++it) {
        if (coef == 0.0) coef = it.value();
        if (it.value() != coef || !binary(static_cast<int>(it.col())) || in_sos[it.col()] ||
            !p_empty[it.col()] || q[it.col()] != 0.0)
          ok = false;
        f.members.push_back({static_cast<int>(it.col()), -kInf, kInf, {}});
      }
      if (!ok || p.b[i] != coef) continue;
      // Each member: rows on (z, θ) give its interval, row pairs on (z, θ, v) its piece of v.
      for (Member& mb : f.members) {
        std::vector<std::pair<int, std::array<double, 3>>> half;  // v -> (a_v, a_θ, β at z = 1)
        for (int r : rows_of[mb.var]) {
          if (r == i) continue;
          if (kind[r] != 1) {
            ok = false;
            break;
          }
          double az = 0.0, at = 0.0, av = 0.0;
          int v = -1;
          for (decltype(R)::InnerIterator it(R, r); it; ++it) {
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
        std::vector<char> used(half.size(), 0);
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
              for (decltype(R)::InnerIterator it(R, r2); it; ++it) {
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
      std::sort(f.members.begin(), f.members.end(),
                [](const Member& a, const Member& b) { return a.lo < b.lo; });
      // Contiguous intervals, the same pieced variables, each piece continuous at breakpoints.
      for (std::size_t l = 0; l + 1 < f.members.size() && ok; ++l) {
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
      if (ok) fams.push_back(std::move(f));
    }
    std::vector<char> taken(fams.size(), 0), secondary(fams.size(), 0);
    std::vector<int> partner(fams.size(), -1);
    for (std::size_t a = 0; a < fams.size(); ++a) {
      if (taken[a]) continue;
      for (std::size_t b = a + 1; b < fams.size(); ++b) {
        if (taken[b] || fams[b].theta != fams[a].theta ||
            fams[b].members.size() != fams[a].members.size())
          continue;
        bool same = true;
        for (std::size_t l = 0; l < fams[a].members.size() && same; ++l) {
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
        for (std::size_t l = 0; l < fams[a].members.size(); ++l) {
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
        std::ostringstream os;
        os << "rows " << fams[a].sum_row << " and " << fams[b].sum_row
           << ": SOS1 families on the same intervals of x" << fams[a].theta << " merged";
        log(os.str());
        break;
      }
    }

    // Big-M disjunctions to their hull (see bnb_reduce.hpp).
    for (std::size_t a = 0; a < fams.size() && hull; ++a) {
      if (secondary[a]) continue;
      std::vector<const Family*> parts{&fams[a]};
      if (partner[a] >= 0) parts.push_back(&fams[static_cast<std::size_t>(partner[a])]);
      const std::size_t L = fams[a].members.size();
      HullPlan h;
      h.rec.theta = fams[a].theta;
      for (std::size_t l = 0; l < L; ++l) {
        h.rec.z.push_back(fams[a].members[l].var);
        h.rec.lo.push_back(fams[a].members[l].lo);
        h.rec.hi.push_back(fams[a].members[l].hi);
      }
      std::vector<int> pieced;
      for (const Family* f : parts)
        for (const auto& pc : f->members[0].pieces) {
          pieced.push_back(pc.first);
          std::vector<std::pair<double, double>> gh;
          for (std::size_t l = 0; l < L; ++l) {
            const auto& ps = f->members[l].pieces;
            auto it = std::find_if(ps.begin(), ps.end(),
                                   [&](const auto& x) { return x.first == pc.first; });
            gh.push_back(it == ps.end() ? std::pair<double, double>{0.0, 0.0} : it->second);
          }
          h.pieces.push_back({pc.first, gh});
        }
      // Every member row must be slack at z = 0 on every other member's piece (both ends of
      // it: the row is linear along the piece); otherwise the rows cut the union and the hull
      // of the union would be a relaxation of them, not a reformulation.
      bool valid = !drop_var[h.rec.theta];
      for (int v : pieced)
        if (drop_var[v]) valid = false;
      std::vector<int> member_rows;
      for (const Family* f : parts)
        for (std::size_t k = 0; k < L && valid; ++k) {
          const int zk = f->members[k].var;
          for (int rr : rows_of[zk]) {
            if (rr == f->sum_row) continue;
            member_rows.push_back(rr);
            for (std::size_t l = 0; l < L && valid; ++l) {
              if (l == k) continue;
              for (const double th : {h.rec.lo[l], h.rec.hi[l]}) {
                double lhs = 0.0;
                for (decltype(R)::InnerIterator it(R, rr); it; ++it) {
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
      std::ostringstream os;
      if (!valid) {
        os << "row " << fams[a].sum_row << ": big-M rows of the disjunction on x" << h.rec.theta
           << " cut into another member's piece; left as they are";
        log(os.str());
        continue;
      }
      for (int rr : member_rows) drop_row[rr] = 1;
      os << "row " << fams[a].sum_row << ": disjunction on x" << h.rec.theta << " (" << L
         << " pieces of " << pieced.size() << " variables) replaced by its hull, "
         << member_rows.size() << " big-M rows removed";
      log(os.str());
      hull_plans.push_back(std::move(h));
    }
  }

  // ---- assemble the reduced problem
  std::vector<int> new_index(n, -1);
  for (int j = 0; j < n; ++j)
    if (!drop_var[j]) {
      new_index[j] = static_cast<int>(red.kept.size());
      red.kept.push_back(j);
    }
  const int nr = static_cast<int>(red.kept.size());
  std::vector<int> row_index(m, -1);
  int mr = 0;
  for (int i = 0; i < m; ++i)
    if (!drop_row[i]) row_index[i] = mr++;
  Problem& out = red.reduced;
  std::vector<Triplet> ta, tp;
  for (int j = 0; j < n; ++j) {
    const int col = alias[j] >= 0 ? new_index[alias[j]] : new_index[j];
    if (col < 0) continue;
    for (SparseMatrix::InnerIterator it(p.A, j); it; ++it)
      if (row_index[it.row()] >= 0) ta.emplace_back(row_index[it.row()], col, it.value());
    if (drop_var[j]) continue;
    for (SparseMatrix::InnerIterator it(P, j); it; ++it)
      if (new_index[it.row()] >= 0) tp.emplace_back(new_index[it.row()], new_index[j], it.value());
  }
  // Hull rows: θ − Σ θ_l = 0 and v − Σ (g_l θ_l + h_l z_l) = 0 (zero cone), then
  // φ_l z_l − θ_l ≤ 0 and θ_l − φ_{l+1} z_l ≤ 0 (nonnegative cone).
  int n_extra = 0, zero_rows = 0, nonneg_rows = 0;
  for (const HullPlan& h : hull_plans) {
    n_extra += static_cast<int>(h.rec.z.size());
    zero_rows += 1 + static_cast<int>(h.pieces.size());
    nonneg_rows += 2 * static_cast<int>(h.rec.z.size());
  }
  std::vector<double> b_extra;
  {
    int row = mr, col = nr;
    for (const HullPlan& h : hull_plans) {
      const int L = static_cast<int>(h.rec.z.size());
      Reduction::Hull rec = h.rec;
      rec.first = col;
      rec.theta_r = new_index[h.rec.theta];
      for (int z : h.rec.z) rec.z_r.push_back(new_index[z]);
      for (const auto& [v, gh] : h.pieces) rec.pieces_r.push_back({new_index[v], gh});
      ta.emplace_back(row, new_index[h.rec.theta], 1.0);
      for (int l = 0; l < L; ++l) ta.emplace_back(row, col + l, -1.0);
      b_extra.push_back(0.0);
      ++row;
      for (const auto& [v, gh] : h.pieces) {
        ta.emplace_back(row, new_index[v], 1.0);
        for (int l = 0; l < L; ++l) {
          if (gh[l].first != 0.0) ta.emplace_back(row, col + l, -gh[l].first);
          if (gh[l].second != 0.0) ta.emplace_back(row, new_index[h.rec.z[l]], -gh[l].second);
        }
        b_extra.push_back(0.0);
        ++row;
      }
      col += L;
      red.hulls.push_back(std::move(rec));
    }
    col = nr;
    for (const HullPlan& h : hull_plans) {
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
  red.disjunctions_hulled = static_cast<int>(hull_plans.size());
  const int nr_all = nr + n_extra;
  const int mr_all = mr + zero_rows + nonneg_rows;
  out.A.resize(mr_all, nr_all);
  out.A.setFromTriplets(ta.begin(), ta.end());
  out.A.makeCompressed();
  out.P.resize(nr_all, nr_all);
  out.P.setFromTriplets(tp.begin(), tp.end());
  out.P.makeCompressed();
  out.q = Eigen::VectorXd::Zero(nr_all);
  out.lb = Eigen::VectorXd::Constant(nr_all, -kInf);
  out.ub = Eigen::VectorXd::Constant(nr_all, kInf);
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
  for (int j : p.integer_vars)
    if (new_index[j] >= 0) out.integer_vars.push_back(new_index[j]);
  for (const auto& g : p.sos1_groups) {
    std::vector<int> ng;
    for (int j : g)
      if (new_index[j] >= 0) ng.push_back(new_index[j]);
    out.sos1_groups.push_back(ng);
  }
  if (p.var_names.size() == static_cast<std::size_t>(n)) {
    for (int j : red.kept) out.var_names.push_back(p.var_names[j]);
    for (const Reduction::Hull& h : red.hulls)
      for (std::size_t l = 0; l < h.z.size(); ++l)
        out.var_names.push_back(p.var_names[h.theta] + "_hull" + std::to_string(l));
  }
  if (p.row_names.size() == static_cast<std::size_t>(m)) {
    for (int i = 0; i < m; ++i)
      if (row_index[i] >= 0) out.row_names.push_back(p.row_names[i]);
    for (int i = mr; i < mr_all; ++i) out.row_names.push_back("hull" + std::to_string(i - mr));
  }
  out.name = p.name;
  return red;
}

}  // namespace fmpc::miqp::detail
