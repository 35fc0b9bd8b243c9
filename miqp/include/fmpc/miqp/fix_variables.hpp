#pragma once
/// @file fix_variables.hpp
/// Fixing variables of a Problem to values and substituting them out (docs/miqp_bnb.md).
///
/// With x = S x_f + x̄ (S selects the free columns, x̄ holds the fixed values and zeros
/// elsewhere) the problem becomes, over the free variables x_f,
///
///   minimize    ½ x_fᵀ (SᵀPS) x_f + (Sᵀ(q + P x̄))ᵀ x_f + (r + qᵀx̄ + ½ x̄ᵀP x̄)
///   subject to  (AS) x_f + s = b − A x̄,  s ∈ K,  Sᵀlb ≤ x_f ≤ Sᵀub.
///
/// Every row and cone block is kept, in order: a row whose variables are all fixed becomes an
/// empty row with a constant right-hand side (it holds or it makes the problem infeasible), so
/// row indices, duals and cone blocks keep their meaning. Unlike the same point reached by
/// lb = ub, the reduced problem keeps a strict interior when the original one has one around
/// the fixed values, which is what an interior point needs.

#include <vector>

#include "fmpc/miqp/problem.hpp"

namespace fmpc::miqp {

/// A problem over the free variables of another one, and the map back to the full x.
struct FixedVariables {
  Problem problem;             ///< over the free variables, in increasing index order
  std::vector<int> free_vars;  ///< variable k of `problem` is variable free_vars[k] of the full one
  Eigen::VectorXd fixed_x;     ///< full size: the fixed values at the fixed variables, 0 elsewhere

  /// The full x: the fixed values, and x_free (size free_vars.size()) at the free variables.
  Eigen::VectorXd full_x(const Eigen::Ref<const Eigen::VectorXd>& x_free) const;
  /// The entries of a full-size vector (bounds, a start point) at the free variables.
  Eigen::VectorXd free_part(const Eigen::Ref<const Eigen::VectorXd>& v) const;
};

/// Fixes variable vars[i] to values[i] and substitutes the fixed variables out of `p`.
/// The result keeps every row and cone block of `p`; the free variables keep their bounds
/// (when `p` has bounds), integer marks, names and SOS1 memberships (a group keeps its free
/// members; groups left with fewer than two are dropped). Bounds of the fixed variables are not
/// checked against their values: p.constraint_violation(full_x(...)) reports a value outside
/// them. Throws std::invalid_argument when vars and values differ in size, an index is out of
/// range or repeated, or a value is not finite.
FixedVariables fix_variables(const Problem& p, const std::vector<int>& vars,
                             const Eigen::Ref<const Eigen::VectorXd>& values);

}  // namespace fmpc::miqp
