// Exact-rotation polish of an MPC solution with Ipopt (see polish.hpp).
#include "fmpc/mpc/polish.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

namespace fmpc::mpc {
namespace {

// One kept constraint: linear g = b − a·x (zero or ≥ 0), the cone g = t² − ‖u‖² ≥ 0 over the
// rows of one second-order block, or the trigonometric c − cos θ = 0 / s − sin θ = 0.
struct Constraint {
  enum Kind { linear_eq, linear_ge, cone, cos_eq, sin_eq } kind = linear_eq;
  std::vector<int> rows;     // problem rows (one for linear, the block for a cone)
  int var = -1, theta = -1;  // trig: the c or s variable and θ (reduced indices)
};

class PolishNlp : public Ipopt::TNLP {
 public:
  PolishNlp(const MpcProblem& mpc, const Eigen::VectorXd& x0) : mp_(mpc), full_(x0) {
    const miqp::Problem& p = mpc.problem;
    const int n = p.num_vars();
    std::set<int> ints(p.integer_vars.begin(), p.integer_vars.end());
    to_full_.clear();
    to_red_.assign(static_cast<std::size_t>(n), -1);
    for (int j = 0; j < n; ++j) {
      if (ints.count(j)) continue;
      to_red_[static_cast<std::size_t>(j)] = static_cast<int>(to_full_.size());
      to_full_.push_back(j);
    }
    // Dense rows of A (small problems).
    Arow_ = Eigen::MatrixXd(p.A);
    // Rows of the piecewise sin/cos to drop: any row with a binary, and any row whose variables
    // are only one step's θ, c, s (e.g. the segment chords whose tightest big-M is zero: valid
    // outer rows for the piecewise functions, but they cut off the exact cos/sin near the
    // segment middles).
    std::vector<int> trig_group(static_cast<std::size_t>(n), -1);
    for (std::size_t i = 0; i < mpc.steps.size(); ++i) {
      const StepVars& v = mpc.steps[i];
      if (v.c < 0) continue;
      for (int j : {v.theta, v.c, v.s})
        trig_group[static_cast<std::size_t>(j)] = static_cast<int>(i);
    }
    std::vector<bool> has_binary(static_cast<std::size_t>(p.num_rows()), false);
    for (int r = 0; r < p.num_rows(); ++r) {
      for (int j : p.integer_vars) {
        if (Arow_(r, j) != 0.0) has_binary[static_cast<std::size_t>(r)] = true;
      }
      int group = -2;
      bool only_trig = true, has_cs = false;
      for (int j = 0; j < n; ++j) {
        if (Arow_(r, j) == 0.0) continue;
        const int g = trig_group[static_cast<std::size_t>(j)];
        if (g < 0 || (group != -2 && g != group)) only_trig = false;
        group = g;
        const StepVars* sv = g >= 0 ? &mpc.steps[static_cast<std::size_t>(g)] : nullptr;
        if (sv && (j == sv->c || j == sv->s)) has_cs = true;
      }
      if (only_trig && has_cs) has_binary[static_cast<std::size_t>(r)] = true;
    }
    int row = 0;
    for (const miqp::Cone& c : p.cones) {
      if (c.type == miqp::ConeType::second_order) {
        bool any = false;
        Constraint k;
        k.kind = Constraint::cone;
        for (int i = 0; i < c.dim; ++i) {
          any = any || has_binary[static_cast<std::size_t>(row + i)];
          k.rows.push_back(row + i);
        }
        if (!any) {
          cons_.push_back(k);
          Constraint t;  // t ≥ 0 selects the right half of the double cone
          t.kind = Constraint::linear_ge;
          t.rows = {row};
          cons_.push_back(t);
        }
      } else {
        for (int i = 0; i < c.dim; ++i) {
          if (has_binary[static_cast<std::size_t>(row + i)]) continue;
          Constraint k;
          k.kind = c.type == miqp::ConeType::zero ? Constraint::linear_eq : Constraint::linear_ge;
          k.rows = {row + i};
          cons_.push_back(k);
        }
      }
      row += c.dim;
    }
    for (const StepVars& v : mpc.steps) {
      if (v.c < 0) continue;
      cons_.push_back({Constraint::cos_eq,
                       {},
                       to_red_[static_cast<std::size_t>(v.c)],
                       to_red_[static_cast<std::size_t>(v.theta)]});
      cons_.push_back({Constraint::sin_eq,
                       {},
                       to_red_[static_cast<std::size_t>(v.s)],
                       to_red_[static_cast<std::size_t>(v.theta)]});
    }
    P_ = Eigen::MatrixXd(p.P);
  }

  Eigen::VectorXd result;
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = nr();
    m = static_cast<Ipopt::Index>(cons_.size());
    nnz_jac = n * m;
    nnz_h = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    const miqp::Problem& p = mp_.problem;
    for (Ipopt::Index i = 0; i < n; ++i) {
      const int j = to_full_[static_cast<std::size_t>(i)];
      xl[i] = p.lb.size() ? std::max(p.lb[j], -1e19) : -1e19;
      xu[i] = p.ub.size() ? std::min(p.ub[j], 1e19) : 1e19;
    }
    for (Ipopt::Index k = 0; k < m; ++k) {
      const Constraint& c = cons_[static_cast<std::size_t>(k)];
      const bool eq = c.kind == Constraint::linear_eq || c.kind == Constraint::cos_eq ||
                      c.kind == Constraint::sin_eq;
      gl[k] = 0.0;
      gu[k] = eq ? 0.0 : 1e19;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x) {
      for (Ipopt::Index i = 0; i < n; ++i) x[i] = full_[to_full_[static_cast<std::size_t>(i)]];
    }
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    const Eigen::VectorXd z = full(x);
    f = 0.5 * z.dot(P_ * z) + mp_.problem.q.dot(z) + mp_.problem.r;
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    const Eigen::VectorXd z = full(x);
    const Eigen::VectorXd gr = P_ * z + mp_.problem.q;
    for (Ipopt::Index i = 0; i < n; ++i) g[i] = gr[to_full_[static_cast<std::size_t>(i)]];
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m,
              Ipopt::Number* g) override {
    const Eigen::VectorXd z = full(x);
    for (Ipopt::Index k = 0; k < m; ++k) g[k] = value(cons_[static_cast<std::size_t>(k)], z, x);
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Index,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (values == nullptr) {
      for (Ipopt::Index k = 0; k < m; ++k) {
        for (Ipopt::Index i = 0; i < n; ++i) {
          iRow[k * n + i] = k;
          jCol[k * n + i] = i;
        }
      }
      return true;
    }
    const Eigen::VectorXd z = full(x);
    for (Ipopt::Index k = 0; k < m; ++k) {
      const Constraint& c = cons_[static_cast<std::size_t>(k)];
      Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
      switch (c.kind) {
        case Constraint::linear_eq:
        case Constraint::linear_ge:
          d = -reduce(Arow_.row(c.rows[0]).transpose());
          break;
        case Constraint::cone: {
          // g = t² − Σ u², t = b_0 − a_0·x, u_i = b_i − a_i·x.
          const double t = slack(c.rows[0], z);
          d = -2.0 * t * reduce(Arow_.row(c.rows[0]).transpose());
          for (std::size_t i = 1; i < c.rows.size(); ++i) {
            d += 2.0 * slack(c.rows[i], z) * reduce(Arow_.row(c.rows[i]).transpose());
          }
          break;
        }
        case Constraint::cos_eq:
          d[c.var] = 1.0;
          d[c.theta] = std::sin(x[c.theta]);
          break;
        case Constraint::sin_eq:
          d[c.var] = 1.0;
          d[c.theta] = -std::cos(x[c.theta]);
          break;
      }
      for (Ipopt::Index i = 0; i < n; ++i) values[k * n + i] = d[i];
    }
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number obj_factor,
              Ipopt::Index m, const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (values == nullptr) {
      Ipopt::Index e = 0;
      for (Ipopt::Index i = 0; i < n; ++i) {
        for (Ipopt::Index j = 0; j <= i; ++j) {
          iRow[e] = i;
          jCol[e] = j;
          ++e;
        }
      }
      return true;
    }
    Eigen::MatrixXd H = obj_factor * reduce2(P_);
    for (Ipopt::Index k = 0; k < m; ++k) {
      const Constraint& c = cons_[static_cast<std::size_t>(k)];
      if (c.kind == Constraint::cone) {
        const Eigen::VectorXd a0 = reduce(Arow_.row(c.rows[0]).transpose());
        Eigen::MatrixXd h = 2.0 * a0 * a0.transpose();
        for (std::size_t i = 1; i < c.rows.size(); ++i) {
          const Eigen::VectorXd ai = reduce(Arow_.row(c.rows[i]).transpose());
          h -= 2.0 * ai * ai.transpose();
        }
        H += lambda[k] * h;
      } else if (c.kind == Constraint::cos_eq) {
        H(c.theta, c.theta) += lambda[k] * std::cos(x[c.theta]);
      } else if (c.kind == Constraint::sin_eq) {
        H(c.theta, c.theta) += lambda[k] * std::sin(x[c.theta]);
      }
    }
    Ipopt::Index e = 0;
    for (Ipopt::Index i = 0; i < n; ++i) {
      for (Ipopt::Index j = 0; j <= i; ++j) values[e++] = H(i, j);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn st, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status = st;
    (void)n;
    result = full(x);
  }

 private:
  Ipopt::Index nr() const { return static_cast<Ipopt::Index>(to_full_.size()); }
  Eigen::VectorXd full(const Ipopt::Number* x) const {
    Eigen::VectorXd z = full_;
    for (std::size_t i = 0; i < to_full_.size(); ++i) z[to_full_[i]] = x[i];
    return z;
  }
  Eigen::VectorXd reduce(const Eigen::VectorXd& v) const {
    Eigen::VectorXd r(nr());
    for (std::size_t i = 0; i < to_full_.size(); ++i)
      r[static_cast<Eigen::Index>(i)] = v[to_full_[i]];
    return r;
  }
  Eigen::MatrixXd reduce2(const Eigen::MatrixXd& M) const {
    Eigen::MatrixXd r(nr(), nr());
    for (std::size_t i = 0; i < to_full_.size(); ++i) {
      for (std::size_t j = 0; j < to_full_.size(); ++j) {
        r(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = M(to_full_[i], to_full_[j]);
      }
    }
    return r;
  }
  double slack(int row, const Eigen::VectorXd& z) const {
    return mp_.problem.b[row] - Arow_.row(row).dot(z);
  }
  double value(const Constraint& c, const Eigen::VectorXd& z, const Ipopt::Number* x) const {
    switch (c.kind) {
      case Constraint::linear_eq:
      case Constraint::linear_ge:
        return slack(c.rows[0], z);
      case Constraint::cone: {
        const double t = slack(c.rows[0], z);
        double g = t * t;
        for (std::size_t i = 1; i < c.rows.size(); ++i) g -= std::pow(slack(c.rows[i], z), 2);
        return g;
      }
      case Constraint::cos_eq:
        return x[c.var] - std::cos(x[c.theta]);
      case Constraint::sin_eq:
        return x[c.var] - std::sin(x[c.theta]);
    }
    return 0.0;
  }

  const MpcProblem& mp_;
  Eigen::VectorXd full_;
  std::vector<int> to_full_;
  std::vector<int> to_red_;
  Eigen::MatrixXd Arow_;
  Eigen::MatrixXd P_;
  std::vector<Constraint> cons_;

 public:
  // Worst violation of the kept constraints at a full vector (cones measured as t − ‖u‖).
  double violation(const Eigen::VectorXd& z) const {
    double v = 0.0;
    for (const Constraint& c : cons_) {
      if (c.kind == Constraint::linear_eq) v = std::max(v, std::abs(slack(c.rows[0], z)));
      if (c.kind == Constraint::linear_ge) v = std::max(v, -slack(c.rows[0], z));
      if (c.kind == Constraint::cone) {
        double u = 0.0;
        for (std::size_t i = 1; i < c.rows.size(); ++i) u += std::pow(slack(c.rows[i], z), 2);
        v = std::max(v, std::sqrt(u) - slack(c.rows[0], z));
      }
    }
    return v;
  }
};

double trig_error(const MpcProblem& mp, const Eigen::VectorXd& x) {
  double e = 0.0;
  for (const StepVars& v : mp.steps) {
    if (v.c < 0) continue;
    e = std::max(e, std::abs(x[v.c] - std::cos(x[v.theta])));
    e = std::max(e, std::abs(x[v.s] - std::sin(x[v.theta])));
  }
  return e;
}

}  // namespace

PolishResult polish_exact_rotation(const MpcProblem& mpc, const MpcSolution& solution,
                                   const PolishSettings& settings) {
  if (solution.x.size() != mpc.problem.num_vars()) {
    throw std::invalid_argument("solution.x: expected " + std::to_string(mpc.problem.num_vars()) +
                                " entries, got " + std::to_string(solution.x.size()));
  }
  PolishResult out;
  out.objective_piecewise = mpc.problem.objective(solution.x);
  out.max_trig_error_before = trig_error(mpc, solution.x);
  Ipopt::SmartPtr<PolishNlp> nlp = new PolishNlp(mpc, solution.x);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", settings.tol);
  app->Options()->SetIntegerValue("max_iter", settings.max_iterations);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetNumericValue("bound_push", 1e-10);
  app->Options()->SetNumericValue("bound_frac", 1e-10);
  app->Options()->SetNumericValue("mu_init", 1e-6);
  Ipopt::ApplicationReturnStatus st = Ipopt::Internal_Error;
  try {
    st = app->Initialize();
    if (st == Ipopt::Solve_Succeeded) st = app->OptimizeTNLP(nlp);
  } catch (...) {
    st = Ipopt::Internal_Error;
  }
  out.success = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
  out.status = out.success ? (st == Ipopt::Solve_Succeeded ? "solved" : "acceptable")
                           : "failed (" + std::to_string(static_cast<int>(st)) + ")";
  if (IsValid(app->Statistics())) out.iterations = app->Statistics()->IterationCount();
  out.x = nlp->result.size() == solution.x.size() ? nlp->result : solution.x;
  out.objective_exact = mpc.problem.objective(out.x);
  out.max_trig_error_after = trig_error(mpc, out.x);
  out.max_cone_violation = nlp->violation(out.x);
  for (std::size_t i = 0; i < mpc.steps.size(); ++i) {
    const StepVars& v = mpc.steps[i];
    out.steps.emplace_back(out.x[v.px], out.x[v.py]);
    out.yaws.push_back(out.x[v.theta]);
    out.max_step_change =
        std::max(out.max_step_change, (out.steps.back() - solution.steps[i]).norm());
    out.max_yaw_change = std::max(out.max_yaw_change, std::abs(out.yaws.back() - solution.yaws[i]));
  }
  return out;
}

}  // namespace fmpc::mpc
