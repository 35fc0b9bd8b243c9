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
  /// full_x written into `x` (no allocation once x has the full size).
  void full_x(const Eigen::Ref<const Eigen::VectorXd>& x_free, Eigen::VectorXd& x) const;
  /// free_part written into `out` (no allocation once out has size free_vars.size()).
  void free_part(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd& out) const;
};

/// Kept storage of repeated substitutions (the branch-and-bound re-optimizing a candidate on
/// every MPC tick): the last result, the pattern it was built for and where each of its
/// sparse entries comes from. When the fixed variables (the same list, in the same order) and
/// the problem's sizes, bounds' presence and P and A patterns are those of the last call, only
/// values are written (P, q, r, A, b, bounds, fixed_x, the names and marks copied into their
/// slots) and nothing is allocated; otherwise the result is built afresh and the pattern
/// recorded. Either way it equals what the returning fix_variables gives, bit for bit. A
/// caller may change the result's vectors (its bounds, say) between calls, not the patterns
/// of its P and A.
struct FixedVariablesWorkspace {
  FixedVariables fixed;  ///< the last result
  bool reused = false;   ///< the last call kept the pattern and wrote only values

  /// Whether a call on (p, vars) would only rewrite values: vars are the last call's and p
  /// has the last problem's sizes, bounds' presence and (compressed) P and A patterns.
  bool reusable(const Problem& p, const std::vector<int>& vars) const;

  // The pattern of the last result (valid: the maps below reproduce it).
  bool valid = false;
  int n = -1, m = -1;
  bool has_lb = false, has_ub = false;
  std::vector<int> vars;              // the fixed variables, as given
  std::vector<int> p_outer, p_inner;  // p.P's pattern
  std::vector<int> a_outer, a_inner;  // p.A's pattern
  std::vector<int> p_src, a_src;      // entry e of fixed.problem.P / A is entry
                                      // p_src[e] / a_src[e] of p.P / p.A
  SparseMatrix select;                // S: the n x nf selection of the free columns
  std::vector<char> mark;             // per variable of p: fixed
  std::vector<int> new_index;         // per variable of p: index in fixed.problem
  Eigen::VectorXd px, w;              // P x̄ and q + P x̄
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

/// The same written into ws.fixed (returned): on a call with the last call's fixed variables
/// and a problem of its pattern, only values are rewritten and nothing is allocated
/// (FixedVariablesWorkspace). Throws as the returning one does.
FixedVariables& fix_variables(const Problem& p, const std::vector<int>& vars,
                              const Eigen::Ref<const Eigen::VectorXd>& values,
                              FixedVariablesWorkspace& ws);

}  // namespace fmpc::miqp
