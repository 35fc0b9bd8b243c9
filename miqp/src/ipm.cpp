/// @file ipm.cpp
/// Primal-dual interior point for QPs with second-order cones on the homogeneous embedding of
/// Clarabel (Goulart & Chen 2024, "Clarabel: An interior-point solver for conic programs with
/// quadratic objectives", sec. 2-4), Mehrotra predictor-corrector with NT scaling (CVXOPT, ECOS).
/// The derivation is written out in docs/miqp_ipm.md.

#include "fmpc/miqp/ipm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cones.hpp"
#include "equilibration.hpp"
#include "fmpc/miqp/refuse.hpp"
#include "kkt.hpp"

namespace fmpc::miqp {

namespace {

using Clock = std::chrono::steady_clock;
using detail::ConeBlock;
using detail::ConeSet;
using detail::Equilibration;
using detail::KktSystem;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kStepFraction = 0.99;
constexpr int kStallWindow = 25;  ///< iterations without halving the distance to tolerance
/// Iterations allowed after the equilibrated problem meets the tolerances for the original rows
/// and columns to meet theirs; then the solve ends almost_solved.
constexpr int kUnscaledWindow = 10;
constexpr double kRetryRegFactor = 1e-4;  ///< static regularization of the second attempt, relative

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void validate_settings(const IpmSettings& s) {
  auto nonneg = [](const char* name, double v) {
    if (!(v >= 0.0) || !std::isfinite(v))
      refuse(std::string("IpmSettings::") + name, "a finite value >= 0", v);
  };
  auto positive = [](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v))
      refuse(std::string("IpmSettings::") + name, "a finite value > 0", v);
  };
  nonneg("eps_abs", s.eps_abs);
  nonneg("eps_rel", s.eps_rel);
  if (s.eps_abs == 0.0 && s.eps_rel == 0.0)
    refuse("IpmSettings::eps_abs", "eps_abs or eps_rel > 0", 0);
  positive("eps_infeasible", s.eps_infeasible);
  nonneg("reduced_eps_abs", s.reduced_eps_abs);
  nonneg("reduced_eps_rel", s.reduced_eps_rel);
  if (s.max_iterations < 0) refuse("IpmSettings::max_iterations", "a value >= 0", s.max_iterations);
  if (std::isnan(s.time_limit_s)) refuse("IpmSettings::time_limit_s", "a number", s.time_limit_s);
  if (std::isnan(s.dual_cutoff))
    refuse("IpmSettings::dual_cutoff", "a number or +inf", s.dual_cutoff);
  if (s.equilibrate_iterations < 0) {
    refuse("IpmSettings::equilibrate_iterations", "a value >= 0", s.equilibrate_iterations);
  }
  nonneg("static_regularization", s.static_regularization);
  positive("dynamic_regularization_eps", s.dynamic_regularization_eps);
  positive("dynamic_regularization_delta", s.dynamic_regularization_delta);
  if (s.max_refinement_steps < 0) {
    refuse("IpmSettings::max_refinement_steps", "a value >= 0", s.max_refinement_steps);
  }
  nonneg("refinement_reltol", s.refinement_reltol);
  if (s.dense_threshold < 0)
    refuse("IpmSettings::dense_threshold", "a value >= 0", s.dense_threshold);
}

void check_finite(const char* field, const Eigen::Ref<const Eigen::VectorXd>& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) refuse(field, "finite entries", v[i]);
  }
}

// y = M x for a CSC matrix (no allocation).
void csc_mul(const SparseMatrix& M, const double* x, double* y) {
  const int rows = static_cast<int>(M.rows());
  std::fill(y, y + rows, 0.0);
  const int* cp = M.outerIndexPtr();
  const int* ri = M.innerIndexPtr();
  const double* v = M.valuePtr();
  for (int j = 0; j < M.outerSize(); ++j) {
    const double xj = x[j];
    if (xj == 0.0) continue;
    for (int p = cp[j]; p < cp[j + 1]; ++p) y[ri[p]] += v[p] * xj;
  }
}

// y = Mᵀ x for a CSC matrix (no allocation).
void csc_mul_t(const SparseMatrix& M, const double* x, double* y) {
  const int* cp = M.outerIndexPtr();
  const int* ri = M.innerIndexPtr();
  const double* v = M.valuePtr();
  for (int j = 0; j < M.outerSize(); ++j) {
    double acc = 0.0;
    for (int p = cp[j]; p < cp[j + 1]; ++p) acc += v[p] * x[ri[p]];
    y[j] = acc;
  }
}

// max_i |v_i / d_i|
double scaled_inf_norm(const Eigen::VectorXd& v, const Eigen::VectorXd& d) {
  double r = 0.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) r = std::max(r, std::abs(v[i] / d[i]));
  return r;
}

}  // namespace

struct Ipm::Impl {
  IpmSettings settings;
  Result result;
  Result backup;  ///< first attempt's result while a retry runs (preallocated)
  bool ready = false;

  // Sizes: n variables, m original rows, M = m + bound rows, N = n + M.
  int n = 0, m = 0, M = 0, N = 0;
  std::vector<int> ub_var, lb_var;  // variables with finite bounds, in row order
  double r = 0.0;

  // Scaled, bound-augmented data.
  SparseMatrix P, A;
  Eigen::VectorXd q, b;
  Equilibration eq;
  std::vector<Cone> cone_list;  ///< the problem's cones and the bound rows' block
  ConeSet cones;
  KktSystem kkt;
  bool has_quadratic = false;
  // Small dense problems on the dense KKT path: A and P also held densely, so the residual
  // products are GEMVs instead of indirect CSC loops.
  bool dense_products = false;
  Eigen::MatrixXd Adense, Pdense;

  // Iterate and workspace (scaled space).
  Eigen::VectorXd x, z, s;
  double tau = 1.0, kappa = 1.0;
  Eigen::VectorXd Px, Ax, Atz, rx, rz;
  double rtau = 0.0;
  Eigen::VectorXd rhs, rhs2, sol1, sol2;
  Eigen::VectorXd dx, dz, ds;
  double dtau = 0.0, dkappa = 0.0;
  Eigen::VectorXd dz_aff_w, ds_aff_winv, dvec, wlds, t1, t2, zaug, saug;
  Eigen::VectorXd abs_px, abs_atz;  // |P̃||x̃| and |Ã|ᵀ|z̃| for the per-column test

  // Per-iteration metrics on the unscaled problem.
  struct Metrics {
    double pres = 0, dres = 0, pobj = 0, dobj = 0, gap = 0;
    double pres_ref = 0, dres_ref = 0;
    double xPx = 0, qx = 0, bz = 0;
    // The same residuals in the equilibrated space (what the iteration itself drives to zero).
    double spres = 0, sdres = 0, spres_ref = 0, sdres_ref = 0;
  } met;
  double normb = 0, normq = 0;
  double setup_time = 0;

  void build(const Problem& problem);
  void compute_residuals();
  /// Largest ratio over the rows of the original problem of |(Ax + s - b)_i| to
  /// eps_abs + eps_rel · max(|b_i|, |(Ax)_i|), and over its columns of |(Px + Aᵀz + q)_j| to
  /// eps_abs + eps_rel · max(|q_j|, (|P||x|)_j, (|A|ᵀ|z|)_j) (all unscaled, divided by τ): the
  /// row test is the bench's feasibility test, the column test a backward error per column.
  double row_ratio(double eps_abs, double eps_rel);
  /// max over the ∞-norm tests (residual norm / tolerance, gap included).
  double global_ratio(double eps_abs, double eps_rel) const;
  /// The termination test of the original problem: the ∞-norm tests, every row and column
  /// within its tolerance (row_ratio ≤ 1) and κ ≤ τ.
  bool converged(double eps_abs, double eps_rel);
  /// The same test on the equilibrated problem with ∞-norm references (rows of very different
  /// scales share one tolerance there); passing it alone does not make a solve `solved`.
  bool converged_scaled(double eps_abs, double eps_rel) const;
  double convergence_ratio();
  bool primal_infeasible() const;
  bool dual_infeasible() const;
  void initial_point();
  /// solved: sol2 already holds K⁻¹ of the direction's right-hand side.
  double solve_direction(double f, double dkap, double denom, bool solved = false);
  double step_to_boundary(double amax) const;
  void finish(Status status, int iters, int refine, int dyn, Clock::time_point t0);
  void run();
};

namespace {

/// Copies `src` into `dst` reusing dst's storage (no allocation when dst already holds at least
/// as many entries and the same number of columns): the same matrix as `dst = src`.
void copy_sparse(const SparseMatrix& src, SparseMatrix& dst) {
  if (!src.isCompressed()) {
    dst = src;
    dst.makeCompressed();
    return;
  }
  if (dst.rows() != src.rows() || dst.cols() != src.cols() || !dst.isCompressed())
    dst.resize(src.rows(), src.cols());
  const int nnz = static_cast<int>(src.nonZeros());
  dst.resizeNonZeros(nnz);
  std::copy(src.outerIndexPtr(), src.outerIndexPtr() + src.outerSize() + 1, dst.outerIndexPtr());
  std::copy(src.innerIndexPtr(), src.innerIndexPtr() + nnz, dst.innerIndexPtr());
  std::copy(src.valuePtr(), src.valuePtr() + nnz, dst.valuePtr());
}

/// True when every column of the CSC matrix lists its rows in increasing order.
bool rows_sorted(const SparseMatrix& M) {
  for (int j = 0; j < M.outerSize(); ++j) {
    int prev = -1;
    for (SparseMatrix::InnerIterator it(M, j); it; ++it) {
      if (it.row() <= prev) return false;
      prev = static_cast<int>(it.row());
    }
  }
  return true;
}

}  // namespace

void Ipm::Impl::build(const Problem& problem) {
  n = problem.num_vars();
  m = problem.num_rows();
  r = problem.r;
  ub_var.clear();
  lb_var.clear();
  if (problem.ub.size() == n) {
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(problem.ub[i])) ub_var.push_back(i);
    }
  }
  if (problem.lb.size() == n) {
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(problem.lb[i])) lb_var.push_back(i);
    }
  }
  const int nub = static_cast<int>(ub_var.size());
  const int nlb = static_cast<int>(lb_var.size());
  M = m + nub + nlb;
  N = n + M;

  // Bounds as nonnegative rows: x_i + s = ub_i and -x_i + s = -lb_i.
  b.resize(M);
  b.head(m) = problem.b;
  for (int t = 0; t < nub; ++t) b[m + t] = problem.ub[ub_var[t]];
  for (int t = 0; t < nlb; ++t) b[m + nub + t] = -problem.lb[lb_var[t]];
  if (problem.A.isCompressed() && rows_sorted(problem.A)) {
    // The augmented A written column by column into the kept storage: column j holds the
    // problem's entries (rows < m, in order), then j's upper-bound row, then its lower-bound
    // row, the matrix setFromTriplets builds from the same entries (no duplicates to sum).
    const int nnz = static_cast<int>(problem.A.nonZeros()) + nub + nlb;
    if (A.rows() != M || A.cols() != n || !A.isCompressed()) A.resize(M, n);
    A.resizeNonZeros(nnz);
    int* cp = A.outerIndexPtr();
    int* ri = A.innerIndexPtr();
    double* v = A.valuePtr();
    const int* acp = problem.A.outerIndexPtr();
    const int* ari = problem.A.innerIndexPtr();
    const double* av = problem.A.valuePtr();
    int pos = 0, tu = 0, tl = 0;
    cp[0] = 0;
    for (int j = 0; j < n; ++j) {
      for (int p = acp[j]; p < acp[j + 1]; ++p) {
        ri[pos] = ari[p];
        v[pos++] = av[p];
      }
      if (tu < nub && ub_var[tu] == j) {
        ri[pos] = m + tu++;
        v[pos++] = 1.0;
      }
      if (tl < nlb && lb_var[tl] == j) {
        ri[pos] = m + nub + tl++;
        v[pos++] = -1.0;
      }
      cp[j + 1] = pos;
    }
  } else {
    std::vector<Triplet> trip;
    trip.reserve(static_cast<size_t>(problem.A.nonZeros()) + nub + nlb);
    for (int j = 0; j < problem.A.outerSize(); ++j) {
      for (SparseMatrix::InnerIterator it(problem.A, j); it; ++it) {
        trip.emplace_back(static_cast<int>(it.row()), j, it.value());
      }
    }
    for (int t = 0; t < nub; ++t) trip.emplace_back(m + t, ub_var[t], 1.0);
    for (int t = 0; t < nlb; ++t) trip.emplace_back(m + nub + t, lb_var[t], -1.0);
    A.resize(M, n);
    A.setFromTriplets(trip.begin(), trip.end());
    A.makeCompressed();
  }
  copy_sparse(problem.P, P);
  q = problem.q;
  has_quadratic = P.nonZeros() > 0;

  cone_list = problem.cones;
  if (nub + nlb > 0) cone_list.push_back({ConeType::nonnegative, nub + nlb});
  cones.init(cone_list);

  const int iters = settings.equilibrate ? settings.equilibrate_iterations : 0;
  detail::ruiz_equilibrate(P, q, A, b, cones.blocks(), iters, eq);

  const bool dense = settings.kkt == KktBackend::dense ||
                     (settings.kkt == KktBackend::automatic && N <= settings.dense_threshold);
  kkt.setup(P, A, cones, dense, settings.static_regularization, settings.dynamic_regularization_eps,
            settings.dynamic_regularization_delta, settings.max_refinement_steps,
            settings.refinement_reltol,
            /*pick_cheaper=*/settings.kkt == KktBackend::automatic,
            /*num_bound_rows=*/nub + nlb,
            /*supernodal=*/settings.kkt == KktBackend::supernodal
                ? 1
                : (settings.kkt == KktBackend::automatic ? 0 : -1));

  dense_products = kkt.dense() && n > 0 && M > 0 &&
                   static_cast<double>(A.nonZeros()) >= 0.25 * static_cast<double>(M) * n;
  if (dense_products) {
    // Written into the kept storage (setZero keeps it when the shape is unchanged).
    Adense.setZero(M, n);
    Pdense.setZero(n, n);
    for (int j = 0; j < n; ++j) {
      for (SparseMatrix::InnerIterator it(A, j); it; ++it) Adense(it.row(), j) = it.value();
      for (SparseMatrix::InnerIterator it(P, j); it; ++it) Pdense(it.row(), j) = it.value();
    }
  }
  x.setZero(n);
  z.setZero(M);
  s.setZero(M);
  Px.setZero(n);
  Atz.setZero(n);
  abs_px.setZero(n);
  abs_atz.setZero(n);
  rx.setZero(n);
  dx.setZero(n);
  Ax.setZero(M);
  rz.setZero(M);
  dz.setZero(M);
  ds.setZero(M);
  dz_aff_w.setZero(M);
  ds_aff_winv.setZero(M);
  dvec.setZero(M);
  wlds.setZero(M);
  t1.setZero(M);
  t2.setZero(M);
  zaug.setZero(M);
  saug.setZero(M);
  rhs.setZero(N);
  rhs2.setZero(N);
  sol1.setZero(N);
  sol2.setZero(N);
  // The state of a fresh workspace, in the kept vectors.
  tau = kappa = 1.0;
  rtau = dtau = dkappa = 0.0;
  met = Metrics{};
  normb = normq = 0.0;
  result.status = Status::numerical_error;
  result.info = SolveInfo{};
  result.x.setZero(n);
  result.y.setZero(n);
  result.z.setZero(m);
  result.s.setZero(m);
  backup = result;
}

void Ipm::Impl::compute_residuals() {
  if (dense_products) {
    Px.noalias() = Pdense * x;
    Ax.noalias() = Adense * x;
    Atz.noalias() = Adense.transpose() * z;
  } else {
    csc_mul(P, x.data(), Px.data());
    csc_mul(A, x.data(), Ax.data());
    csc_mul_t(A, z.data(), Atz.data());
  }
  met.xPx = x.dot(Px);
  met.qx = q.dot(x);
  met.bz = b.dot(z);
  rx = Px + Atz + tau * q;
  rz = Ax + s - tau * b;
  rtau = kappa + met.qx + met.bz + met.xPx / tau;

  // Unscaled (x = D x̃/τ, s = E⁻¹ s̃/τ, z = E z̃/(cτ)) residuals and reference norms.
  const double c = eq.c;
  met.pres = scaled_inf_norm(rz, eq.E) / tau;
  met.dres = scaled_inf_norm(rx, eq.D) / (c * tau);
  double nAx = 0, ns = 0;
  for (int i = 0; i < M; ++i) {
    nAx = std::max(nAx, std::abs(Ax[i] / eq.E[i]));
    ns = std::max(ns, std::abs(s[i] / eq.E[i]));
  }
  met.pres_ref = std::max({normb, nAx / tau, ns / tau});
  met.dres_ref = std::max(
      {normq, scaled_inf_norm(Px, eq.D) / (c * tau), scaled_inf_norm(Atz, eq.D) / (c * tau)});
  met.spres = rz.lpNorm<Eigen::Infinity>() / tau;
  met.sdres = rx.lpNorm<Eigen::Infinity>() / tau;
  met.spres_ref = std::max({b.lpNorm<Eigen::Infinity>(), Ax.lpNorm<Eigen::Infinity>() / tau,
                            s.lpNorm<Eigen::Infinity>() / tau});
  met.sdres_ref = std::max({q.lpNorm<Eigen::Infinity>(), Px.lpNorm<Eigen::Infinity>() / tau,
                            Atz.lpNorm<Eigen::Infinity>() / tau});
  met.pobj = (0.5 * met.xPx / (tau * tau) + met.qx / tau) / c;
  met.dobj = (-0.5 * met.xPx / (tau * tau) - met.bz / tau) / c;
  met.gap = std::abs(met.pobj - met.dobj);
}

double Ipm::Impl::row_ratio(double eps_abs, double eps_rel) {
  // Unscaled: (Ax)_i = (Ãx̃)_i / (E_i τ), b_i = b̃_i / E_i, (Px)_j = (P̃x̃)_j / (c D_j τ), ...;
  // entrywise absolute values commute with the positive diagonal scalings.
  double worst = 0.0;
  for (int i = 0; i < M; ++i) {
    const double e = eq.E[i];
    const double res = std::abs(rz[i]) / (e * tau);
    const double ref = std::max(std::abs(b[i]) / e, std::abs(Ax[i]) / (e * tau));
    worst = std::max(worst, res / (eps_abs + eps_rel * ref));
  }
  abs_px.setZero();
  abs_atz.setZero();
  {
    const int* cp = P.outerIndexPtr();
    const int* ri = P.innerIndexPtr();
    const double* v = P.valuePtr();
    for (int j = 0; j < n; ++j) {
      const double xj = std::abs(x[j]);
      for (int p = cp[j]; p < cp[j + 1]; ++p) abs_px[ri[p]] += std::abs(v[p]) * xj;
    }
  }
  {
    const int* cp = A.outerIndexPtr();
    const int* ri = A.innerIndexPtr();
    const double* v = A.valuePtr();
    for (int j = 0; j < n; ++j) {
      double acc = 0.0;
      for (int p = cp[j]; p < cp[j + 1]; ++p) acc += std::abs(v[p] * z[ri[p]]);
      abs_atz[j] = acc;
    }
  }
  const double ct = eq.c * tau;
  for (int j = 0; j < n; ++j) {
    const double d = eq.D[j];
    const double res = std::abs(rx[j]) / (d * ct);
    const double ref =
        std::max({std::abs(q[j]) / (d * eq.c), abs_px[j] / (d * ct), abs_atz[j] / (d * ct)});
    worst = std::max(worst, res / (eps_abs + eps_rel * ref));
  }
  return worst;
}

double Ipm::Impl::global_ratio(double eps_abs, double eps_rel) const {
  // The gap is measured relative to the smaller objective magnitude, with and without the
  // constant r: a large r that cancels the variable part must not loosen the test.
  const double obj_scale = std::min(
      {std::abs(met.pobj), std::abs(met.dobj), std::abs(met.pobj + r), std::abs(met.dobj + r)});
  return std::max({met.pres / (eps_abs + eps_rel * met.pres_ref),
                   met.dres / (eps_abs + eps_rel * met.dres_ref),
                   met.gap / (eps_abs + eps_rel * obj_scale)});
}

bool Ipm::Impl::converged(double eps_abs, double eps_rel) {
  if (!(kappa <= tau)) return false;
  if (!(global_ratio(eps_abs, eps_rel) <= 1.0)) return false;
  return !settings.row_termination || row_ratio(eps_abs, eps_rel) <= 1.0;
}

bool Ipm::Impl::converged_scaled(double eps_abs, double eps_rel) const {
  if (!(kappa <= tau)) return false;
  const double obj_scale = std::min(
      {std::abs(met.pobj), std::abs(met.dobj), std::abs(met.pobj + r), std::abs(met.dobj + r)});
  return met.gap <= eps_abs + eps_rel * obj_scale &&
         met.spres <= eps_abs + eps_rel * met.spres_ref &&
         met.sdres <= eps_abs + eps_rel * met.sdres_ref;
}

/// Distance to the tolerances (≤ 1: converged): the ∞-norm tests, and once they pass, the
/// per-row and per-column tests (computed only then, they cost two more products).
double Ipm::Impl::convergence_ratio() {
  const IpmSettings& st = settings;
  const double g = global_ratio(st.eps_abs, st.eps_rel);
  if (!st.row_termination) return g;
  return g > 1.0 ? g : std::max(g, row_ratio(st.eps_abs, st.eps_rel));
}

bool Ipm::Impl::primal_infeasible() const {
  // Certificate direction z = E z̃: Aᵀz = D⁻¹ Ãᵀ z̃, bᵀz = b̃ᵀ z̃, normalized by ‖z‖∞.
  if (!(kappa > tau) || M == 0) return false;
  const double zn = (eq.E.array() * z.array()).abs().maxCoeff();
  if (!(zn > 0.0)) return false;
  const double btz = met.bz / zn;
  if (!(btz < -settings.eps_infeasible)) return false;
  return scaled_inf_norm(Atz, eq.D) / zn <= settings.eps_infeasible * std::abs(btz);
}

bool Ipm::Impl::dual_infeasible() const {
  // Certificate direction x = D x̃: Px = D⁻¹ P̃ x̃ / c, Ax + s = E⁻¹(Ã x̃ + s̃), qᵀx = q̃ᵀx̃ / c.
  if (!(kappa > tau) || n == 0) return false;
  const double xn = (eq.D.array() * x.array()).abs().maxCoeff();
  if (!(xn > 0.0)) return false;
  const double qtx = met.qx / (eq.c * xn);
  if (!(qtx < -settings.eps_infeasible)) return false;
  const double tol = settings.eps_infeasible * std::abs(qtx);
  if (scaled_inf_norm(Px, eq.D) / (eq.c * xn) > tol) return false;
  double axs = 0.0;
  for (int i = 0; i < M; ++i) axs = std::max(axs, std::abs((Ax[i] + s[i]) / eq.E[i]));
  return axs / xn <= tol;
}

void Ipm::Impl::initial_point() {
  // Clarabel's symmetric initialization: one solve with H = I, then shift into the interior.
  kkt.set_identity_scaling(cones);
  kkt.factor();
  if (has_quadratic) {
    rhs.head(n) = -q;
    rhs.tail(M) = b;
    kkt.solve(rhs.data(), sol1.data());
    x = sol1.head(n);
    z = sol1.tail(M);
    s = -z;
  } else {
    rhs.head(n).setZero();
    rhs.tail(M) = b;
    kkt.solve(rhs.data(), sol1.data());
    x = sol1.head(n);
    s = -sol1.tail(M);
    rhs.head(n) = -q;
    rhs.tail(M).setZero();
    kkt.solve(rhs.data(), sol1.data());
    z = sol1.tail(M);
  }
  for (const ConeBlock& blk : cones.blocks()) {
    if (blk.type == ConeType::zero) s.segment(blk.offset, blk.dim).setZero();
  }
  const double threshold = std::sqrt(std::numeric_limits<double>::epsilon());
  cones.shift_to_interior(s.data(), threshold);
  cones.shift_to_interior(z.data(), threshold);
  if (!x.allFinite() || !z.allFinite() || !s.allFinite()) {
    x.setZero();
    z.setZero();
    s.setZero();
    cones.add_identity(s.data(), 1.0);
    cones.add_identity(z.data(), 1.0);
  }
  tau = 1.0;
  kappa = 1.0;
}

/// One Newton direction of the embedding (Clarabel sec. 4): with sol1 = K⁻¹[-q; b] and
/// wlds = W(λ \ d_s) already set, solves K [x2; z2] = [-f rx; -f rz + wlds] and recovers
/// Δτ from the τ-row; Δs = -W(λ\d_s + WΔz), Δκ = -(d_κ + κΔτ)/τ. Returns Δτ.
double Ipm::Impl::solve_direction(double f, double dkap, double denom, bool solved) {
  if (!solved) {
    rhs.head(n) = -f * rx;
    rhs.tail(M) = -f * rz + wlds;
    kkt.solve(rhs.data(), sol2.data());
  }
  // τ-row: (q + 2Pξ)ᵀΔx + bᵀΔz - ξᵀPξ Δτ + Δκ = -f rτ, ξ = x/τ.
  const double num = -f * rtau + dkap / tau - q.dot(sol2.head(n)) -
                     2.0 * Px.dot(sol2.head(n)) / tau - b.dot(sol2.tail(M));
  dtau = num / denom;
  dx = sol2.head(n) + dtau * sol1.head(n);
  dz = sol2.tail(M) + dtau * sol1.tail(M);
  cones.mul_w(dz.data(), t1.data());
  cones.mul_w(t1.data(), t2.data());
  ds = -wlds - t2;
  dkappa = -(dkap + kappa * dtau) / tau;
  return dtau;
}

double Ipm::Impl::step_to_boundary(double amax) const {
  double a = amax;
  a = cones.step_length(s.data(), ds.data(), a);
  a = cones.step_length(z.data(), dz.data(), a);
  if (dtau < 0.0) a = std::min(a, -tau / dtau);
  if (dkappa < 0.0) a = std::min(a, -kappa / dkappa);
  return std::max(a, 0.0);
}

void Ipm::Impl::finish(Status status, int iters, int refine, int dyn, Clock::time_point t0) {
  Result& res = result;
  res.status = status;
  const double c = eq.c;
  double kx = 1.0 / tau, ks = 1.0 / tau, kz = 1.0 / (c * tau);
  if (status == Status::primal_infeasible) {
    // z normalized so that bᵀz (bound terms included) = -1; x, s scaled alike.
    kz = -1.0 / met.bz;
    kx = ks = std::abs(kz);
  } else if (status == Status::dual_infeasible) {
    // x normalized so that qᵀx = -1.
    kx = -c / met.qx;
    ks = kx;
    kz = kx / c;
  }
  for (int j = 0; j < n; ++j) res.x[j] = eq.D[j] * x[j] * kx;
  for (int i = 0; i < M; ++i) {
    zaug[i] = eq.E[i] * z[i] * kz;
    saug[i] = s[i] / eq.E[i] * ks;
  }
  res.z = zaug.head(m);
  res.s = saug.head(m);
  res.y.setZero();
  const int nub = static_cast<int>(ub_var.size());
  for (int t = 0; t < nub; ++t) res.y[ub_var[t]] += zaug[m + t];
  for (int t = 0; t < static_cast<int>(lb_var.size()); ++t) res.y[lb_var[t]] -= zaug[m + nub + t];

  SolveInfo& info = res.info;
  info.iterations = iters;
  info.primal_residual = met.pres;
  info.dual_residual = met.dres;
  info.duality_gap = met.gap;
  if (status == Status::primal_infeasible) {
    info.objective = kInf;
    info.dual_objective = kInf;
  } else if (status == Status::dual_infeasible) {
    info.objective = -kInf;
    info.dual_objective = -kInf;
  } else {
    info.objective = met.pobj + r;
    info.dual_objective = met.dobj + r;
  }
  info.setup_time_s = setup_time;
  info.solve_time_s = seconds_since(t0);
  info.refinement_steps = refine;
  info.static_regularization = settings.static_regularization;
  info.dynamic_regularizations = dyn;
}

void Ipm::Impl::run() {
  const Clock::time_point t0 = Clock::now();
  const IpmSettings& st = settings;
  normb = scaled_inf_norm(b, eq.E);
  normq = scaled_inf_norm(q, eq.D) / eq.c;
  const int nu = cones.degree();
  int refine = 0, dyn = 0, small_steps = 0;

  if (st.verbose) {
    std::printf(
        "ipm: n %d, rows %d (bounds %d), %s KKT dim %d, nnz(K) %ld, nnz(L) %ld, flops %.3g "
        "(simplicial %.3g)\n",
        n, M, M - m, kkt.dense() ? "dense" : (kkt.supernodal() ? "supernodal" : "sparse"),
        kkt.factored_dim(), kkt.nnz_kkt(), kkt.nnz_factor(), kkt.dense() ? 0.0 : kkt.factor_flops(),
        kkt.simplicial_flops());
  }
  const Clock::time_point deadline = st.time_limit_s > 0.0
                                         ? t0 + std::chrono::duration_cast<Clock::duration>(
                                                    std::chrono::duration<double>(st.time_limit_s))
                                         : Clock::time_point{};
  // almost_solved: the original problem within the reduced tolerances, or the equilibrated one
  // within the full tolerances while some original row or column is not.
  auto reduced_or = [&](Status fallback) {
    return converged(st.reduced_eps_abs, st.reduced_eps_rel) ||
                   (st.row_termination && converged_scaled(st.eps_abs, st.eps_rel))
               ? Status::almost_solved
               : fallback;
  };
  auto stop_numerical = [&](const char* why, int iter) {
    if (st.verbose) std::printf("ipm: stopping at iteration %d: %s\n", iter, why);
    finish(reduced_or(Status::numerical_error), iter, refine, dyn, t0);
  };

  // One run of the iterations from the initial point with static regularization δ. Returns true
  // when it ended by a stall or a numerical failure, which a retry with a smaller δ may cure:
  // a fixed δ = 1e-8 perturbs the nearly singular KKT systems of degenerate problems (many
  // active, nearly dependent rows, e.g. LISWET) by more than refinement repairs, while smaller
  // δ lets the pivots of LP-like problems grow. The iteration counter runs on across attempts.
  int iter = 0;
  auto attempt = [&](double delta) -> bool {
    kkt.set_static_regularization(delta);
    initial_point();
    dyn += kkt.last_dynamic_regularizations();
    small_steps = 0;
    double best_ratio = kInf;
    int best_iter = iter;
    int scaled_since = -1;  // first iteration at which only the equilibrated test passed
    for (;; ++iter) {
      compute_residuals();
      if (!std::isfinite(rtau) || !std::isfinite(met.pres) || !std::isfinite(met.dres) ||
          !std::isfinite(met.gap) || !(tau > 0.0)) {
        stop_numerical("non-finite iterate", iter);
        return true;
      }
      const double mu = (cones.complementarity(s.data(), z.data()) + tau * kappa) / (nu + 1);
      if (st.verbose) {
        std::printf(
            "%3d  pobj % .8e  dobj % .8e  pres %.2e  dres %.2e  gap %.2e  mu %.2e  k/t %.1e\n",
            iter, met.pobj + r, met.dobj + r, met.pres, met.dres, met.gap, mu, kappa / tau);
      }
      if (met.dobj + r > st.dual_cutoff && met.dres <= st.eps_abs + st.eps_rel * met.dres_ref) {
        finish(Status::cutoff, iter, refine, dyn, t0);
        return false;
      }
      if (converged(st.eps_abs, st.eps_rel)) {
        finish(Status::solved, iter, refine, dyn, t0);
        return false;
      }
      if (st.row_termination && converged_scaled(st.eps_abs, st.eps_rel)) {
        if (scaled_since < 0) scaled_since = iter;
        if (iter - scaled_since >= kUnscaledWindow) {
          if (st.verbose) std::printf("ipm: original rows not within tolerance, stopping\n");
          finish(Status::almost_solved, iter, refine, dyn, t0);
          return false;
        }
      }
      if (primal_infeasible()) {
        finish(Status::primal_infeasible, iter, refine, dyn, t0);
        return false;
      }
      if (dual_infeasible()) {
        finish(Status::dual_infeasible, iter, refine, dyn, t0);
        return false;
      }
      if (iter >= st.max_iterations) {
        finish(reduced_or(Status::max_iterations), iter, refine, dyn, t0);
        return false;
      }
      if (st.time_limit_s > 0.0 && seconds_since(t0) >= st.time_limit_s) {
        finish(Status::time_limit, iter, refine, dyn, t0);
        return false;
      }
      // Stall: the distance to the tolerances has not halved in kStallWindow iterations.
      const double ratio = convergence_ratio();
      if (ratio < 0.5 * best_ratio) {
        best_ratio = ratio;
        best_iter = iter;
      } else if (iter - best_iter >= kStallWindow) {
        stop_numerical("stalled", iter);
        return true;
      }
      if (small_steps >= 5) {
        stop_numerical("no progress (small steps)", iter);
        return true;
      }

      // NT scaling, KKT factorization and the constant solve sol1 = K⁻¹ [-q; b].
      if (!cones.update_scaling(s.data(), z.data())) {
        stop_numerical("iterate left the cone interior", iter);
        return true;
      }
      kkt.update_scaling(cones);
      const KktSystem::FactorStatus fs = kkt.factor(deadline);
      if (fs == KktSystem::FactorStatus::deadline) {
        finish(Status::time_limit, iter, refine, dyn, t0);
        return false;
      }
      if (fs != KktSystem::FactorStatus::ok) {
        stop_numerical("KKT factorization broke down", iter);
        return true;
      }
      dyn += kkt.last_dynamic_regularizations();
      // sol1 = K⁻¹ [-q; b] and the predictor's K⁻¹ [-r_x; -r_z + s] in one pass over the factor.
      // Predictor (affine) step: d_s = λ∘λ, so W(λ\d_s) = Wλ = s; d_κ = κτ.
      wlds = s;
      for (const ConeBlock& blk : cones.blocks()) {
        if (blk.type == ConeType::zero) wlds.segment(blk.offset, blk.dim).setZero();
      }
      rhs.head(n) = -q;
      rhs.tail(M) = b;
      rhs2.head(n) = -rx;
      rhs2.tail(M) = wlds - rz;
      refine += kkt.solve2(rhs.data(), sol1.data(), rhs2.data(), sol2.data());

      // Denominator of the τ-row after eliminating (Δx, Δz): always negative in exact arithmetic,
      // -(‖x1 - ξ‖²_P + z1ᵀHz1 + κ/τ); fall back to that form when rounding flips its sign.
      double denom = q.dot(sol1.head(n)) + 2.0 * Px.dot(sol1.head(n)) / tau + b.dot(sol1.tail(M)) -
                     met.xPx / (tau * tau) - kappa / tau;
      if (!(denom < 0.0)) {
        dx = sol1.head(n) - x / tau;
        double quad = 0.0;
        {
          const int* cp = P.outerIndexPtr();
          const int* ri = P.innerIndexPtr();
          const double* v = P.valuePtr();
          for (int j = 0; j < n; ++j) {
            for (int p = cp[j]; p < cp[j + 1]; ++p) quad += dx[ri[p]] * v[p] * dx[j];
          }
        }
        cones.mul_w(sol1.tail(M).data(), t2.data());
        denom = -(std::max(quad, 0.0) + t2.squaredNorm() + kappa / tau);
        if (!(denom < 0.0)) denom = -kappa / tau - 1e-300;
      }

      solve_direction(1.0, kappa * tau, denom, /*solved=*/true);
      const double alpha_aff = std::min(1.0, step_to_boundary(1.0));
      const double sigma = std::pow(1.0 - alpha_aff, 3);
      const double dtau_aff = dtau, dkappa_aff = dkappa;

      // Corrector: d_s = λ∘λ + (W⁻¹Δs_aff)∘(WΔz_aff) - σμe (Mehrotra; the Jordan product gives
      // the second-order correction for the cones, CVXOPT eq. 5.8), d_κ = κτ + Δκ_aff Δτ_aff - σμ.
      cones.mul_winv(ds.data(), ds_aff_winv.data());
      cones.mul_w(dz.data(), dz_aff_w.data());
      cones.circ(ds_aff_winv.data(), dz_aff_w.data(), dvec.data());
      cones.circ(cones.lambda(), cones.lambda(), t1.data());
      dvec += t1;
      cones.add_identity(dvec.data(), -sigma * mu);
      cones.lambda_inv_circ(dvec.data(), t1.data());
      cones.mul_w(t1.data(), wlds.data());
      const double dkap = kappa * tau + dkappa_aff * dtau_aff - sigma * mu;
      solve_direction(1.0 - sigma, dkap, denom);
      if (st.verbose) {
        std::printf("     alpha_aff %.3e sigma %.3e kkt_err %.2e\n", alpha_aff, sigma,
                    kkt.last_residual());
      }

      const double alpha = std::min(1.0, kStepFraction * step_to_boundary(1.0 / kStepFraction));
      if (!std::isfinite(alpha) || !dx.allFinite() || !dz.allFinite() || !ds.allFinite() ||
          !std::isfinite(dtau) || !std::isfinite(dkappa)) {
        stop_numerical("non-finite search direction", iter);
        return true;
      }
      small_steps = (alpha < 1e-3) ? small_steps + 1 : 0;
      x += alpha * dx;
      z += alpha * dz;
      s += alpha * ds;
      tau += alpha * dtau;
      kappa += alpha * dkappa;
    }
  };

  const bool retry = attempt(st.static_regularization);
  if (retry && result.status != Status::solved && iter < st.max_iterations &&
      (st.time_limit_s <= 0.0 || seconds_since(t0) < st.time_limit_s)) {
    backup = result;
    if (st.verbose)
      std::printf("ipm: retrying with static regularization %.1e\n",
                  st.static_regularization * kRetryRegFactor);
    attempt(st.static_regularization * kRetryRegFactor);
    auto rank = [](Status s) {
      return s == Status::solved ? 0 : (s == Status::almost_solved ? 1 : 2);
    };
    if (rank(result.status) > rank(backup.status)) {
      const int total = result.info.iterations;
      result = backup;
      result.info.iterations = total;
    }
  }
}

Ipm::Ipm() : impl_(std::make_unique<Impl>()) {}
Ipm::~Ipm() = default;
Ipm::Ipm(Ipm&&) noexcept = default;
Ipm& Ipm::operator=(Ipm&&) noexcept = default;

void Ipm::setup(const Problem& problem, const IpmSettings& settings) {
  const Clock::time_point t0 = Clock::now();
  validate_settings(settings);
  problem.validate();
  check_finite("Problem::q", problem.q);
  check_finite("Problem::b", problem.b);
  if (!std::isfinite(problem.r)) refuse("Problem::r", "a finite value", problem.r);
  // A workspace set up again (a B&B per MPC tick) is rebuilt in place: every buffer keeps its
  // storage, so a problem of the same shapes and nonzero pattern allocates nothing, and the
  // sparse symbolic analysis is kept when the KKT pattern is the same (SparseLdl::setup). The
  // data are validated above, so the rebuild cannot fail half way.
  if (!impl_) impl_ = std::make_unique<Impl>();
  Impl& d = *impl_;
  d.ready = false;
  d.settings = settings;
  d.build(problem);
  d.ready = true;
  d.setup_time = seconds_since(t0);
  d.result.info.setup_time_s = d.setup_time;
}

void Ipm::update_q(const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (!impl_ || !impl_->ready) {
    throw std::invalid_argument("Ipm::update_q: expected setup() first, got none");
  }
  Impl& d = *impl_;
  if (q.size() != d.n) refuse("q", "size " + std::to_string(d.n), static_cast<double>(q.size()));
  check_finite("q", q);
  d.q = d.eq.c * d.eq.D.cwiseProduct(q);
}

void Ipm::update_b(const Eigen::Ref<const Eigen::VectorXd>& b) {
  if (!impl_ || !impl_->ready) {
    throw std::invalid_argument("Ipm::update_b: expected setup() first, got none");
  }
  Impl& d = *impl_;
  if (b.size() != d.m) refuse("b", "size " + std::to_string(d.m), static_cast<double>(b.size()));
  check_finite("b", b);
  d.b.head(d.m) = d.eq.E.head(d.m).cwiseProduct(b);
}

void Ipm::update_bounds(const Eigen::Ref<const Eigen::VectorXd>& lb,
                        const Eigen::Ref<const Eigen::VectorXd>& ub) {
  if (!impl_ || !impl_->ready) {
    throw std::invalid_argument("Ipm::update_bounds: expected setup() first, got none");
  }
  Impl& d = *impl_;
  const int nub = static_cast<int>(d.ub_var.size());
  const int nlb = static_cast<int>(d.lb_var.size());
  auto check_pattern = [&](const char* field, const Eigen::Ref<const Eigen::VectorXd>& v,
                           const std::vector<int>& finite_vars) {
    if (v.size() == 0) {
      if (!finite_vars.empty()) refuse(field, "size " + std::to_string(d.n), 0);
      return;
    }
    if (v.size() != d.n)
      refuse(field, "size " + std::to_string(d.n), static_cast<double>(v.size()));
    size_t t = 0;
    for (int i = 0; i < d.n; ++i) {
      if (std::isnan(v[i])) refuse(field, "no NaN", v[i]);
      const bool fin = std::isfinite(v[i]);
      const bool was = t < finite_vars.size() && finite_vars[t] == i;
      if (fin != was) {
        refuse(std::string(field) + "[" + std::to_string(i) + "]",
               was ? "a finite bound (as at setup)" : "an infinite bound (as at setup)", v[i]);
      }
      if (was) ++t;
    }
  };
  check_pattern("ub", ub, d.ub_var);
  check_pattern("lb", lb, d.lb_var);
  if (lb.size() == d.n && ub.size() == d.n) {
    for (int i = 0; i < d.n; ++i) {
      if (lb[i] > ub[i]) refuse("lb[" + std::to_string(i) + "]", "<= ub", lb[i]);
    }
  }
  for (int t = 0; t < nub; ++t) d.b[d.m + t] = d.eq.E[d.m + t] * ub[d.ub_var[t]];
  for (int t = 0; t < nlb; ++t) d.b[d.m + nub + t] = -d.eq.E[d.m + nub + t] * lb[d.lb_var[t]];
}

const Result& Ipm::solve() {
  if (!impl_ || !impl_->ready) {
    throw std::invalid_argument("Ipm::solve: expected setup() first, got none");
  }
  Impl& d = *impl_;
  d.run();
  return d.result;
}

const Result& Ipm::result() const { return impl_->result; }

const IpmSettings& Ipm::settings() const { return impl_->settings; }

void Ipm::set_dual_cutoff(double cutoff) {
  if (!impl_ || !impl_->ready)
    throw std::invalid_argument("Ipm::set_dual_cutoff: expected setup() first, got none");
  if (std::isnan(cutoff))
    throw std::invalid_argument("Ipm::set_dual_cutoff: expected a number or +inf, got nan");
  impl_->settings.dual_cutoff = cutoff;
}

Result solve_ipm(const Problem& problem, const IpmSettings& settings) {
  Ipm ipm;
  ipm.setup(problem, settings);
  return ipm.solve();
}

}  // namespace fmpc::miqp
