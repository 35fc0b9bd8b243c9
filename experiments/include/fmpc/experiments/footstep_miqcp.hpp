#pragma once
/// @file footstep_miqcp.hpp
/// `fmpc gen footstep-miqcp`: footstep-shaped mixed-integer SOCPs for testing MIQCP solvers.
///
/// A horizon of N steps (2..5) from a fixed right stance foot at the origin with yaw 0, sides
/// alternating (step 1 is a left step). Step j has position p_j and yaw θ_j; every step but the
/// last has (c_j, s_j) ≈ (cos θ_j, sin θ_j) by piecewise-linear sin/cos with separate S and C
/// binaries on L segments over its nominal yaw ± 0.6 rad (reachability::add_piecewise_sin_cos,
/// dissertation 2.32-2.34, tightest big-M), because the next step's two-circle reach cones are
/// rotated by (c_j, s_j) (reachability::add_two_circle_reach, 2.28-2.29, ESCHER-like limits).
/// The cost Σ_j w_p ‖p_j − p̂_j‖² + w_θ (θ_j − θ̂_j)² tracks a seeded nominal walk (step length,
/// turn rate) in which one step's target is pulled out of reach. 10 (N − 1) binaries.
///
/// The problem written as CBF is that QP with its cost as the epigraph of the weighted residuals
/// (residual variables w = √(2w)(x − ref), ½‖w‖² ≤ τ): no large linear part or constant.

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/problem.hpp"
#include "fmpc/reachability/two_circle.hpp"

namespace fmpc::experiments {

struct FootstepMiqcpSpec {
  int steps = 2;                ///< N, 2..5
  int segments = 5;             ///< L
  double yaw_half_width = 0.6;  ///< rad, around each nominal yaw
  /// Reach limits of a left step from a right stance foot (ESCHER-like preset by default).
  reachability::ReachLimits limits{-0.25, 0.65, 0.15, 0.45};
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// One generated instance.
struct FootstepMiqcp {
  std::string name;
  miqp::Problem qp;     ///< with the quadratic cost in P
  miqp::Problem conic;  ///< residual epigraph of qp: what is written as CBF (w, then τ, after x)
  int steps = 0;
  int segments = 0;
  /// First binary of step j's S family (C follows at + segments), j = 0 .. steps − 2.
  std::vector<int> first_binary;
};

/// The ESCHER-like limits from dynamics::escher_like() (data/robots/escher.yaml).
reachability::ReachLimits escher_reach_limits();

/// Deterministic for (spec, seed).
FootstepMiqcp make_footstep_miqcp(const FootstepMiqcpSpec& spec, std::uint64_t seed,
                                  const std::string& name);

/// The continuous part optimized with the integer variables fixed at the values in x_int (the
/// integer entries of a full-length vector; the others ignored), substituted out of the problem.
/// Returns false when that problem has no solution (infeasible or the solver failed).
bool solve_with_integers_fixed(const miqp::Problem& problem, const Eigen::VectorXd& x_int,
                               const miqp::IpmSettings& settings, double& objective,
                               Eigen::VectorXd& x);

struct EnumerationResult {
  double objective = 0.0;  ///< +inf when no assignment is feasible
  Eigen::VectorXd x;
  long assignments = 0;
  long feasible = 0;
};

/// Optimum of `problem` (qp or conic of `instance`, same binary layout) by enumerating every
/// segment choice: L^(N−1) assignments with S_l = C_l = 1 for the chosen l (with separate
/// families S and C may disagree only at a shared breakpoint, where both chords coincide, so
/// these assignments cover the feasible set), each solved by the interior point.
EnumerationResult enumerate_segments(const FootstepMiqcp& instance, const miqp::Problem& problem);

struct FootstepGenOptions {
  std::string out_dir;
  int count = 10;
  std::uint64_t seed = 1;
  FootstepMiqcpSpec spec;
};

/// Writes out_dir/NAME.cbf for each instance and out_dir/reference.csv (CBLIB columns:
/// instance, variables, integers, constraints, sense, reference_objective, solvers_optimal,
/// relative_spread, solvers, cblib_certified_objective, trusted, match_tolerance, then steps,
/// assignments, feasible_assignments). Progress to log. Returns the instance names.
std::vector<std::string> generate_footstep_suite(const FootstepGenOptions& options,
                                                 std::ostream& log);

}  // namespace fmpc::experiments
