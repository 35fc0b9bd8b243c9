#pragma once
/// @file enumerate_binaries.hpp
/// The exact optimum of a small mixed-binary problem by enumeration: every assignment of its
/// binaries is fixed, the remaining convex problem solved by a given solver, and the best kept.
/// An independent reference for the branch-and-bound (docs/miqp_bnb.md): no bounds, no tree,
/// any convex solver (our interior point, Ipopt) on each fixed problem.
///
/// The binaries are grouped into families: the integer variables of a row Σ_{j∈F} x_j = 1
/// (zero cone, every coefficient 1, every x_j ≥ 0; e.g. the segment binaries of a piecewise
/// sin/cos, 2.32-2.34) take exactly one member at 1, so a family of size k contributes k
/// choices instead of 2^k; any other binary is a family of its own with the choices 0 and 1.

#include <functional>
#include <limits>
#include <vector>

#include "fmpc/miqp/problem.hpp"
#include "fmpc/miqp/result.hpp"

namespace fmpc::miqp {

/// One group of binaries enumerated together.
struct BinaryFamily {
  std::vector<int> vars;  ///< variable indices, in the order of the row (or one lone binary)
  bool one_hot = true;    ///< true: exactly one of vars is 1; false: vars[0] ∈ {0, 1}
  /// Number of choices: vars.size() for a one-hot family, 2 for a lone binary.
  int choices() const { return one_hot ? static_cast<int>(vars.size()) : 2; }
};

/// The families of p's integer variables (see the file comment), one-hot families first in
/// row order, then the lone binaries in index order. Throws std::invalid_argument for an
/// integer variable in two one-hot rows, or a lone integer that is not bounded in [0, 1].
std::vector<BinaryFamily> binary_families(const Problem& p);

/// Solves one fixed convex problem (no integer variables).
using ConvexSolver = std::function<Result(const Problem&)>;

struct BinaryEnumerationSettings {
  /// Called with the choice of every family (index into its vars for a one-hot family, the
  /// value for a lone binary) before solving; false skips the assignment (a pruning rule the
  /// caller has shown to be exact). Empty: every assignment is solved.
  std::function<bool(const std::vector<int>& choice)> keep;
  /// Refuse (std::invalid_argument) problems with more assignments than this.
  long max_assignments = 100000;
  /// A row whose variables are all fixed is dropped after its constant is checked against its
  /// cone to this tolerance (relative to 1 + |b|); a violation makes the assignment infeasible.
  /// Two opposite inequalities a x <= b, -a x <= -b' with |b - b'| within it become a x = b.
  double constant_row_tol = 1e-9;
};

/// Result of the enumeration. Assignment `code` chooses (code / Π_{g<f} choices_g) mod
/// choices_f in family f (family 0 varies fastest).
struct BinaryEnumeration {
  std::vector<BinaryFamily> families;
  long assignments = 0;          ///< product of the families' choices
  long skipped = 0;              ///< not solved: BinaryEnumerationSettings::keep returned false
  long solved = 0;               ///< Status::solved
  long infeasible = 0;           ///< Status::primal_infeasible, or a violated constant row
  long failed = 0;               ///< any other status (the optimum may hide there: check it is 0)
  std::vector<Status> statuses;  ///< per assignment (skipped ones: numerical_error)
  std::vector<double>
      objectives;  ///< per assignment: p.objective of the solution, NaN unless solved
  double objective = std::numeric_limits<double>::infinity();  ///< best over the solved ones
  Eigen::VectorXd x;        ///< full-size solution of the best assignment (empty when none)
  std::vector<int> choice;  ///< the best assignment's choice per family
  /// The choice per family of assignment `code`.
  std::vector<int> choice_of(long code) const;
};

/// Enumerates the assignments of p's binaries (binary_families), fixes each one by substitution
/// (fix_variables), drops the rows left without variables (checking their constants), merges
/// pairs of opposite inequalities into equalities (a big-M pair around a chord, once its binary
/// is 1: as two inequalities it leaves no strict interior for an interior point), solves what
/// remains with `solver` and keeps the lowest p.objective over the solved assignments.
/// Throws std::invalid_argument when p has no integer variable, more than max_assignments
/// assignments, or families binary_families refuses.
BinaryEnumeration enumerate_binaries(const Problem& p, const ConvexSolver& solver,
                                     const BinaryEnumerationSettings& settings = {});

}  // namespace fmpc::miqp
