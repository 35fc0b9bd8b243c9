/// @file bonmin_adapter.cpp
/// Our Problem as a Bonmin TMINLP, solved by B-BB (NLP-based branch-and-bound with Ipopt at the
/// nodes; Bonami, Biegler, Conn, Cornuéjols, Grossmann, Laird, Lee, Lodi, Margot, Sawaya,
/// Wächter, "An algorithmic framework for convex mixed integer nonlinear programs", 2008).
///
/// Constraints (as in ipopt_adapter.cpp): zero row a_iᵀx = b_i, nonnegative row a_iᵀx ≤ b_i,
/// second-order cone w = b_k - A_k x = (t, u): the linear row a_0ᵀx ≤ b_0 (t ≥ 0) and the smooth
/// quadratic wᵀJw = ‖u‖² - t² ≤ 0 (J = diag(-1, 1, ..., 1)); on t ≥ 0 that is the cone. The
/// objective given to Bonmin omits the constant r, so Bonmin's fraction gap (relative to
/// |upper|) is our gap (relative to |upper - r|).

#include "fmpc/miqp/bonmin_adapter.hpp"

// Bonmin's and Ipopt's headers are old C++: silence their warnings only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wdeprecated-copy"
#pragma GCC diagnostic ignored "-Woverloaded-virtual"
#include <BonBonminSetup.hpp>
#include <BonCbc.hpp>
#include <BonTMINLP.hpp>
#pragma GCC diagnostic pop

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace fmpc::miqp {
namespace {

using Clock = std::chrono::steady_clock;
using Index = Ipopt::Index;
using Number = Ipopt::Number;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kBonminInf = 2e19;  ///< beyond nlp_lower/upper_bound_inf (1e19): no bound

struct Row {
  bool quadratic = false;  ///< wᵀJw ≤ 0 over rows [row, row + dim)
  int row = 0;
  int dim = 1;
  double lower = -kBonminInf;
  double upper = kBonminInf;
  std::vector<int> cols;  ///< Jacobian pattern (sorted)
};

class ConicMinlp final : public Bonmin::TMINLP {
 public:
  explicit ConicMinlp(const Problem& p) : p_(p), Ar_(p.A) {
    const int n = p.num_vars();
    lb_ = p.lb.size() == n ? p.lb : Eigen::VectorXd::Constant(n, -kInf);
    ub_ = p.ub.size() == n ? p.ub : Eigen::VectorXd::Constant(n, kInf);
    nonlinear_.assign(n, 0);
    is_int_.assign(n, 0);
    for (int j : p.integer_vars) is_int_[j] = 1;
    for (int col = 0; col < p.P.outerSize(); ++col)
      for (SparseMatrix::InnerIterator it(p.P, col); it; ++it)
        if (it.value() != 0.0) nonlinear_[it.row()] = nonlinear_[col] = 1;
    build_rows();
    build_hessian();
    ax_.setZero(p.num_rows());
  }

  // Outcome.
  bool finalized = false;
  SolverReturn final_status = MINLP_ERROR;
  Eigen::VectorXd x_final;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    Ipopt::TNLP::IndexStyleEnum& index_style) override {
    n = p_.num_vars();
    m = static_cast<Index>(rows_.size());
    nnz_jac_g = nnz_jac_;
    nnz_h_lag = static_cast<Index>(hess_keys_.size());
    index_style = Ipopt::TNLP::C_STYLE;
    return true;
  }

  bool get_variables_types(Index n, VariableType* types) override {
    for (Index j = 0; j < n; ++j) {
      if (!is_int_[j])
        types[j] = CONTINUOUS;
      else
        types[j] = (lb_[j] == 0.0 && ub_[j] == 1.0) ? BINARY : INTEGER;
    }
    return true;
  }

  bool get_variables_linearity(Index n, Ipopt::TNLP::LinearityType* types) override {
    for (Index j = 0; j < n; ++j)
      types[j] = nonlinear_[j] ? Ipopt::TNLP::NON_LINEAR : Ipopt::TNLP::LINEAR;
    return true;
  }

  bool get_constraints_linearity(Index m, Ipopt::TNLP::LinearityType* types) override {
    for (Index i = 0; i < m; ++i)
      types[i] = rows_[i].quadratic ? Ipopt::TNLP::NON_LINEAR : Ipopt::TNLP::LINEAR;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index j = 0; j < n; ++j) {
      x_l[j] = std::isfinite(lb_[j]) ? lb_[j] : -kBonminInf;
      x_u[j] = std::isfinite(ub_[j]) ? ub_[j] : kBonminInf;
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = rows_[i].lower;
      g_u[i] = rows_[i].upper;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (init_z || init_lambda) return false;
    if (init_x)
      for (Index j = 0; j < n; ++j) x[j] = std::clamp(0.0, lb_[j], ub_[j]);
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> xm(x, n);
    f = 0.5 * xm.dot(p_.P * xm) + p_.q.dot(xm);  // without r (see the file comment)
    return std::isfinite(f);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> xm(x, n);
    Eigen::Map<Eigen::VectorXd>(g, n) = p_.P * xm + p_.q;
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    ax_ = Ar_ * Eigen::Map<const Eigen::VectorXd>(x, n);
    for (Index i = 0; i < m; ++i) {
      const Row& r = rows_[i];
      if (!r.quadratic) {
        g[i] = ax_[r.row];
        continue;
      }
      double v = 0.0;
      for (int k = 0; k < r.dim; ++k) {
        const double w = p_.b[r.row + k] - ax_[r.row + k];
        v += (k == 0 ? -w : w) * w;
      }
      g[i] = v;
    }
    return true;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      Index e = 0;
      for (Index i = 0; i < m; ++i)
        for (int c : rows_[i].cols) {
          iRow[e] = i;
          jCol[e++] = c;
        }
      return true;
    }
    ax_ = Ar_ * Eigen::Map<const Eigen::VectorXd>(x, n);
    Index e = 0;
    for (Index i = 0; i < m; ++i) {
      const Row& r = rows_[i];
      // Linear: a_i. Quadratic: ∇(wᵀJw) = -2 A_kᵀ J w.
      for (int k = 0; k < r.dim; ++k) {
        const int row = r.row + k;
        double coef = 1.0;
        if (r.quadratic) {
          const double w = p_.b[row] - ax_[row];
          coef = -2.0 * (k == 0 ? -w : w);
        }
        for (RowMajor::InnerIterator it(Ar_, row); it; ++it) dense_[it.col()] += coef * it.value();
      }
      for (int c : r.cols) {
        values[e++] = dense_[c];
        dense_[c] = 0.0;
      }
    }
    return true;
  }

  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      const std::int64_t n = p_.num_vars();
      for (std::size_t e = 0; e < hess_keys_.size(); ++e) {
        iRow[e] = static_cast<Index>(hess_keys_[e] / n);
        jCol[e] = static_cast<Index>(hess_keys_[e] % n);
      }
      return true;
    }
    std::fill(values, values + hess_keys_.size(), 0.0);
    for (const auto& [idx, v] : hess_p_) values[idx] += obj_factor * v;
    for (const auto& [con, idx, v] : hess_soc_) values[idx] += lambda[con] * v;
    return true;
  }

  void finalize_solution(SolverReturn status, Index n, const Number* x, Number) override {
    finalized = true;
    final_status = status;
    if (x != nullptr) x_final = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

  const BranchingInfo* branchingInfo() const override { return nullptr; }
  const SosInfo* sosConstraints() const override { return nullptr; }

 private:
  using RowMajor = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

  void add_row(bool quadratic, int row, int dim, double lower, double upper) {
    Row r;
    r.quadratic = quadratic;
    r.row = row;
    r.dim = dim;
    r.lower = lower;
    r.upper = upper;
    for (int k = 0; k < dim; ++k)
      for (RowMajor::InnerIterator it(Ar_, row + k); it; ++it) r.cols.push_back(it.col());
    std::sort(r.cols.begin(), r.cols.end());
    r.cols.erase(std::unique(r.cols.begin(), r.cols.end()), r.cols.end());
    if (quadratic)
      for (int c : r.cols) nonlinear_[c] = 1;
    nnz_jac_ += static_cast<Index>(r.cols.size());
    rows_.push_back(std::move(r));
  }

  void build_rows() {
    int row = 0;
    for (const Cone& cone : p_.cones) {
      if (cone.type == ConeType::zero) {
        for (int k = 0; k < cone.dim; ++k) add_row(false, row + k, 1, p_.b[row + k], p_.b[row + k]);
      } else if (cone.type == ConeType::nonnegative) {
        for (int k = 0; k < cone.dim; ++k) add_row(false, row + k, 1, -kBonminInf, p_.b[row + k]);
      } else if (cone.dim > 0) {
        add_row(false, row, 1, -kBonminInf, p_.b[row]);  // t ≥ 0
        if (cone.dim > 1) add_row(true, row, cone.dim, -kBonminInf, 0.0);
      }
      row += cone.dim;
    }
    dense_.setZero(p_.num_vars());
  }

  /// Lower triangle of obj_factor·P + Σ λ_k 2 A_kᵀ J A_k on one union pattern.
  void build_hessian() {
    const std::int64_t n = p_.num_vars();
    std::map<std::int64_t, int> pos;
    std::vector<std::pair<std::int64_t, double>> praw;
    std::vector<std::tuple<int, std::int64_t, double>> sraw;
    for (int col = 0; col < p_.P.outerSize(); ++col)
      for (SparseMatrix::InnerIterator it(p_.P, col); it; ++it)
        if (it.row() >= col && it.value() != 0.0) {
          praw.emplace_back(it.row() * n + col, it.value());
          pos[it.row() * n + col] = 0;
        }
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      const Row& r = rows_[i];
      if (!r.quadratic) continue;
      for (int k = 0; k < r.dim; ++k) {
        const double sign = k == 0 ? -2.0 : 2.0;
        for (RowMajor::InnerIterator a(Ar_, r.row + k); a; ++a)
          for (RowMajor::InnerIterator b(Ar_, r.row + k); b; ++b)
            if (b.col() <= a.col()) {
              const std::int64_t key = a.col() * n + b.col();
              sraw.emplace_back(static_cast<int>(i), key, sign * a.value() * b.value());
              pos[key] = 0;
            }
      }
    }
    int idx = 0;
    for (auto& [key, v] : pos) {
      v = idx++;
      hess_keys_.push_back(key);
    }
    for (const auto& [key, v] : praw) hess_p_.emplace_back(pos[key], v);
    for (const auto& [con, key, v] : sraw) hess_soc_.emplace_back(con, pos[key], v);
  }

  const Problem& p_;
  RowMajor Ar_;
  Eigen::VectorXd lb_, ub_, ax_, dense_;
  std::vector<char> nonlinear_, is_int_;
  std::vector<Row> rows_;
  Index nnz_jac_ = 0;
  std::vector<std::int64_t> hess_keys_;
  std::vector<std::pair<int, double>> hess_p_;
  std::vector<std::tuple<int, int, double>> hess_soc_;
};

void validate(const BonminSettings& s) {
  auto fail = [](const std::string& field, const std::string& expected, double got) {
    std::ostringstream os;
    os << "BonminSettings." << field << ": expected " << expected << ", got " << got;
    throw std::invalid_argument(os.str());
  };
  if (!(s.rel_gap >= 0.0)) fail("rel_gap", "a value >= 0", s.rel_gap);
  if (!(s.abs_gap >= 0.0)) fail("abs_gap", "a value >= 0", s.abs_gap);
  if (!(s.integrality_tol > 0.0 && s.integrality_tol < 0.5))
    fail("integrality_tol", "a value in (0, 0.5)", s.integrality_tol);
  if (s.node_limit < 1) fail("node_limit", "at least 1", static_cast<double>(s.node_limit));
  if (!(s.time_limit_s >= 0.0)) fail("time_limit_s", "seconds >= 0", s.time_limit_s);
  if (!(s.nlp_tol > 0.0)) fail("nlp_tol", "a value > 0", s.nlp_tol);
}

}  // namespace

BnbResult solve_bonmin(const Problem& problem, const BonminSettings& settings) {
  problem.validate();
  validate(settings);
  const auto t0 = Clock::now();
  BnbResult res;
  res.objective = kInf;
  res.best_bound = -kInf;
  res.gap = kInf;
  const int n = problem.num_vars();
  try {
    Ipopt::SmartPtr<ConicMinlp> minlp = new ConicMinlp(problem);
    Bonmin::BonminSetup setup;
    setup.initializeOptionsAndJournalist();
    Ipopt::SmartPtr<Ipopt::OptionsList> opt = setup.options();
    opt->SetStringValue("bonmin.algorithm", "B-BB");
    opt->SetIntegerValue("print_level", settings.verbose ? 5 : 0);
    opt->SetIntegerValue("bonmin.bb_log_level", settings.verbose ? 1 : 0);
    opt->SetIntegerValue("bonmin.nlp_log_level", settings.verbose ? 1 : 0);
    opt->SetStringValue("sb", "yes");
    opt->SetNumericValue("tol", settings.nlp_tol);
    // Bonmin stops when upper - lower ≤ allowable_gap or ≤ allowable_fraction_gap·|upper|;
    // with the objective given without r and allowable_gap ≥ rel_gap that is our
    // upper - lower ≤ max(abs_gap, rel_gap · max(1, |upper - r|)).
    opt->SetNumericValue("bonmin.allowable_gap", std::max(settings.abs_gap, settings.rel_gap));
    opt->SetNumericValue("bonmin.allowable_fraction_gap", settings.rel_gap);
    opt->SetNumericValue("bonmin.integer_tolerance", settings.integrality_tol);
    opt->SetIntegerValue("bonmin.node_limit",
                         static_cast<int>(std::min<long>(settings.node_limit, 2000000000L)));
    if (settings.time_limit_s > 0.0)
      opt->SetNumericValue("bonmin.time_limit", settings.time_limit_s);
    setup.initialize(Ipopt::GetRawPtr(minlp));
    Bonmin::Bab bb;
    bb(setup);
    res.nodes = bb.numNodes();
    const double bound = bb.bestBound();
    const bool have_x = bb.bestSolution() != nullptr;
    if (have_x) {
      res.x = Eigen::Map<const Eigen::VectorXd>(bb.bestSolution(), n);
      res.objective = problem.objective(res.x);
      res.incumbent_updates = 1;
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const bool timed_out = settings.time_limit_s > 0.0 && elapsed >= 0.98 * settings.time_limit_s;
    switch (bb.mipStatus()) {
      case Bonmin::Bab::FeasibleOptimal:
        res.status = MipStatus::optimal;
        break;
      case Bonmin::Bab::ProvenInfeasible:
        res.status = MipStatus::infeasible;
        break;
      case Bonmin::Bab::Feasible:
        res.status = timed_out ? MipStatus::time_limit_with_solution : MipStatus::node_limit;
        break;
      case Bonmin::Bab::UnboundedOrInfeasible:
        res.status = MipStatus::unbounded;
        break;
      default:
        res.status = timed_out ? MipStatus::time_limit_no_solution : MipStatus::numerical_error;
        break;
    }
    if (res.status == MipStatus::optimal && !have_x) res.status = MipStatus::numerical_error;
    if (res.status == MipStatus::infeasible) {
      res.best_bound = kInf;
    } else if (std::isfinite(bound) && std::abs(bound) < 1e30) {
      res.best_bound = bound + problem.r;
    }
    if (res.status == MipStatus::unbounded) res.best_bound = -kInf;
    if (have_x) {
      if (res.status == MipStatus::optimal && !(res.best_bound <= res.objective))
        res.best_bound = std::min(res.best_bound, res.objective);
      res.gap = std::max(0.0, (res.objective - res.best_bound) /
                                  std::max(1.0, std::abs(res.objective - problem.r)));
    }
  } catch (...) {  // CoinError, Bonmin's UnsolvedError, TNLPSolver errors, std::exception
    res.status = MipStatus::numerical_error;
  }
  res.solve_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return res;
}

}  // namespace fmpc::miqp
