#include "fmpc/experiments/demo.hpp"

#include <cmath>
#include <iomanip>
#include <ostream>
#include <string>

#include "fmpc/experiments/convex_solvers.hpp"

namespace fmpc::experiments {
namespace {

using miqp::ConeType;
using miqp::SparseMatrix;

SparseMatrix sparse(const Eigen::MatrixXd& M) {
  SparseMatrix S = M.sparseView(0.0, 0.0);
  S.makeCompressed();
  return S;
}

// Lens geometry shared by the SOCP and its closed-form answer: two circles of radius R with
// centres on the y axis, desired step outside both.
constexpr double kRadius = 0.45;
const Eigen::Vector2d kCentre1(0.0, -0.25);
const Eigen::Vector2d kCentre2(0.0, 0.15);
const Eigen::Vector2d kDesired(0.55, 0.05);

}  // namespace

miqp::Problem demo_feedback_qp() {
  // Variables v = (δx, δy, κx, κy, Δfx, Δfy). The ICP error e must be cancelled by the
  // feedback: δ + κ + γΔf = k·e (soft, as a quadratic penalty), CoP in a foot box, CMP offset in
  // a box, step adjustment in a box. Weights as the dissertation's feedback QP orders them: CoP
  // cheapest, angular momentum dearer, step adjustment dearest.
  const Eigen::Vector2d e(0.09, -0.04);  // ICP error times the feedback gain [m]
  const double gamma = 0.35;             // step-adjustment multiplier
  const double w_track = 1e3, w_cop = 1.0, w_cmp = 10.0, w_step = 50.0;
  Eigen::MatrixXd M(2, 6);
  M << 1, 0, 1, 0, gamma, 0, 0, 1, 0, 1, 0, gamma;
  Eigen::MatrixXd P = w_track * M.transpose() * M;
  P.diagonal() += Eigen::VectorXd(
      (Eigen::VectorXd(6) << w_cop, w_cop, w_cmp, w_cmp, w_step, w_step).finished());
  const Eigen::VectorXd q = -w_track * M.transpose() * e;
  const Eigen::Vector<double, 6> limit(0.04, 0.03, 0.02, 0.02, 0.15, 0.10);
  Eigen::MatrixXd A(12, 6);
  A << Eigen::MatrixXd::Identity(6, 6), -Eigen::MatrixXd::Identity(6, 6);
  Eigen::VectorXd b(12);
  b << limit, limit;
  miqp::ProblemBuilder builder(6);
  builder.set_objective(sparse(P), q, 0.5 * w_track * e.squaredNorm());
  builder.add_rows(ConeType::nonnegative, sparse(A), b);
  miqp::Problem p = builder.build();
  p.name = "icp_feedback_qp";
  return p;
}

miqp::Problem demo_reachability_socp() {
  // minimize ½‖p - p_d‖²  s.t. ‖p - c_i‖ ≤ R (i = 1, 2): s = (R, p - c_i) - (0, ...)
  // written as s = b - A p with b = (R, -c_i), A = [0; -I].
  miqp::ProblemBuilder builder(2);
  builder.set_objective(sparse(Eigen::MatrixXd::Identity(2, 2)), -kDesired,
                        0.5 * kDesired.squaredNorm());
  for (const Eigen::Vector2d& c : {kCentre1, kCentre2}) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 2);
    A.bottomRows(2) = -Eigen::MatrixXd::Identity(2, 2);
    Eigen::VectorXd b(3);
    b << kRadius, -c;
    builder.add_rows(ConeType::second_order, sparse(A), b);
  }
  miqp::Problem p = builder.build();
  p.name = "reachability_socp";
  return p;
}

miqp::Problem demo_infeasible_qp() {
  miqp::ProblemBuilder builder(2);
  builder.set_objective(sparse(Eigen::MatrixXd::Identity(2, 2)), Eigen::VectorXd::Zero(2));
  Eigen::MatrixXd A(2, 2);
  A << -1, -1, 1, 1;
  builder.add_rows(ConeType::nonnegative, sparse(A), Eigen::Vector2d(-2.0, 1.0));
  miqp::Problem p = builder.build();
  p.name = "infeasible_qp";
  return p;
}

namespace {

// Closed form of the lens projection: the desired point lies outside both discs and, by the
// geometry chosen, its projection onto the lens is the lens corner nearest to it or the
// projection onto one circle when that lies inside the other.
Eigen::Vector2d lens_projection() {
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d c = k == 0 ? kCentre1 : kCentre2;
    const Eigen::Vector2d other = k == 0 ? kCentre2 : kCentre1;
    const Eigen::Vector2d p = c + kRadius * (kDesired - c).normalized();
    if ((p - other).norm() <= kRadius) return p;
  }
  // Corner: intersection of the two circles on the side of the desired point.
  const Eigen::Vector2d mid = 0.5 * (kCentre1 + kCentre2);
  const double half = 0.5 * (kCentre2 - kCentre1).norm();
  const double h = std::sqrt(kRadius * kRadius - half * half);
  const Eigen::Vector2d axis = (kCentre2 - kCentre1).normalized();
  const Eigen::Vector2d normal(-axis.y(), axis.x());
  const Eigen::Vector2d a = mid + h * normal, b = mid - h * normal;
  return (a - kDesired).norm() < (b - kDesired).norm() ? a : b;
}

}  // namespace

int run_solver_demo(std::ostream& out) {
  struct Case {
    miqp::Problem problem;
    bool expect_solution;
    double reference;  // NaN: no closed form
  };
  const Eigen::Vector2d lens = lens_projection();
  const Case cases[] = {
      {demo_feedback_qp(), true, NAN},
      {demo_reachability_socp(), true, 0.5 * (lens - kDesired).squaredNorm()},
      {demo_infeasible_qp(), false, NAN},
  };
  out << "FootstepMPC solver demo: each embedded problem solved by every convex solver\n\n";
  out << std::left << std::setw(20) << "problem" << std::setw(12) << "solver" << std::setw(19)
      << "status" << std::right << std::setw(16) << "objective" << std::setw(7) << "iters"
      << std::setw(12) << "time_us"
      << "\n";
  bool all_ok = true;
  for (const Case& c : cases) {
    double first_objective = NAN;
    for (ConvexSolver solver : {ConvexSolver::ipm, ConvexSolver::active_set, ConvexSolver::ipopt}) {
      out << std::left << std::setw(20) << c.problem.name << std::setw(12) << to_string(solver);
      try {
        const ConvexRun run = solve_convex(c.problem, solver, {});
        const bool solved = miqp::has_solution(run.result.status);
        const double obj = solved ? c.problem.objective(run.result.x) : NAN;
        out << std::setw(19) << miqp::to_string(run.result.status) << std::right << std::setw(16)
            << std::setprecision(9) << obj << std::setw(7) << run.result.info.iterations
            << std::setw(12) << std::setprecision(4) << 1e6 * run.wall_time_s << "\n";
        bool ok = solved == c.expect_solution;
        if (c.expect_solution && solved) {
          if (std::isnan(first_objective)) first_objective = obj;
          ok = ok && std::abs(obj - first_objective) <= 1e-6 * std::max(1.0, std::abs(obj));
          if (!std::isnan(c.reference))
            ok = ok && std::abs(obj - c.reference) <= 1e-6 * std::max(1.0, std::abs(c.reference));
        }
        all_ok = all_ok && ok;
      } catch (const std::invalid_argument& e) {
        // The active set takes only strictly convex QPs without cones: a refusal is its answer.
        out << std::setw(19) << "refused"
            << "  (" << e.what() << ")\n";
        if (solver != ConvexSolver::active_set) all_ok = false;
      }
    }
    if (!std::isnan(c.reference))
      out << std::left << std::setw(20) << "" << std::setw(12) << "closed form" << std::setw(19)
          << "" << std::right << std::setw(16) << std::setprecision(9) << c.reference << "\n";
  }
  out << "\n"
      << (all_ok ? "all solvers agree with each other and with the closed form"
                 : "MISMATCH: some solver disagreed (see above)")
      << "\n";
  return all_ok ? 0 : 1;
}

}  // namespace fmpc::experiments
