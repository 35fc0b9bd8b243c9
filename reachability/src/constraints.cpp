#include "fmpc/reachability/constraints.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::reachability {
namespace {

using miqp::refuse;

void check_index(int index, int num_vars, const std::string& field) {
  if (index < 0 || index >= num_vars)
    refuse(field, "a variable index in [0, " + std::to_string(num_vars) + ")",
           std::to_string(index));
}

void check_position(const PositionRef& p, int num_vars, const std::string& field) {
  if (p.x < 0 && p.y < 0) {
    if (!p.value.allFinite()) refuse(field + ".value", "a finite constant", "NaN or infinity");
    return;
  }
  check_index(p.x, num_vars, field + ".x");
  check_index(p.y, num_vars, field + ".y");
}

void check_rotation(const RotationRef& r, int num_vars, const std::string& field) {
  if (r.c < 0 && r.s < 0) {
    if (!std::isfinite(r.yaw)) refuse(field + ".yaw", "a finite yaw", std::to_string(r.yaw));
    return;
  }
  check_index(r.c, num_vars, field + ".c");
  check_index(r.s, num_vars, field + ".s");
}

// Rows of one block in the builder's convention A x + s = b; row r of the block has b(r) and
// the coefficients added by `add`.
class Block {
 public:
  explicit Block(int num_vars) : n_(num_vars) {}
  int new_row(double rhs) {
    b_.push_back(rhs);
    return static_cast<int>(b_.size()) - 1;
  }
  void add(int row, int var, double value) {
    if (value != 0.0) triplets_.emplace_back(row, var, value);
  }
  void add_rhs(int row, double value) { b_[row] += value; }
  int rows() const { return static_cast<int>(b_.size()); }
  int emit(miqp::ProblemBuilder& builder, miqp::ConeType type) const {
    miqp::SparseMatrix A(rows(), n_);
    A.setFromTriplets(triplets_.begin(), triplets_.end());
    builder.add_rows(type, A, Eigen::Map<const Eigen::VectorXd>(b_.data(), rows()));
    return rows();
  }

 private:
  int n_;
  std::vector<miqp::Triplet> triplets_;
  std::vector<double> b_;
};

// Adds the affine function  sign · (w·p)  to row `row`, where the row reads "... ≤ b" in the
// form A x ≤ b (coefficients on variables go to A, constants move to b with opposite sign).
void add_position_term(Block& blk, int row, const PositionRef& p, const Eigen::Vector2d& w) {
  if (p.is_variable()) {
    blk.add(row, p.x, w.x());
    blk.add(row, p.y, w.y());
  } else {
    blk.add_rhs(row, -w.dot(p.value));
  }
}

}  // namespace

Eigen::Vector3d two_circle_reach_rhs(const TwoCircleReach& reach, const Eigen::Vector2d& centre,
                                     const PositionRef& prev, const RotationRef& prev_rotation,
                                     const PositionRef& next) {
  // Each constant term is added to the rows' zero start in the order the coefficients of the
  // variables are written (next, prev, rotation), so the sums are always the same numbers.
  double ux = 0.0, uy = 0.0;
  if (!next.is_variable()) {
    ux += next.value.x();
    uy += next.value.y();
  }
  if (!prev.is_variable()) {
    ux += -prev.value.x();
    uy += -prev.value.y();
  }
  if (!prev_rotation.is_variable()) {
    const Eigen::Vector2d rc = rotation(prev_rotation.yaw) * centre;
    ux += -rc.x();
    uy += -rc.y();
  }
  return {reach.radius, ux, uy};
}

int add_two_circle_reach(miqp::ProblemBuilder& builder, int num_vars, const TwoCircleReach& reach,
                         const PositionRef& prev, const RotationRef& prev_rotation,
                         const PositionRef& next) {
  check_position(prev, num_vars, "prev");
  check_position(next, num_vars, "next");
  check_rotation(prev_rotation, num_vars, "prev_rotation");
  if (!(reach.radius > 0.0) || !std::isfinite(reach.radius))
    refuse("reach.radius", "a positive radius", std::to_string(reach.radius));
  int written = 0;
  for (const Eigen::Vector2d& centre : reach.centres) {
    // Cone (t, u) = b − A x with t = r and u = p_next − p_prev − R(c, s) centre (2.29); the
    // builder's s = b − A x means A = −∂u/∂x and b holds u's constant part.
    // The constants (a constant position, a fixed yaw's R centre) are in the right-hand side.
    const Eigen::Vector3d rhs = two_circle_reach_rhs(reach, centre, prev, prev_rotation, next);
    Block blk(num_vars);
    blk.new_row(rhs[0]);
    const int ux = blk.new_row(rhs[1]);
    const int uy = blk.new_row(rhs[2]);
    if (next.is_variable()) {
      blk.add(ux, next.x, -1.0);
      blk.add(uy, next.y, -1.0);
    }
    if (prev.is_variable()) {
      blk.add(ux, prev.x, 1.0);
      blk.add(uy, prev.y, 1.0);
    }
    // R(c, s) centre = [c·cx − s·cy, s·cx + c·cy]: linear in (c, s) since the centre is constant.
    if (prev_rotation.is_variable()) {
      blk.add(ux, prev_rotation.c, centre.x());
      blk.add(ux, prev_rotation.s, -centre.y());
      blk.add(uy, prev_rotation.c, centre.y());
      blk.add(uy, prev_rotation.s, centre.x());
    }
    written += blk.emit(builder, miqp::ConeType::second_order);
  }
  return written;
}

int add_polygon_reach(miqp::ProblemBuilder& builder, int num_vars, const ConvexPolygon& polygon,
                      const PositionRef& prev, double prev_yaw, const PositionRef& next) {
  check_position(prev, num_vars, "prev");
  check_position(next, num_vars, "next");
  if (!std::isfinite(prev_yaw)) refuse("prev_yaw", "a finite yaw", std::to_string(prev_yaw));
  const Eigen::Matrix2d R = rotation(prev_yaw);
  Block blk(num_vars);
  for (int k = 0; k < polygon.num_edges(); ++k) {
    // a_kᵀ Rᵀ (p_next − p_prev) ≤ b_k, i.e. (R a_k)ᵀ p_next − (R a_k)ᵀ p_prev ≤ b_k.
    const Eigen::Vector2d w = R * polygon.A().row(k).transpose();
    const int row = blk.new_row(polygon.b()(k));
    add_position_term(blk, row, next, w);
    add_position_term(blk, row, prev, -w);
  }
  return blk.emit(builder, miqp::ConeType::nonnegative);
}

int num_sin_cos_binaries(int segments, SinCosBinaries binaries) {
  if (segments < 1) refuse("segments", "at least 1", std::to_string(segments));
  return binaries == SinCosBinaries::separate ? 2 * segments : segments;
}

int add_piecewise_sin_cos(miqp::ProblemBuilder& builder, int num_vars, const PiecewiseSinCos& pwl,
                          const VarIndex& vars, const SinCosOptions& options) {
  const int L = pwl.segments();
  check_index(vars.theta, num_vars, "vars.theta");
  check_index(vars.c, num_vars, "vars.c");
  check_index(vars.s, num_vars, "vars.s");
  const int nbin = num_sin_cos_binaries(L, options.binaries);
  check_index(vars.first_binary, num_vars, "vars.first_binary");
  check_index(vars.first_binary + nbin - 1, num_vars, "vars.first_binary + binaries - 1");
  if (options.big_m) {
    const double need = pwl.max_big_m();
    if (!std::isfinite(*options.big_m) || *options.big_m < need * (1.0 - 1e-12))
      refuse("options.big_m", "at least the tightest valid M " + std::to_string(need),
             std::to_string(*options.big_m));
  }
  auto M = [&](double tight) { return options.big_m ? *options.big_m : tight; };

  enum class Family { sin, cos, both };
  Block ineq(num_vars);
  Block sums(num_vars);
  // One binary family: z_l ⇒ θ in segment l and the chord rows of `fam` (2.32 by big-M, 2.33).
  auto family = [&](int first, Family fam) {
    const int sum_row = sums.new_row(1.0);  // Σ_l z_l = 1 (2.34)
    for (int l = 0; l < L; ++l) {
      const int z = first + l;
      const SegmentBigM& bm = pwl.big_m(l);
      sums.add(sum_row, z, 1.0);
      // "lhs(x) ≤ M (1 − z)" is written as lhs_linear·x + M z ≤ M − lhs_constant.
      double m = M(bm.theta_lower);
      int r = ineq.new_row(m - pwl.breakpoints()[l]);  // φ_l − θ ≤ M(1 − z)
      ineq.add(r, vars.theta, -1.0);
      ineq.add(r, z, m);
      m = M(bm.theta_upper);
      r = ineq.new_row(m + pwl.breakpoints()[l + 1]);  // θ − φ_{l+1} ≤ M(1 − z)
      ineq.add(r, vars.theta, 1.0);
      ineq.add(r, z, m);
      auto chord = [&](int var, double g, double h, double m_above, double m_below) {
        int row = ineq.new_row(m_above + h);  // v − (gθ + h) ≤ M(1 − z)
        ineq.add(row, var, 1.0);
        ineq.add(row, vars.theta, -g);
        ineq.add(row, z, m_above);
        row = ineq.new_row(m_below - h);  // (gθ + h) − v ≤ M(1 − z)
        ineq.add(row, var, -1.0);
        ineq.add(row, vars.theta, g);
        ineq.add(row, z, m_below);
      };
      if (fam != Family::cos)
        chord(vars.s, pwl.sin_slope(l), pwl.sin_intercept(l), M(bm.sin_above), M(bm.sin_below));
      if (fam != Family::sin)
        chord(vars.c, pwl.cos_slope(l), pwl.cos_intercept(l), M(bm.cos_above), M(bm.cos_below));
    }
  };
  if (options.binaries == SinCosBinaries::separate) {
    family(vars.first_binary, Family::sin);
    family(vars.first_binary + L, Family::cos);
  } else {
    family(vars.first_binary, Family::both);
  }
  if (options.mark_integer)
    for (int k = 0; k < nbin; ++k) builder.set_integer(vars.first_binary + k);
  return ineq.emit(builder, miqp::ConeType::nonnegative) + sums.emit(builder, miqp::ConeType::zero);
}

void set_binary_bounds(Eigen::VectorXd& lb, Eigen::VectorXd& ub, int num_vars, int first_binary,
                       int count) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (lb.size() == 0) lb = Eigen::VectorXd::Constant(num_vars, -inf);
  if (ub.size() == 0) ub = Eigen::VectorXd::Constant(num_vars, inf);
  if (lb.size() != num_vars)
    refuse("lb", "size " + std::to_string(num_vars), std::to_string(lb.size()));
  if (ub.size() != num_vars)
    refuse("ub", "size " + std::to_string(num_vars), std::to_string(ub.size()));
  if (count < 0) refuse("count", "a nonnegative count", std::to_string(count));
  if (count == 0) return;
  check_index(first_binary, num_vars, "first_binary");
  check_index(first_binary + count - 1, num_vars, "first_binary + count - 1");
  lb.segment(first_binary, count).setZero();
  ub.segment(first_binary, count).setOnes();
}

int add_region_membership(miqp::ProblemBuilder& builder, int num_vars, const ConvexPolygon& region,
                          const PositionRef& step, double margin) {
  check_position(step, num_vars, "step");
  if (!(margin >= 0.0) || !std::isfinite(margin))
    refuse("margin", "a finite distance >= 0", std::to_string(margin));
  Block blk(num_vars);
  // Unit normals: b_k − margin is the edge moved inward by margin (the shrink of 3.44).
  for (int k = 0; k < region.num_edges(); ++k) {
    const int row = blk.new_row(region.b()(k) - margin);
    add_position_term(blk, row, step, region.A().row(k).transpose());
  }
  return blk.emit(builder, miqp::ConeType::nonnegative);
}

int add_foot_in_region(miqp::ProblemBuilder& builder, int num_vars, const ConvexPolygon& region,
                       const PositionRef& step, const RotationRef& rotation_ref,
                       const FootShape& foot, double margin) {
  check_position(step, num_vars, "step");
  check_rotation(rotation_ref, num_vars, "rotation");
  foot.validate();
  if (!(margin >= 0.0) || !std::isfinite(margin))
    refuse("margin", "a finite distance >= 0", std::to_string(margin));
  Block blk(num_vars);
  for (const Eigen::Vector2d& k : foot.corners()) {
    for (int e = 0; e < region.num_edges(); ++e) {
      const Eigen::Vector2d n = region.A().row(e).transpose();
      // nᵀ(p + [c kx − s ky; s kx + c ky]) ≤ b − margin.
      const int row = blk.new_row(region.b()(e) - margin);
      add_position_term(blk, row, step, n);
      if (rotation_ref.is_variable()) {
        blk.add(row, rotation_ref.c, n.x() * k.x() + n.y() * k.y());
        blk.add(row, rotation_ref.s, -n.x() * k.y() + n.y() * k.x());
      } else {
        blk.add_rhs(row, -n.dot(rotation(rotation_ref.yaw) * k));
      }
    }
  }
  return blk.emit(builder, miqp::ConeType::nonnegative);
}

}  // namespace fmpc::reachability
