/// @file qp.cpp
/// The QP and file solves of the Python module (qp.hpp).
#include "qp.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fmpc/miqp/active_set.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/miqp/status.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace fmpc::python {
namespace {

[[noreturn]] void size_error(const std::string& field, const std::string& expected, long got) {
  throw std::invalid_argument(field + ": expected " + expected + ", got " + std::to_string(got));
}

void check_rows(const std::string& matrix, const miqp::SparseMatrix& M, const std::string& vec,
                Eigen::Index vec_size, Eigen::Index n) {
  if (M.rows() == 0 && M.cols() == 0) {
    if (vec_size != 0) size_error(vec, "no entries without " + matrix, vec_size);
    return;
  }
  if (M.cols() != n) size_error(matrix, std::to_string(n) + " columns", M.cols());
  if (vec_size != M.rows()) size_error(vec, std::to_string(M.rows()) + " entries", vec_size);
}

}  // namespace

QpSolver parse_qp_solver(std::string_view name) {
  if (name == "ipm") return QpSolver::ipm;
  if (name == "active_set" || name == "active-set") return QpSolver::active_set;
  if (name == "ipopt") return QpSolver::ipopt;
  throw std::invalid_argument("solver: expected \"ipm\", \"active_set\" or \"ipopt\", got \"" +
                              std::string(name) + "\"");
}

miqp::Problem qp_problem(const miqp::SparseMatrix& P, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const miqp::SparseMatrix& G, const Eigen::Ref<const Eigen::VectorXd>& h,
                         const miqp::SparseMatrix& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                         const Eigen::Ref<const Eigen::VectorXd>& lb,
                         const Eigen::Ref<const Eigen::VectorXd>& ub) {
  const Eigen::Index n = q.size();
  if (P.rows() != n || P.cols() != n)
    throw std::invalid_argument("P: expected " + std::to_string(n) + " x " + std::to_string(n) +
                                " (the size of q), got " + std::to_string(P.rows()) + " x " +
                                std::to_string(P.cols()));
  check_rows("A", A, "b", b.size(), n);
  check_rows("G", G, "h", h.size(), n);
  if (lb.size() != 0 && lb.size() != n) size_error("lb", std::to_string(n) + " entries", lb.size());
  if (ub.size() != 0 && ub.size() != n) size_error("ub", std::to_string(n) + " entries", ub.size());

  miqp::Problem p;
  p.P = P;
  p.q = q;
  const Eigen::Index m_eq = A.rows(), m_in = G.rows();
  p.A.resize(m_eq + m_in, n);
  p.b.resize(m_eq + m_in);
  if (m_eq + m_in > 0) {
    // Stack [A; G] column by column (CSC), rows of A first.
    p.A.reserve(A.nonZeros() + G.nonZeros());
    for (Eigen::Index j = 0; j < n; ++j) {
      p.A.startVec(j);
      if (m_eq > 0)
        for (miqp::SparseMatrix::InnerIterator it(A, j); it; ++it)
          p.A.insertBack(it.row(), j) = it.value();
      if (m_in > 0)
        for (miqp::SparseMatrix::InnerIterator it(G, j); it; ++it)
          p.A.insertBack(m_eq + it.row(), j) = it.value();
    }
    p.A.finalize();
    p.b.head(m_eq) = b;
    p.b.tail(m_in) = h;
  }
  if (m_eq > 0) p.cones.push_back({miqp::ConeType::zero, static_cast<int>(m_eq)});
  if (m_in > 0) p.cones.push_back({miqp::ConeType::nonnegative, static_cast<int>(m_in)});
  if (lb.size() != 0 || ub.size() != 0) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    p.lb = lb.size() != 0 ? Eigen::VectorXd(lb) : Eigen::VectorXd::Constant(n, -inf);
    p.ub = ub.size() != 0 ? Eigen::VectorXd(ub) : Eigen::VectorXd::Constant(n, inf);
  }
  return p;
}

QpSolution solve_convex_problem(const miqp::Problem& problem, int m_eq, QpSolver solver,
                                double time_limit_s) {
  const auto t0 = std::chrono::steady_clock::now();
  miqp::Result r;
  switch (solver) {
    case QpSolver::ipm: {
      miqp::IpmSettings s;
      s.time_limit_s = time_limit_s;
      r = miqp::solve_ipm(problem, s);
      break;
    }
    case QpSolver::active_set:
      r = miqp::solve_active_set(problem);
      break;
    case QpSolver::ipopt: {
      miqp::IpoptSettings s;
      s.time_limit_s = time_limit_s;
      r = miqp::solve_ipopt(problem, s);
      break;
    }
  }
  QpSolution out;
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.solver = solver == QpSolver::ipm ? "ipm" : solver == QpSolver::ipopt ? "ipopt" : "active_set";
  out.status = std::string(miqp::to_string(r.status));
  out.x = std::move(r.x);
  const Eigen::Index m = r.z.size();
  if (m_eq >= 0 && m_eq <= m) {
    out.y = r.z.head(m_eq);
    out.z = r.z.tail(m - m_eq);
  } else {
    out.z = std::move(r.z);
  }
  out.z_box = std::move(r.y);
  // A certificate is a direction, not a point: the objective is then +inf / -inf.
  if (r.status == miqp::Status::primal_infeasible) {
    out.objective = std::numeric_limits<double>::infinity();
  } else if (r.status == miqp::Status::dual_infeasible) {
    out.objective = -std::numeric_limits<double>::infinity();
  } else {
    out.objective = out.x.size() == problem.num_vars() ? problem.objective(out.x) : NAN;
  }
  out.iterations = r.info.iterations;
  out.setup_time_s = r.info.setup_time_s;
  out.solve_time_s = r.info.solve_time_s;
  out.primal_residual = r.info.primal_residual;
  out.dual_residual = r.info.dual_residual;
  out.duality_gap = r.info.duality_gap;
  return out;
}

QpSolution solve_qp(const miqp::SparseMatrix& P, const Eigen::Ref<const Eigen::VectorXd>& q,
                    const miqp::SparseMatrix& G, const Eigen::Ref<const Eigen::VectorXd>& h,
                    const miqp::SparseMatrix& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                    const Eigen::Ref<const Eigen::VectorXd>& lb,
                    const Eigen::Ref<const Eigen::VectorXd>& ub, QpSolver solver) {
  const miqp::Problem p = qp_problem(P, q, G, h, A, b, lb, ub);
  return solve_convex_problem(p, static_cast<int>(A.rows()), solver);
}

QpSolution solve_file(const std::string& path, const std::string& solver,
                      std::optional<double> time_limit_s) {
  miqp::Problem problem = miqp::read_problem(path);
  problem.validate();
  const double limit = time_limit_s.value_or(0.0);
  if (limit < 0.0)
    throw std::invalid_argument("time_limit: expected seconds >= 0, got " + std::to_string(limit));
  const bool integers = !problem.integer_vars.empty();
  if (solver == "bnb" || (integers && solver.empty())) {
    miqp::BnbSettings s;
    s.time_limit_s = limit;
    const auto t0 = std::chrono::steady_clock::now();
    miqp::BnbResult r = miqp::solve_bnb(problem, s);
    QpSolution out;
    out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.solver = "bnb";
    out.mixed_integer = true;
    out.status = std::string(miqp::to_string(r.status));
    out.objective = r.x.size() == problem.num_vars() ? problem.objective(r.x)
                                                     : std::numeric_limits<double>::infinity();
    out.x = std::move(r.x);
    out.gap = r.gap;
    out.best_bound = r.best_bound;
    out.nodes = r.nodes;
    out.relaxations = r.relaxations;
    out.solve_time_s = r.solve_time_s;
    out.iterations = static_cast<int>(r.relaxations);
    return out;
  }
  if (integers)
    throw std::invalid_argument(path + ": has " + std::to_string(problem.integer_vars.size()) +
                                " integer variables: expected solver \"bnb\" (or None), got \"" +
                                solver + "\"");
  // A file's rows keep their own order and cones: z holds every row's dual.
  return solve_convex_problem(problem, -1, parse_qp_solver(solver.empty() ? "ipm" : solver), limit);
}

}  // namespace fmpc::python
