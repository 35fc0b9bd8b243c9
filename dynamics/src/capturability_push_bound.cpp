#include "fmpc/dynamics/capturability_push_bound.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/problem.hpp"
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::dynamics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using miqp::refuse;

void check_box(const Box2& b, const std::string& field) {
  if (!b.lo.allFinite() || !b.hi.allFinite())
    refuse(field, "finite bounds", b.lo.allFinite() ? b.hi.norm() : b.lo.norm());
  for (int i = 0; i < 2; ++i)
    if (!(b.lo[i] <= b.hi[i]))
      refuse(field + (i == 0 ? ".x" : ".y"), "lo <= hi (lo " + std::to_string(b.lo[i]) + ")",
             b.hi[i]);
}

// The LP: variables with bounds, rows a.x <= b (inequality) or a.x = b (equality). Variable 0
// is f = F / (m omega^2), the push as a CoP shift in metres (better scaled than newtons).
struct Lp {
  std::vector<double> lb, ub;
  struct Row {
    std::vector<std::pair<int, double>> terms;
    double rhs = 0.0;
    bool equality = false;
  };
  std::vector<Row> rows;

  int var(double lo, double hi) {
    lb.push_back(lo);
    ub.push_back(hi);
    return static_cast<int>(lb.size()) - 1;
  }
  void row(std::vector<std::pair<int, double>> terms, double rhs, bool equality = false) {
    rows.push_back({std::move(terms), rhs, equality});
  }
};

// The ICP as an affine function of the LP variables, per axis: xi = M x + c.
struct Xi {
  std::vector<std::pair<int, Eigen::Vector2d>> terms;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  void scale(double s) {
    for (auto& t : terms) t.second *= s;
    c *= s;
  }
  void add(int v, const Eigen::Vector2d& coef) { terms.push_back({v, coef}); }
};

// Rows a.x_axis ... for one axis of `xi` minus the given variables: xi_axis - sum(vars) = 0.
void equal_rows(Lp& lp, const Xi& xi, const std::vector<std::pair<int, int>>& minus_vars) {
  // minus_vars: (x-variable, y-variable) pairs subtracted from xi.
  for (int axis = 0; axis < 2; ++axis) {
    std::vector<std::pair<int, double>> t;
    for (const auto& [v, coef] : xi.terms)
      if (coef[axis] != 0.0) t.push_back({v, coef[axis]});
    for (const auto& p : minus_vars) t.push_back({axis == 0 ? p.first : p.second, -1.0});
    lp.row(std::move(t), -xi.c[axis], true);
  }
}

// Push coefficient of a phase [a, b]: the push over [0, D] adds g * f * u to the ICP at b, with
// g = e^{w(b - a')} - e^{w(b - b')} for the overlap [a', b'] (zero without overlap).
double push_gain(double omega, double a, double b, double duration) {
  const double a1 = std::max(a, 0.0), b1 = std::min(b, duration);
  if (!(b1 > a1)) return 0.0;
  return std::exp(omega * (b - a1)) - std::exp(omega * (b - b1));
}

// A pair of 2-vector variables in the box bounds [lo, hi].
std::pair<int, int> box_vars(Lp& lp, const Box2& box) {
  const int x = lp.var(box.lo.x(), box.hi.x());
  const int y = lp.var(box.lo.y(), box.hi.y());
  return {x, y};
}
std::pair<int, int> free_vars(Lp& lp) {
  const int x = lp.var(-kInf, kInf);
  const int y = lp.var(-kInf, kInf);
  return {x, y};
}

// w in s * R (R = reach box, s >= 0 a variable) or w = s * d for a fixed offset d.
void scaled_step_rows(Lp& lp, std::pair<int, int> w, int s, const PushBoundStep& step) {
  for (int axis = 0; axis < 2; ++axis) {
    const int wv = axis == 0 ? w.first : w.second;
    if (step.fixed_offset) {
      lp.row({{wv, 1.0}, {s, -(*step.fixed_offset)[axis]}}, 0.0, true);
    } else {
      lp.row({{wv, -1.0}, {s, step.reach.lo[axis]}}, 0.0);  // w >= lo s
      lp.row({{wv, 1.0}, {s, -step.reach.hi[axis]}}, 0.0);  // w <= hi s
    }
  }
}

// sigma in the box interpolated between A (weight 1 - mu) and B (weight mu), with
// mu = (s - s0) / (s1 - s0) affine in the variable s:
// (s1 - s0) sigma >= lo_A (s1 - s) + lo_B (s - s0), and the same for hi.
void interpolated_box_rows(Lp& lp, std::pair<int, int> sigma, int s, double s0, double s1,
                           const Box2& a, const Box2& b) {
  const double k = s1 - s0;
  for (int axis = 0; axis < 2; ++axis) {
    const int v = axis == 0 ? sigma.first : sigma.second;
    const double la = a.lo[axis], lb = b.lo[axis], ha = a.hi[axis], hb = b.hi[axis];
    // -k sigma + (lb - la) s <= -(la s1 - lb s0)
    lp.row({{v, -k}, {s, lb - la}}, -(la * s1 - lb * s0));
    // k sigma - (hb - ha) s <= ha s1 - hb s0
    lp.row({{v, k}, {s, -(hb - ha)}}, ha * s1 - hb * s0);
  }
}

// The CoP/CMP hull of feet A (at the origin) and B (at offset d, the step): points
// sigma + v with sigma in (1 - e) A + e B and v = e d, e in [0, 1]. Returns (sigma, v).
std::pair<std::pair<int, int>, std::pair<int, int>> hull_point(Lp& lp, const Box2& a,
                                                               const PushBoundStep& step) {
  const int e = lp.var(0.0, 1.0);
  const auto sigma = free_vars(lp);
  const auto v = free_vars(lp);
  interpolated_box_rows(lp, sigma, e, 0.0, 1.0, a, step.cop);
  scaled_step_rows(lp, v, e, step);
  return {sigma, v};
}

struct Solved {
  std::optional<double> force;
  miqp::Status status = miqp::Status::solved;
};

Solved solve_at(const PushBoundProblem& pb, int n_steps, double touchdown) {
  const double w = pb.omega;
  const Eigen::Vector2d u = pb.direction.normalized();
  const double D = pb.duration;
  Lp lp;
  const int f = lp.var(0.0, kInf);
  Xi xi;
  xi.c = pb.icp;

  // Single support on a foot with region `cop` over [a, b]: xi <- E xi - (E - 1) p + g f u.
  // The ICP at the end of each phase becomes a pair of free variables tied by two equality rows
  // divided by the phase's growth E: chaining the affine expressions instead would give
  // coefficients e^{w t} that reach 1e16 over many steps.
  const auto commit = [&](double E) {
    const auto z = free_vars(lp);
    Xi scaled = xi;
    scaled.scale(1.0 / E);
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<std::pair<int, double>> t;
      for (const auto& [v, coef] : scaled.terms)
        if (coef[axis] != 0.0) t.push_back({v, coef[axis]});
      t.push_back({axis == 0 ? z.first : z.second, -1.0 / E});
      lp.row(std::move(t), -scaled.c[axis], true);
    }
    xi = Xi{};
    xi.add(z.first, Eigen::Vector2d(1.0, 0.0));
    xi.add(z.second, Eigen::Vector2d(0.0, 1.0));
  };
  // Single support on a foot with region `cop` over [a, b]: xi <- E xi - (E - 1) p + g f u.
  const auto single_support = [&](const Box2& cop, double a, double b) {
    const double E = std::exp(w * (b - a));
    const double g = push_gain(w, a, b, D);
    xi.scale(E);
    if (E > 1.0) {
      const auto p = box_vars(lp, cop);
      xi.add(p.first, Eigen::Vector2d(-(E - 1.0), 0.0));
      xi.add(p.second, Eigen::Vector2d(0.0, -(E - 1.0)));
    }
    if (g != 0.0) xi.add(f, g * u);
    commit(E);
  };

  if (n_steps == 0) {
    single_support(pb.stance_cop, 0.0, D);
    const auto q = box_vars(lp, pb.stance_cop);
    equal_rows(lp, xi, {q});
  } else {
    single_support(pb.stance_cop, 0.0, touchdown);
    double t = touchdown;
    Box2 stance = pb.stance_cop;
    for (int j = 1; j < n_steps; ++j) {
      // Double support on the previous stance A and the landed foot B = A + d (d = step j-1),
      // then the frame moves to B. With the CoP mean lambda a + (1 - lambda)(d + b):
      // xi_B = E xi_A - (E - 1) sigma - c d, c = 1 + (E - 1)(1 - lambda) in [1, E],
      // sigma in lambda A + (1 - lambda) B; w = c d lies in c * reach (a perspective).
      const PushBoundStep& landed = pb.steps[static_cast<std::size_t>(j - 1)];
      const PushBoundStep& next = pb.steps[static_cast<std::size_t>(j)];
      const double T = next.transfer_time;
      const double E = std::exp(w * T);
      const double g = push_gain(w, t, t + T, D);
      xi.scale(E);
      if (g != 0.0) xi.add(f, g * u);
      if (E > 1.0) {
        const int c = lp.var(1.0, E);
        const auto sigma = free_vars(lp);
        const auto wv = free_vars(lp);
        interpolated_box_rows(lp, sigma, c, 1.0, E, stance, landed.cop);
        scaled_step_rows(lp, wv, c, landed);
        xi.add(sigma.first, Eigen::Vector2d(-(E - 1.0), 0.0));
        xi.add(sigma.second, Eigen::Vector2d(0.0, -(E - 1.0)));
        xi.add(wv.first, Eigen::Vector2d(-1.0, 0.0));
        xi.add(wv.second, Eigen::Vector2d(0.0, -1.0));
      } else if (landed.fixed_offset) {
        xi.c -= *landed.fixed_offset;
      } else {
        const auto d = box_vars(lp, landed.reach);
        xi.add(d.first, Eigen::Vector2d(-1.0, 0.0));
        xi.add(d.second, Eigen::Vector2d(0.0, -1.0));
      }
      commit(E);
      t += T;
      stance = landed.cop;
      single_support(stance, t, t + next.swing_time);
      t += next.swing_time;
    }
    const PushBoundStep& last = pb.steps[static_cast<std::size_t>(n_steps - 1)];
    if (t < D) {
      // The push outlasts the last touchdown: the double support until its end has a CoP mean
      // somewhere in the hull of the two feet. Its step offset is decoupled from the final
      // condition's (a relaxation: the bound can only grow).
      const double E = std::exp(w * (D - t));
      const double g = push_gain(w, t, D, D);
      xi.scale(E);
      xi.add(f, g * u);
      const auto [sigma, v] = hull_point(lp, stance, last);
      xi.add(sigma.first, Eigen::Vector2d(-(E - 1.0), 0.0));
      xi.add(sigma.second, Eigen::Vector2d(0.0, -(E - 1.0)));
      xi.add(v.first, Eigen::Vector2d(-(E - 1.0), 0.0));
      xi.add(v.second, Eigen::Vector2d(0.0, -(E - 1.0)));
      commit(E);
    }
    // Captured: the ICP in the CoP/CMP hull of the last two feet.
    const auto [sigma, v] = hull_point(lp, stance, last);
    equal_rows(lp, xi, {sigma, v});
  }

  // Assemble: minimize -f.
  const int n = static_cast<int>(lp.lb.size());
  int m_eq = 0, m_in = 0;
  for (const auto& r : lp.rows) (r.equality ? m_eq : m_in)++;
  miqp::DenseProblem d;
  d.P = Eigen::MatrixXd::Zero(n, n);
  d.q = Eigen::VectorXd::Zero(n);
  d.q[f] = -1.0;
  d.A = Eigen::MatrixXd::Zero(m_eq + m_in, n);
  d.b = Eigen::VectorXd::Zero(m_eq + m_in);
  int ie = 0, ii = m_eq;
  for (const auto& r : lp.rows) {
    const int k = r.equality ? ie++ : ii++;
    for (const auto& [v, a] : r.terms) d.A(k, v) += a;
    d.b[k] = r.rhs;
  }
  if (m_eq > 0) d.cones.push_back({miqp::ConeType::zero, m_eq});
  if (m_in > 0) d.cones.push_back({miqp::ConeType::nonnegative, m_in});
  d.lb = Eigen::Map<const Eigen::VectorXd>(lp.lb.data(), n);
  d.ub = Eigen::Map<const Eigen::VectorXd>(lp.ub.data(), n);
  miqp::IpmSettings s;
  s.eps_abs = 1e-10;
  s.eps_rel = 1e-10;
  const miqp::Result res = miqp::solve_ipm(d.to_sparse(), s);
  Solved out;
  out.status = res.status;
  if (res.status == miqp::Status::solved || res.status == miqp::Status::almost_solved)
    out.force = std::max(0.0, res.x[f]) * pb.mass * w * w;
  return out;
}

}  // namespace

Box2 Box2::grown(double d) const {
  Box2 b = *this;
  b.lo.array() -= d;
  b.hi.array() += d;
  return b;
}

bool Box2::contains(const Eigen::Vector2d& p, double tol) const {
  return (p.array() >= lo.array() - tol).all() && (p.array() <= hi.array() + tol).all();
}

void PushBoundProblem::validate() const {
  if (!(omega > 0.0) || !std::isfinite(omega)) refuse("omega", "a positive frequency", omega);
  if (!(mass > 0.0) || !std::isfinite(mass)) refuse("mass", "a positive mass", mass);
  if (!direction.allFinite() || !(direction.norm() > 0.0))
    refuse("direction", "a finite nonzero vector", direction.norm());
  if (!(duration > 0.0) || !std::isfinite(duration))
    refuse("duration", "a positive duration", duration);
  if (!icp.allFinite()) refuse("icp", "a finite point", icp.norm());
  check_box(stance_cop, "stance_cop");
  if (!(touchdown_min >= 0.0) || !std::isfinite(touchdown_min))
    refuse("touchdown_min", "a finite time >= 0", touchdown_min);
  if (!(touchdown_max >= touchdown_min) || !std::isfinite(touchdown_max))
    refuse("touchdown_max", "a finite time >= touchdown_min", touchdown_max);
  if (!(touchdown_grid > 0.0) || !std::isfinite(touchdown_grid))
    refuse("touchdown_grid", "a positive time step", touchdown_grid);
  if ((touchdown_max - touchdown_min) / touchdown_grid > 1e6)
    refuse("touchdown_grid", "at most 1e6 grid points", touchdown_grid);
  for (std::size_t j = 0; j < steps.size(); ++j) {
    const std::string k = "steps[" + std::to_string(j) + "]";
    const PushBoundStep& s = steps[j];
    if (j > 0) {
      if (!(s.transfer_time >= 0.0) || !std::isfinite(s.transfer_time))
        refuse(k + ".transfer_time", "a finite time >= 0", s.transfer_time);
      if (!(s.swing_time >= 0.0) || !std::isfinite(s.swing_time))
        refuse(k + ".swing_time", "a finite time >= 0", s.swing_time);
    }
    check_box(s.reach, k + ".reach");
    check_box(s.cop, k + ".cop");
    if (s.fixed_offset && !s.reach.contains(*s.fixed_offset, 1e-12))
      refuse(k + ".fixed_offset", "an offset inside the reach box", s.fixed_offset->norm());
  }
}

std::optional<double> max_capturable_push_at(const PushBoundProblem& problem, int n_steps,
                                             double touchdown, miqp::Status* status) {
  problem.validate();
  if (n_steps < 0 || n_steps > static_cast<int>(problem.steps.size()))
    refuse("n_steps", "0.." + std::to_string(problem.steps.size()), n_steps);
  if (!(touchdown >= 0.0) || !std::isfinite(touchdown))
    refuse("touchdown", "a finite time >= 0", touchdown);
  const Solved s = solve_at(problem, n_steps, touchdown);
  if (status != nullptr) *status = s.status;
  return s.force;
}

PushBound max_capturable_push(const PushBoundProblem& problem, int n_steps) {
  problem.validate();
  if (n_steps < 0 || n_steps > static_cast<int>(problem.steps.size()))
    refuse("n_steps", "0.." + std::to_string(problem.steps.size()), n_steps);
  PushBound out;
  // Grid from touchdown_max down (k h below it), touchdown_min last. Without steps the
  // touchdown does not matter.
  std::vector<double> grid;
  if (n_steps == 0) {
    grid.push_back(problem.touchdown_max);
  } else {
    const double span = problem.touchdown_max - problem.touchdown_min;
    const auto k_max = static_cast<long>(std::floor(span / problem.touchdown_grid + 1e-9));
    for (long k = 0; k <= k_max; ++k)
      grid.push_back(problem.touchdown_max - static_cast<double>(k) * problem.touchdown_grid);
    if (problem.touchdown_min < grid.back() - 1e-12) grid.push_back(problem.touchdown_min);
  }
  const auto rank = [](miqp::Status s) {
    return s == miqp::Status::solved ? 0 : s == miqp::Status::almost_solved ? 1 : 2;
  };
  for (const double td : grid) {
    const Solved s = solve_at(problem, n_steps, td);
    ++out.lp_solves;
    if (s.status != miqp::Status::primal_infeasible && rank(s.status) > rank(out.worst_status))
      out.worst_status = s.status;
    if (s.force && (!out.capturable || *s.force > out.force)) {
      out.capturable = true;
      out.force = *s.force;
      out.touchdown = td;
    }
  }
  return out;
}

}  // namespace fmpc::dynamics
