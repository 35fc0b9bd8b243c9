/// @file ipopt_adapter.cpp
/// The conic problem of problem.hpp as an Ipopt NLP (Wächter & Biegler, "On the implementation
/// of an interior-point filter line-search algorithm for large-scale nonlinear programming",
/// Math. Prog. 106, 2006). Rows of A become constraints g(x) with bounds g_l ≤ g ≤ g_u:
///
///   zero cone row i:         g = a_iᵀx,  g_l = g_u = b_i
///   nonnegative row i:       g = a_iᵀx,  g_u = b_i              (s_i = b_i - a_iᵀx ≥ 0)
///   second-order cone k:     w = b_k - A_k x = (t, u)
///       linear:              g = a_0ᵀx,  g_u = b_0              (t ≥ 0)
///       quadratic:           g = ‖u‖² - t² = wᵀJw,  g_u = 0      (J = diag(-1, 1, ..., 1))
///
/// ‖u‖ - t ≤ 0 is not differentiable at u = 0, which is exactly where a cone constraint is
/// active at the apex or where the optimum sits inside the cone with u = 0; the squared form is
/// a smooth quadratic everywhere (gradient -2A_kᵀJw, Hessian 2A_kᵀJA_k, both exact here). On its
/// own it describes the double cone {|t| ≥ ‖u‖}; the linear row t ≥ 0 selects the right half.
/// See docs/miqp_peers.md for this choice and the mapping of the multipliers back to z ∈ K*.

#include "fmpc/miqp/ipopt_adapter.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace fmpc::miqp {
namespace {

using Clock = std::chrono::steady_clock;
using Index = Ipopt::Index;
using Number = Ipopt::Number;

/// Ipopt treats bounds at or beyond ±1e19 (nlp_lower/upper_bound_inf) as absent.
constexpr double kIpoptInf = 2e19;
/// Ipopt stops with Diverging_Iterates beyond this ‖x‖∞ (its default, 1e20, takes thousands of
/// iterations on unbounded QPs, whose objective is lost to rounding long before).
constexpr double kDivergingTol = 1e14;
/// A final iterate this large is tested as a recession direction (is_unbounded_direction).
constexpr double kHugeIterate = 1e8;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// One Ipopt constraint.
struct Constraint {
  enum class Kind { linear, soc_squared };
  Kind kind = Kind::linear;
  int row = 0;  ///< linear: row of A; soc_squared: first row of the cone
  int dim = 1;  ///< soc_squared: cone dimension
  double lower = -kIpoptInf;
  double upper = kIpoptInf;
  int jac_begin = 0;  ///< first Jacobian entry of this constraint
  int jac_end = 0;
};

/// One Hessian contribution: value v added, times a factor, at position index of the pattern.
struct HessEntry {
  int index;
  double value;
};

/// The NLP seen by Ipopt. Holds a reference to the problem; all state lives in the object.
class ConicNlp final : public Ipopt::TNLP {
 public:
  ConicNlp(const Problem& problem, Clock::time_point start, double wall_limit_s)
      : p_(problem), start_(start), wall_limit_s_(wall_limit_s) {
    const int n = problem.num_vars();
    const int m = problem.num_rows();
    Ar_ = problem.A;
    Ar_.makeCompressed();
    ax_.setZero(m);
    px_.setZero(n);
    grad_ws_.setZero(n);
    build_constraints();
    build_hessian_pattern();
  }

  bool has_soc() const { return has_soc_; }
  const std::vector<Constraint>& constraints() const { return cons_; }

  // Outcome, filled by finalize_solution / intermediate_callback.
  bool finalized = false;
  bool stopped_for_time = false;
  int iterations = 0;
  Eigen::VectorXd x_final, z_lower, z_upper, lambda;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = p_.num_vars();
    m = static_cast<Index>(cons_.size());
    nnz_jac_g = static_cast<Index>(jac_cols_.size());
    nnz_h_lag = static_cast<Index>(hess_rows_.size());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    const bool bounded = p_.lb.size() == n;
    for (Index j = 0; j < n; ++j) {
      x_l[j] = bounded && std::isfinite(p_.lb[j]) ? p_.lb[j] : -kIpoptInf;
      x_u[j] = bounded && std::isfinite(p_.ub[j]) ? p_.ub[j] : kIpoptInf;
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = cons_[i].lower;
      g_u[i] = cons_[i].upper;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (init_z || init_lambda) return false;  // no dual warm start is offered
    if (!init_x) return true;
    // The origin, moved into the bounds (Ipopt then pushes it into their interior).
    const bool bounded = p_.lb.size() == n;
    for (Index j = 0; j < n; ++j) {
      double v = 0.0;
      if (bounded) v = std::clamp(v, p_.lb[j], p_.ub[j]);
      x[j] = v;
    }
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    const Eigen::Map<const Eigen::VectorXd> xm(x, n);
    px_.noalias() = p_.P * xm;
    obj_value = 0.5 * xm.dot(px_) + p_.q.dot(xm) + p_.r;
    return std::isfinite(obj_value);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    const Eigen::Map<const Eigen::VectorXd> xm(x, n);
    Eigen::Map<Eigen::VectorXd> g(grad_f, n);
    g.noalias() = p_.P * xm;
    g += p_.q;
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    compute_ax(n, x);
    for (Index i = 0; i < m; ++i) {
      const Constraint& c = cons_[i];
      if (c.kind == Constraint::Kind::linear) {
        g[i] = ax_[c.row];
      } else {
        // wᵀJw with w = b_k - A_k x.
        double value = 0.0;
        for (int j = 0; j < c.dim; ++j) {
          const double w = p_.b[c.row + j] - ax_[c.row + j];
          value += (j == 0 ? -1.0 : 1.0) * w * w;
        }
        g[i] = value;
      }
    }
    return true;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index nele_jac, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      for (Index i = 0; i < m; ++i) {
        for (int e = cons_[i].jac_begin; e < cons_[i].jac_end; ++e) {
          iRow[e] = i;
          jCol[e] = jac_cols_[e];
        }
      }
      return nele_jac == static_cast<Index>(jac_cols_.size());
    }
    bool have_ax = false;
    for (Index i = 0; i < m; ++i) {
      const Constraint& c = cons_[i];
      if (c.kind == Constraint::Kind::linear) {
        int e = c.jac_begin;
        for (RowMajor::InnerIterator it(Ar_, c.row); it; ++it) values[e++] = it.value();
        continue;
      }
      if (!have_ax) {
        compute_ax(n, x);
        have_ax = true;
      }
      // ∇(wᵀJw) = -2 A_kᵀ J w, scattered into grad_ws_ and gathered on the pattern.
      for (int j = 0; j < c.dim; ++j) {
        const int row = c.row + j;
        const double w = p_.b[row] - ax_[row];
        const double coef = -2.0 * (j == 0 ? -1.0 : 1.0) * w;
        for (RowMajor::InnerIterator it(Ar_, row); it; ++it)
          grad_ws_[it.col()] += coef * it.value();
      }
      for (int e = c.jac_begin; e < c.jac_end; ++e) {
        values[e] = grad_ws_[jac_cols_[e]];
        grad_ws_[jac_cols_[e]] = 0.0;
      }
    }
    return true;
  }

  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number* lambda_in, bool,
              Index nele_hess, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      for (std::size_t e = 0; e < hess_rows_.size(); ++e) {
        iRow[e] = hess_rows_[e];
        jCol[e] = hess_cols_[e];
      }
      return nele_hess == static_cast<Index>(hess_rows_.size());
    }
    std::fill(values, values + hess_rows_.size(), 0.0);
    for (const HessEntry& h : hess_p_) values[h.index] += obj_factor * h.value;
    for (std::size_t k = 0; k < soc_cons_.size(); ++k) {
      const double lam = lambda_in[soc_cons_[k]];
      for (const HessEntry& h : hess_soc_[k]) values[h.index] += lam * h.value;
    }
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations = iter;
    // Ipopt 3.11 limits CPU time only (max_cpu_time); this enforces the wall-clock limit too.
    if (wall_limit_s_ > 0.0 && seconds_since(start_) > wall_limit_s_) {
      stopped_for_time = true;
      return false;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda_in, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    finalized = true;
    x_final = Eigen::Map<const Eigen::VectorXd>(x, n);
    z_lower = Eigen::Map<const Eigen::VectorXd>(z_L, n);
    z_upper = Eigen::Map<const Eigen::VectorXd>(z_U, n);
    lambda = Eigen::Map<const Eigen::VectorXd>(lambda_in, m);
  }

 private:
  using RowMajor = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

  void compute_ax(Index n, const Number* x) {
    ax_.noalias() = Ar_ * Eigen::Map<const Eigen::VectorXd>(x, n);
  }

  void push_linear(int row, double lower, double upper) {
    Constraint c;
    c.row = row;
    c.lower = lower;
    c.upper = upper;
    c.jac_begin = static_cast<int>(jac_cols_.size());
    for (RowMajor::InnerIterator it(Ar_, row); it; ++it) jac_cols_.push_back(it.col());
    c.jac_end = static_cast<int>(jac_cols_.size());
    cons_.push_back(c);
  }

  void build_constraints() {
    int row = 0;
    for (const Cone& cone : p_.cones) {
      switch (cone.type) {
        case ConeType::zero:
          for (int j = 0; j < cone.dim; ++j) push_linear(row + j, p_.b[row + j], p_.b[row + j]);
          break;
        case ConeType::nonnegative:
          for (int j = 0; j < cone.dim; ++j) push_linear(row + j, -kIpoptInf, p_.b[row + j]);
          break;
        case ConeType::second_order: {
          if (cone.dim == 0) break;
          push_linear(row, -kIpoptInf, p_.b[row]);  // t = b_0 - a_0ᵀx ≥ 0
          if (cone.dim == 1) break;
          has_soc_ = true;
          Constraint c;
          c.kind = Constraint::Kind::soc_squared;
          c.row = row;
          c.dim = cone.dim;
          c.upper = 0.0;
          c.jac_begin = static_cast<int>(jac_cols_.size());
          std::vector<int> cols;
          for (int j = 0; j < cone.dim; ++j)
            for (RowMajor::InnerIterator it(Ar_, row + j); it; ++it) cols.push_back(it.col());
          std::sort(cols.begin(), cols.end());
          cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
          jac_cols_.insert(jac_cols_.end(), cols.begin(), cols.end());
          c.jac_end = static_cast<int>(jac_cols_.size());
          soc_cons_.push_back(static_cast<int>(cons_.size()));
          cons_.push_back(c);
          break;
        }
      }
      row += cone.dim;
    }
  }

  /// Lower triangle of obj_factor·P + Σ_k λ_k·2A_kᵀJA_k: the union pattern and, per term, the
  /// positions of its entries in that pattern.
  void build_hessian_pattern() {
    const std::int64_t n = p_.num_vars();
    struct Raw {
      std::int64_t key;
      int term;  // -1: P, k: k-th cone
      double value;
    };
    std::vector<Raw> raw;
    for (int col = 0; col < p_.P.outerSize(); ++col)
      for (SparseMatrix::InnerIterator it(p_.P, col); it; ++it)
        if (it.row() >= col) raw.push_back({it.row() * n + col, -1, it.value()});
    for (std::size_t k = 0; k < soc_cons_.size(); ++k) {
      const Constraint& c = cons_[soc_cons_[k]];
      for (int j = 0; j < c.dim; ++j) {
        const double sign = j == 0 ? -2.0 : 2.0;
        const int row = c.row + j;
        for (RowMajor::InnerIterator a(Ar_, row); a; ++a)
          for (RowMajor::InnerIterator b(Ar_, row); b; ++b)
            if (b.col() <= a.col())
              raw.push_back(
                  {a.col() * n + b.col(), static_cast<int>(k), sign * a.value() * b.value()});
      }
    }
    std::vector<std::int64_t> keys(raw.size());
    for (std::size_t e = 0; e < raw.size(); ++e) keys[e] = raw[e].key;
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    hess_rows_.resize(keys.size());
    hess_cols_.resize(keys.size());
    for (std::size_t e = 0; e < keys.size(); ++e) {
      hess_rows_[e] = static_cast<Index>(keys[e] / n);
      hess_cols_[e] = static_cast<Index>(keys[e] % n);
    }
    hess_soc_.assign(soc_cons_.size(), {});
    for (const Raw& r : raw) {
      const int index =
          static_cast<int>(std::lower_bound(keys.begin(), keys.end(), r.key) - keys.begin());
      (r.term < 0 ? hess_p_ : hess_soc_[r.term]).push_back({index, r.value});
    }
  }

  const Problem& p_;
  Clock::time_point start_;
  double wall_limit_s_;
  RowMajor Ar_;
  bool has_soc_ = false;
  std::vector<Constraint> cons_;
  std::vector<int> soc_cons_;  ///< indices in cons_ of the soc_squared constraints
  std::vector<Index> jac_cols_;
  std::vector<Index> hess_rows_, hess_cols_;
  std::vector<HessEntry> hess_p_;
  std::vector<std::vector<HessEntry>> hess_soc_;
  Eigen::VectorXd ax_, px_, grad_ws_;
};

void validate_settings(const IpoptSettings& s) {
  auto fail = [](const std::string& field, const std::string& expected, double got) {
    std::ostringstream os;
    os << "IpoptSettings." << field << ": expected " << expected << ", got " << got;
    throw std::invalid_argument(os.str());
  };
  if (!(s.tol > 0.0) || !std::isfinite(s.tol)) fail("tol", "a finite value > 0", s.tol);
  if (!(s.acceptable_tol > 0.0) || !std::isfinite(s.acceptable_tol))
    fail("acceptable_tol", "a finite value > 0", s.acceptable_tol);
  if (s.max_iterations < 0) fail("max_iterations", "a value >= 0", s.max_iterations);
  if (std::isnan(s.time_limit_s)) fail("time_limit_s", "a number", s.time_limit_s);
  if (s.print_level < 0 || s.print_level > 12) fail("print_level", "0..12", s.print_level);
  if (s.linear_solver.empty())
    throw std::invalid_argument("IpoptSettings.linear_solver: expected a solver name, got \"\"");
}

Status map_status(Ipopt::ApplicationReturnStatus status, bool stopped_for_time) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return Status::solved;
    case Ipopt::Solved_To_Acceptable_Level:
      return Status::almost_solved;
    case Ipopt::Infeasible_Problem_Detected:
      return Status::primal_infeasible;
    case Ipopt::Diverging_Iterates:
      return Status::dual_infeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return Status::max_iterations;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return Status::time_limit;
    case Ipopt::User_Requested_Stop:
      return stopped_for_time ? Status::time_limit : Status::numerical_error;
    default:
      return Status::numerical_error;
  }
}

/// ‖s - Π_K(s)‖∞ over the cones, plus the bound violations of x.
double primal_violation(const Problem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& s) {
  double worst = 0.0;
  int row = 0;
  for (const Cone& cone : p.cones) {
    const auto blk = s.segment(row, cone.dim);
    switch (cone.type) {
      case ConeType::zero:
        if (cone.dim > 0) worst = std::max(worst, blk.cwiseAbs().maxCoeff());
        break;
      case ConeType::nonnegative:
        if (cone.dim > 0) worst = std::max(worst, (-blk).maxCoeff());
        break;
      case ConeType::second_order: {
        if (cone.dim == 0) break;
        const double t = blk[0];
        const double nu = blk.tail(cone.dim - 1).norm();
        if (nu <= t) break;  // inside
        if (nu <= -t) {      // projects onto the apex
          worst = std::max(worst, blk.cwiseAbs().maxCoeff());
          break;
        }
        // Projection ((t + ‖u‖)/2)(1, u/‖u‖): residual ((t - ‖u‖)/2)(1, -u/‖u‖) in ∞-norm.
        const double half_gap = 0.5 * (nu - t);
        const double u_max = blk.tail(cone.dim - 1).cwiseAbs().maxCoeff();
        worst = std::max(worst, half_gap * std::max(1.0, u_max / nu));
        break;
      }
    }
    row += cone.dim;
  }
  if (p.lb.size() == x.size()) {
    for (int j = 0; j < x.size(); ++j) {
      if (std::isfinite(p.lb[j])) worst = std::max(worst, p.lb[j] - x[j]);
      if (std::isfinite(p.ub[j])) worst = std::max(worst, x[j] - p.ub[j]);
    }
  }
  return worst;
}

/// Objective, residuals and dual objective of (x, y, z) on the original problem.
void fill_info(const Problem& p, Result& res) {
  const Eigen::VectorXd px = p.P * res.x;
  res.info.objective = 0.5 * res.x.dot(px) + p.q.dot(res.x) + p.r;
  res.info.primal_residual = primal_violation(p, res.x, res.s);
  Eigen::VectorXd stat = px + p.q + res.y;
  stat.noalias() += p.A.transpose() * res.z;
  res.info.dual_residual = stat.size() > 0 ? stat.cwiseAbs().maxCoeff() : 0.0;
  // Dual objective of the Lagrangian at x: -½xᵀPx - bᵀz - ubᵀy⁺ + lbᵀy⁻ + r (y = y⁺ - y⁻).
  double dual = -0.5 * res.x.dot(px) - p.b.dot(res.z) + p.r;
  if (p.lb.size() == res.x.size()) {
    for (int j = 0; j < res.x.size(); ++j) {
      if (res.y[j] > 0.0 && std::isfinite(p.ub[j])) dual -= p.ub[j] * res.y[j];
      if (res.y[j] < 0.0 && std::isfinite(p.lb[j])) dual -= p.lb[j] * res.y[j];
    }
  }
  res.info.dual_objective = dual;
  res.info.duality_gap = std::abs(res.info.objective - dual);
}

/// Ipopt has no unboundedness test besides ‖x‖∞ > diverging_iterates_tol. When the last
/// iterate is huge, its direction e = x/‖x‖₂ is checked as a certificate of dual infeasibility
/// (result.hpp): ‖Pe‖∞ small, qᵀe < 0, -Ae ∈ K and e in the recession cone of the bounds, all
/// up to a tolerance relative to the data's size (e is only approximately a recession
/// direction: x = x₀ + τd with finite x₀).
bool is_unbounded_direction(const Problem& p, const Eigen::VectorXd& e) {
  const double tol = 1e-4;
  const double p_scale =
      std::max(1.0, p.P.nonZeros() > 0 ? p.P.coeffs().cwiseAbs().maxCoeff() : 0.0);
  const double a_scale =
      std::max(1.0, p.A.nonZeros() > 0 ? p.A.coeffs().cwiseAbs().maxCoeff() : 0.0);
  const double q_scale = std::max(1.0, p.q.lpNorm<Eigen::Infinity>());
  if (Eigen::VectorXd(p.P * e).lpNorm<Eigen::Infinity>() > tol * p_scale) return false;
  if (!(p.q.dot(e) < -1e-6 * q_scale)) return false;
  const Eigen::VectorXd minus_ae = -(p.A * e);
  int row = 0;
  for (const Cone& cone : p.cones) {
    const auto blk = minus_ae.segment(row, cone.dim);
    row += cone.dim;
    switch (cone.type) {
      case ConeType::zero:
        if (blk.cwiseAbs().maxCoeff() > tol * a_scale) return false;
        break;
      case ConeType::nonnegative:
        if (blk.minCoeff() < -tol * a_scale) return false;
        break;
      case ConeType::second_order:
        if (cone.dim > 1 && blk.tail(cone.dim - 1).norm() - blk[0] > tol * a_scale) return false;
        if (cone.dim == 1 && blk[0] < -tol * a_scale) return false;
        break;
    }
  }
  if (p.lb.size() == e.size()) {
    for (int j = 0; j < e.size(); ++j) {
      if (std::isfinite(p.lb[j]) && e[j] < -tol) return false;
      if (std::isfinite(p.ub[j]) && e[j] > tol) return false;
    }
  }
  return true;
}

/// n = 0: nothing to optimize; b alone must lie in K.
Result solve_without_variables(const Problem& p, const IpoptSettings& settings) {
  Result res;
  res.x.resize(0);
  res.y.resize(0);
  res.z.setZero(p.num_rows());
  res.s = p.b;
  fill_info(p, res);
  res.status = res.info.primal_residual <= settings.tol * (1.0 + p.b.lpNorm<Eigen::Infinity>())
                   ? Status::solved
                   : Status::primal_infeasible;
  return res;
}

}  // namespace

Result solve_ipopt(const Problem& problem, const IpoptSettings& settings) {
  const Clock::time_point start = Clock::now();
  problem.validate();
  validate_settings(settings);
  if (problem.num_vars() == 0) return solve_without_variables(problem, settings);

  Result res;
  const int n = problem.num_vars();
  const int m = problem.num_rows();
  try {
    auto owner = std::make_unique<ConicNlp>(problem, start, settings.time_limit_s);
    ConicNlp* nlp = owner.get();
    // Ipopt's intrusive SmartPtr takes over ownership; nlp stays valid while tnlp lives.
    Ipopt::SmartPtr<Ipopt::TNLP> tnlp(owner.release());
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();

    Ipopt::SmartPtr<Ipopt::OptionsList> opt = app->Options();
    bool ok = true;
    ok &= opt->SetStringValue("sb", "yes");
    ok &= opt->SetIntegerValue("print_level", settings.print_level);
    ok &= opt->SetNumericValue("tol", settings.tol);
    ok &= opt->SetNumericValue("constr_viol_tol", settings.tol);
    ok &= opt->SetNumericValue("dual_inf_tol", settings.tol);
    ok &= opt->SetNumericValue("compl_inf_tol", settings.tol);
    ok &= opt->SetNumericValue("acceptable_tol", settings.acceptable_tol);
    ok &= opt->SetIntegerValue("max_iter", settings.max_iterations);
    ok &= opt->SetNumericValue("diverging_iterates_tol", kDivergingTol);
    if (settings.time_limit_s > 0.0)
      ok &= opt->SetNumericValue("max_cpu_time", settings.time_limit_s);
    ok &= opt->SetStringValue("linear_solver", settings.linear_solver);
    // Ipopt relaxes every bound by 1e-8 by default; on ‖u‖² - t² ≤ 0 that would allow
    // ‖u‖ - t ≈ 1e-4 near the apex. Keep the constraints as stated.
    ok &= opt->SetNumericValue("bound_relax_factor", 0.0);
    ok &= opt->SetStringValue("jac_c_constant", "yes");  // equality rows are always linear
    if (!nlp->has_soc()) {
      ok &= opt->SetStringValue("jac_d_constant", "yes");
      ok &= opt->SetStringValue("hessian_constant", "yes");
      if (settings.mehrotra_for_qp) ok &= opt->SetStringValue("mehrotra_algorithm", "yes");
    }
    if (!ok) {
      res.status = Status::numerical_error;
      return res;
    }
    // An empty stream: Initialize() would otherwise read a stray ipopt.opt in the working dir.
    std::istringstream no_options_file;
    Ipopt::ApplicationReturnStatus status = app->Initialize(no_options_file);
    const double setup_time = seconds_since(start);
    if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(tnlp);
    res.info.setup_time_s = setup_time;
    res.info.solve_time_s = seconds_since(start) - setup_time;
    res.status = map_status(status, nlp->stopped_for_time);
    Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
    res.info.iterations = Ipopt::IsValid(stats) ? stats->IterationCount() : nlp->iterations;
    if (!nlp->finalized) {
      if (res.status == Status::solved || res.status == Status::almost_solved)
        res.status = Status::numerical_error;
      res.x = Eigen::VectorXd::Zero(n);
      res.y = Eigen::VectorXd::Zero(n);
      res.z = Eigen::VectorXd::Zero(m);
      res.s = problem.b - problem.A * res.x;
      fill_info(problem, res);
      return res;
    }

    res.x = nlp->x_final;
    if (!has_solution(res.status) && res.x.lpNorm<Eigen::Infinity>() > kHugeIterate) {
      const Eigen::VectorXd e = res.x.normalized();
      if (is_unbounded_direction(problem, e)) {
        // x holds the certificate (result.hpp); there are no meaningful duals.
        res.status = Status::dual_infeasible;
        res.x = e;
        res.y = Eigen::VectorXd::Zero(n);
        res.z = Eigen::VectorXd::Zero(m);
        res.s = -(problem.A * e);
        fill_info(problem, res);
        return res;
      }
    }
    // Diverging iterates without a verified direction are no evidence of unboundedness.
    if (res.status == Status::dual_infeasible) res.status = Status::numerical_error;
    res.y = nlp->z_upper - nlp->z_lower;
    res.s = problem.b - problem.A * res.x;
    res.z = Eigen::VectorXd::Zero(m);
    const std::vector<Constraint>& cons = nlp->constraints();
    for (std::size_t i = 0; i < cons.size(); ++i) {
      const Constraint& c = cons[i];
      const double lam = nlp->lambda[static_cast<Eigen::Index>(i)];
      if (c.kind == Constraint::Kind::linear) {
        // Ipopt's Lagrangian f + λᵀg: λ·a_i enters stationarity as Aᵀz does, so z_i = λ_i
        // (λ ≥ 0 at an active upper bound a_iᵀx ≤ b_i, as z ∈ R₊ requires). For a cone this
        // is the multiplier μ of t ≥ 0 and goes into z_0.
        res.z[c.row] += lam;
      } else {
        // λ·∇(wᵀJw) = λ·(-2A_kᵀJw) = A_kᵀ(-2λJw): z_k = μe_0 - 2λJw = (μ + 2λt, -2λu),
        // which lies in K* = K whenever ‖u‖ ≤ t and λ, μ ≥ 0.
        for (int j = 0; j < c.dim; ++j) {
          const double w = res.s[c.row + j];
          res.z[c.row + j] += (j == 0 ? 2.0 : -2.0) * lam * w;
        }
      }
    }
    // Ipopt removes fixed variables (lb = ub) from the NLP; their bound multipliers are what
    // stationarity leaves over.
    if (problem.lb.size() == n) {
      Eigen::VectorXd stat = problem.P * res.x + problem.q;
      stat.noalias() += problem.A.transpose() * res.z;
      for (int j = 0; j < n; ++j)
        if (problem.lb[j] == problem.ub[j]) res.y[j] = -stat[j];
    }
    fill_info(problem, res);
  } catch (const std::exception&) {
    res.status = Status::numerical_error;
  } catch (...) {
    res.status = Status::numerical_error;
  }
  return res;
}

}  // namespace fmpc::miqp
