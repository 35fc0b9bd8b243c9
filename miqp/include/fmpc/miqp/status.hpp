#pragma once
/// @file status.hpp
/// The toolkit's one vocabulary for the outcome of a solve (docs/architecture.md).

#include <string_view>

namespace fmpc::miqp {

/// Outcome of a convex (QP / SOCP) solve. Never an exception: every solve ends in one of these.
enum class Status {
  solved,             ///< optimal within the requested tolerances
  almost_solved,      ///< optimal within relaxed tolerances (progress stalled near the optimum)
  primal_infeasible,  ///< a certificate z with A'z = 0, b'z < 0, z in K* was found
  dual_infeasible,    ///< a certificate x with Px = 0, q'x < 0, -Ax in K was found (unbounded)
  max_iterations,     ///< iteration limit reached
  time_limit,         ///< wall-clock limit reached
  numerical_error,    ///< the KKT system could not be factored or the iterates broke down
  /// Stopped early on request: a dual-feasible iterate (dual residual within the tolerances)
  /// proved the optimum above IpmSettings::dual_cutoff (info.dual_objective is that bound).
  cutoff,
};

/// Outcome of a mixed-integer solve.
enum class MipStatus {
  optimal,
  infeasible,
  unbounded,
  time_limit_with_solution,
  time_limit_no_solution,
  node_limit,
  numerical_error,
};

/// Lower-case name of a convex status, as printed by the CLI and written to JSON.
constexpr std::string_view to_string(Status s) {
  switch (s) {
    case Status::solved:
      return "solved";
    case Status::almost_solved:
      return "almost_solved";
    case Status::primal_infeasible:
      return "primal_infeasible";
    case Status::dual_infeasible:
      return "dual_infeasible";
    case Status::max_iterations:
      return "max_iterations";
    case Status::time_limit:
      return "time_limit";
    case Status::numerical_error:
      return "numerical_error";
    case Status::cutoff:
      return "cutoff";
  }
  return "unknown";
}

/// Lower-case name of a mixed-integer status.
constexpr std::string_view to_string(MipStatus s) {
  switch (s) {
    case MipStatus::optimal:
      return "optimal";
    case MipStatus::infeasible:
      return "infeasible";
    case MipStatus::unbounded:
      return "unbounded";
    case MipStatus::time_limit_with_solution:
      return "time_limit_with_solution";
    case MipStatus::time_limit_no_solution:
      return "time_limit_no_solution";
    case MipStatus::node_limit:
      return "node_limit";
    case MipStatus::numerical_error:
      return "numerical_error";
  }
  return "unknown";
}

/// True for the statuses that carry a usable primal-dual solution.
constexpr bool has_solution(Status s) { return s == Status::solved || s == Status::almost_solved; }

}  // namespace fmpc::miqp
