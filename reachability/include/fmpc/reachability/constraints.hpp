#pragma once
/// @file constraints.hpp
/// Constraint generators that append row blocks to a miqp::ProblemBuilder (rows A x + s = b,
/// s in a cone). Each takes the indices of the problem variables it constrains, so the MPC can
/// lay out its vector freely and compose the blocks.
///
/// ProblemBuilder does not expose its variable count, so each generator also takes num_vars
/// (the number of columns of every block it writes).

#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "fmpc/miqp/problem.hpp"
#include "fmpc/reachability/piecewise_trig.hpp"
#include "fmpc/reachability/polygon.hpp"
#include "fmpc/reachability/support.hpp"
#include "fmpc/reachability/two_circle.hpp"

namespace fmpc::reachability {

/// A planar position: two decision variables (x, y), or a constant (the stance foot).
struct PositionRef {
  int x = -1;                                       ///< variable index of x, or −1 for a constant
  int y = -1;                                       ///< variable index of y, or −1 for a constant
  Eigen::Vector2d value = Eigen::Vector2d::Zero();  ///< the constant when x = y = −1

  static PositionRef variables(int x, int y) { return {x, y, Eigen::Vector2d::Zero()}; }
  static PositionRef constant(const Eigen::Vector2d& p) { return {-1, -1, p}; }
  bool is_variable() const { return x >= 0; }
};

/// A foot rotation: the variables (c, s) standing for (cos θ, sin θ), or a fixed yaw.
struct RotationRef {
  int c = -1;        ///< variable index of c ≈ cos θ, or −1 for a fixed yaw
  int s = -1;        ///< variable index of s ≈ sin θ, or −1 for a fixed yaw
  double yaw = 0.0;  ///< the fixed yaw when c = s = −1

  static RotationRef variables(int c, int s) { return {c, s, 0.0}; }
  static RotationRef fixed(double yaw) { return {-1, -1, yaw}; }
  bool is_variable() const { return c >= 0; }
};

/// Variable indices of one step in the problem vector.
struct VarIndex {
  int px = -1, py = -1;   ///< position
  int theta = -1;         ///< yaw
  int c = -1, s = -1;     ///< approximations of cos θ and sin θ
  int first_binary = -1;  ///< first of the segment binaries (see add_piecewise_sin_cos)

  PositionRef position() const { return PositionRef::variables(px, py); }
  RotationRef rotation() const { return RotationRef::variables(c, s); }
};

/// Reachability of the next step from the previous one (dissertation 2.28-2.29, 2.38): for both
/// circles i, ‖p_next − p_prev − R(c, s) centre_i‖ ≤ r with R(c, s) = [c −s; s c]. The argument is
/// affine in (p_next, p_prev, c, s), because the rotation multiplies the constant centre, so each
/// circle is one 3-row second-order cone (t = r, u = the argument), with no auxiliary variables
/// (the y, t of 2.30-2.31 are not needed in conic form). With a fixed yaw it is the exact lens.
/// Returns the number of rows written (6).
int add_two_circle_reach(miqp::ProblemBuilder& builder, int num_vars, const TwoCircleReach& reach,
                         const PositionRef& prev, const RotationRef& prev_rotation,
                         const PositionRef& next);

/// The right-hand sides b of the three rows (t, u_x, u_y) that add_two_circle_reach writes for
/// the circle with this centre, with the same arithmetic: the radius, and the constant part of
/// p_next − p_prev − R centre (nonzero only for a constant position or a fixed yaw). The rows'
/// coefficients do not depend on a constant stance foot, so a caller keeping the built rows
/// updates them for a stance foot that moved (a landed step) by writing these three values.
Eigen::Vector3d two_circle_reach_rhs(const TwoCircleReach& reach, const Eigen::Vector2d& centre,
                                     const PositionRef& prev, const RotationRef& prev_rotation,
                                     const PositionRef& next);

/// A convex reach polygon given in the previous foot's frame (rectangle of 3.46, or any polygon):
/// A R(ψ)ᵀ (p_next − p_prev) ≤ b, linear because the previous yaw ψ is fixed (a variable yaw
/// would make it bilinear). Returns the number of rows written.
int add_polygon_reach(miqp::ProblemBuilder& builder, int num_vars, const ConvexPolygon& polygon,
                      const PositionRef& prev, double prev_yaw, const PositionRef& next);

/// Options of add_piecewise_sin_cos.
struct SinCosOptions {
  SinCosBinaries binaries = SinCosBinaries::separate;
  /// One M for every row (as printed in 2.33) instead of the per-row tightest ones; refused when
  /// smaller than PiecewiseSinCos::max_big_m() (it would cut off feasible yaws).
  std::optional<double> big_m;
  /// Mark the binaries integer in the builder (their [0, 1] bounds are the caller's, see
  /// set_binary_bounds).
  bool mark_integer = true;
};

/// Number of binaries add_piecewise_sin_cos uses: 2L (separate) or L (shared).
int num_sin_cos_binaries(int segments, SinCosBinaries binaries);

/// Piecewise-linear sin/cos of the step yaw (2.32-2.34) by big-M: for every segment l and its
/// binary z, the rows of SegmentBigM, and Σ_l z_l = 1 per binary family (zero cone). Binaries
/// are vars.first_binary + l for S_l and vars.first_binary + L + l for C_l (separate), or
/// vars.first_binary + l (shared). Uses vars.theta, vars.c, vars.s. Returns the rows written.
int add_piecewise_sin_cos(miqp::ProblemBuilder& builder, int num_vars, const PiecewiseSinCos& pwl,
                          const VarIndex& vars, const SinCosOptions& options = {});

/// Writes lb = 0, ub = 1 for the binaries of add_piecewise_sin_cos into caller-owned bound
/// vectors (resized to num_vars with ±infinity when empty).
void set_binary_bounds(Eigen::VectorXd& lb, Eigen::VectorXd& ub, int num_vars, int first_binary,
                       int count);

/// Region membership (3.46, and the "step inside a convex terrain region" of 2.6): the step's
/// reference point inside polygon shrunk by margin ≥ 0, i.e. A p ≤ b − margin. Returns the rows.
int add_region_membership(miqp::ProblemBuilder& builder, int num_vars, const ConvexPolygon& region,
                          const PositionRef& step, double margin = 0.0);

/// The whole sole inside a region: every corner p + R(c, s) corner_k satisfies A x ≤ b − margin.
/// Linear in (p, c, s) because the corners are constants; with a fixed yaw it is exact. Returns
/// the rows written (4 per region edge).
int add_foot_in_region(miqp::ProblemBuilder& builder, int num_vars, const ConvexPolygon& region,
                       const PositionRef& step, const RotationRef& rotation, const FootShape& foot,
                       double margin = 0.0);

}  // namespace fmpc::reachability
