#pragma once
/// @file test_problems.hpp
/// Seeded generators of convex QP / LP / SOCP instances shared by the tests and benchmarks of
/// every convex solver (interior point, active set, Ipopt). Each generator draws from its own
/// std::mt19937_64 seeded by the argument, so the same seed gives the same problem everywhere.
///
/// The feasible generators plant a primal-dual optimal pair (x*, y*, z*, s*) satisfying the KKT
/// conditions by construction (as in the random conic problem generators of e.g. SCS and
/// Clarabel's test suites): pick x*, choose complementary pairs s*, z* ∈ K, set b = Ax* + s*
/// and q = -(Px* + Aᵀz* + y*). The optimal value is then known exactly, and x* is the unique
/// minimizer when P is positive definite.

#include <cstdint>
#include <random>
#include <vector>

#include "fmpc/miqp/problem.hpp"

namespace fmpc::miqp::test_problems {

/// A planted optimal primal-dual solution (Px + q + Aᵀz + y = 0, s = b - Ax ∈ K, z ∈ K*,
/// sᵀz = 0, y complementary to the bounds).
struct PlantedSolution {
  Eigen::VectorXd x, y, z, s;
  double objective = 0.0;  ///< ½xᵀPx + qᵀx + r, the optimal value
  bool x_unique = false;   ///< true when P ≻ 0 (x is then the only minimizer)
  /// A point with b - Ax in the interior of K (equality rows satisfied) and strictly inside
  /// the bounds; empty when the generator does not construct one.
  Eigen::VectorXd x_interior;
};

/// Sizes of a random QP / LP.
struct QpSpec {
  int n = 10;            ///< variables
  int m_eq = 2;          ///< equality (zero cone) rows
  int m_in = 10;         ///< inequality (nonnegative cone) rows
  bool bounds = false;   ///< random finite / infinite variable bounds, some active
  double density = 0.5;  ///< probability of a nonzero in A (and in P's factor)
};

/// Sizes of a random SOCP.
struct SocpSpec {
  int n = 12;
  int m_eq = 2;
  int m_in = 4;
  std::vector<int> soc_dims = {3, 4};  ///< one second-order cone per entry (each ≥ 2)
  bool strictly_convex = true;         ///< P ≻ 0 (else P = 0: a linear objective)
  double density = 0.6;
};

/// Random QP with P ≻ 0 (P = MᵀM + 0.1·I, M sparse); x* is unique.
Problem random_strictly_convex_qp(const QpSpec& spec, std::uint64_t seed,
                                  PlantedSolution* solution = nullptr);

/// Random convex QP whose P = MᵀM has rank `rank` < n (positive semidefinite, singular);
/// bounded because a KKT pair is planted, so only the optimal value is unique.
Problem random_rank_deficient_qp(const QpSpec& spec, int rank, std::uint64_t seed,
                                 PlantedSolution* solution = nullptr);

/// Random LP (P = 0), feasible and bounded by the planted KKT pair.
Problem random_lp(const QpSpec& spec, std::uint64_t seed, PlantedSolution* solution = nullptr);

/// Random SOCP with equality, nonnegative and second-order cone rows. Cones are active at the
/// planted optimum (s*, z* on the boundary with s*ᵀz* = 0) or inactive (s* inside, z* = 0); the
/// active rows are kept at most n - m_eq so that a strictly feasible point exists (returned in
/// PlantedSolution::x_interior). Throws std::invalid_argument when a soc dim is below 2 or
/// m_eq ≥ n.
Problem random_socp(const SocpSpec& spec, std::uint64_t seed, PlantedSolution* solution = nullptr);

/// Strictly convex QP with a pair of contradictory rows aᵀx ≤ β, -aᵀx ≤ -β - 1 among random
/// feasible ones. `certificate`, when given, receives z with Aᵀz = 0, bᵀz = -1, z ≥ 0.
Problem primal_infeasible_qp(int n, int m_in, std::uint64_t seed,
                             Eigen::VectorXd* certificate = nullptr);

/// Convex QP, unbounded below: P ⪰ 0 with Pd = 0, qᵀd < 0 and Ad ≤ 0 for a direction d along
/// which the feasible set (nonempty: random rows satisfied at a random point) extends. With
/// `linear` P = 0 (an unbounded LP). `direction`, when given, receives d (‖d‖ = 1).
Problem dual_infeasible_qp(int n, int m_in, bool linear, std::uint64_t seed,
                           Eigen::VectorXd* direction = nullptr);

/// The small dense QP of the real-time benchmarks (bench_realtime_qp, the Python overhead
/// bench): minimize ½xᵀHx + gᵀx s.t. G x ≤ h with H = MᵀM/n + I/2 (M Gaussian n × n), G
/// Gaussian m × n, a Gaussian x*, the first `active` rows active at x* with multipliers drawn
/// from U(0.1, 1) and the others slack by U(0.1, 1), and g = −(Hx* + Gᵀz*). It draws from the
/// caller's std::mt19937 (not a seed) so that a caller can keep drawing from the same stream,
/// as the benchmark does for its perturbed linear terms.
struct DenseInequalityQp {
  Eigen::MatrixXd H, G;
  Eigen::VectorXd g, h, x;  ///< x: the planted minimizer
};
DenseInequalityQp realtime_qp(int n, int m, int active, std::mt19937& rng);

/// A problem with its closed-form minimizer.
struct ClosedForm {
  Problem problem;
  Eigen::VectorXd x;
  double objective = 0.0;
};

/// minimize ½ Σ w_i (x_i - c_i)² s.t. lb ≤ x ≤ ub, w_i > 0: x* = clamp(c, lb, ub). About half
/// of the c_i fall outside the box. As variable bounds, or (as_rows) as nonnegative rows.
ClosedForm box_projection(int n, bool as_rows, std::uint64_t seed);

/// minimize ½‖x - c‖² s.t. ‖x - x0‖ ≤ R as one second-order cone (t, u) = (R, x - x0):
/// x* = x0 + R (c - x0)/‖c - x0‖ when c is outside the ball (outside = true), else c.
ClosedForm ball_projection(int n, bool outside, std::uint64_t seed);

}  // namespace fmpc::miqp::test_problems
