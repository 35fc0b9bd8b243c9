#pragma once
/// @file problem.hpp
/// Problem data of the convex core:
///
///   minimize    ½ xᵀPx + qᵀx + r
///   subject to  Ax + s = b,  s ∈ K = K_1 × ... × K_p,
///               lb ≤ x ≤ ub          (convenience; turned into nonnegative-cone rows by solvers)
///
/// K_i is the zero cone {0}^d, the nonnegative orthant R^d_+ or the second-order cone
/// {(t, u) : ‖u‖₂ ≤ t} of dimension d (t first). Rotated cones are converted by the readers /
/// builders (see add_rotated_soc). Integer variables are carried for the branch-and-bound.

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

namespace fmpc::miqp {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;  ///< CSC storage
using Triplet = Eigen::Triplet<double, int>;

enum class ConeType { zero, nonnegative, second_order };

constexpr std::string_view to_string(ConeType c) {
  switch (c) {
    case ConeType::zero:
      return "zero";
    case ConeType::nonnegative:
      return "nonnegative";
    case ConeType::second_order:
      return "second_order";
  }
  return "unknown";
}

/// One block of K; blocks are stacked in row order of A.
struct Cone {
  ConeType type = ConeType::nonnegative;
  int dim = 0;
  friend bool operator==(const Cone&, const Cone&) = default;
};

/// A convex QP / SOCP in conic form, sparse (CSC) storage. P holds the full symmetric matrix
/// (both triangles). Use validate() before handing it to a solver (solvers call it too).
struct Problem {
  SparseMatrix P;           ///< n x n, symmetric positive semidefinite
  Eigen::VectorXd q;        ///< n
  double r = 0.0;           ///< objective constant
  SparseMatrix A;           ///< m x n
  Eigen::VectorXd b;        ///< m
  std::vector<Cone> cones;  ///< dims sum to m
  Eigen::VectorXd lb, ub;   ///< empty (no bounds) or size n; ±infinity allowed

  std::vector<int> integer_vars;  ///< indices of integer variables (branch-and-bound)
  /// Optional SOS1 groups for the branch-and-bound: integer variables of which at most one is
  /// nonzero (binaries that sum to one), in a meaningful order (branching splits the order).
  std::vector<std::vector<int>> sos1_groups;
  std::vector<std::string> var_names;  ///< optional, size n when given
  std::vector<std::string> row_names;  ///< optional, size m when given
  std::string name;                    ///< optional problem name

  int num_vars() const { return static_cast<int>(q.size()); }
  int num_rows() const { return static_cast<int>(b.size()); }

  /// ½xᵀPx + qᵀx + r.
  double objective(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// The same, with Px written into `work` (no allocation once work has size n).
  double objective(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd& work) const;

  /// Throws std::invalid_argument ("expected ..., got ...", naming the field) on inconsistent
  /// sizes, NaN/Inf in data (bounds may be ±inf, not NaN), lb > ub, non-symmetric P, or a P
  /// with a negative diagonal entry or a 2x2 principal minor that is clearly negative.
  void validate() const;

  /// Worst violation of Ax + s = b, s ∈ K and of the bounds, in the absolute sense, and in the
  /// scaled sense max over rows of violation / (1 + |b_i|) (bounds: / (1 + |bound|)).
  struct Violation {
    double absolute = 0.0;
    double scaled = 0.0;
  };
  Violation constraint_violation(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// The same, with b - Ax written into `work` (no allocation once work has size m).
  Violation constraint_violation(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 Eigen::VectorXd& work) const;
};

/// Dense storage of the same problem, for small problems built in code.
struct DenseProblem {
  Eigen::MatrixXd P;
  Eigen::VectorXd q;
  double r = 0.0;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  std::vector<Cone> cones;
  Eigen::VectorXd lb, ub;
  std::vector<int> integer_vars;

  /// Sparse copy (exact zeros dropped).
  Problem to_sparse() const;
};

/// Incrementally builds a Problem row block by row block.
class ProblemBuilder {
 public:
  explicit ProblemBuilder(int num_vars);

  void set_objective(const SparseMatrix& P, const Eigen::VectorXd& q, double r = 0.0);
  /// Appends rows (A_blk x + s = b_blk, s in a cone of type `type`); for second_order the whole
  /// block is one cone.
  void add_rows(ConeType type, const SparseMatrix& A_blk, const Eigen::VectorXd& b_blk);
  /// Appends a rotated cone {(u, v, w) : 2uv ≥ ‖w‖², u, v ≥ 0} on the affine map
  /// (u, v, w) = b_blk - A_blk x, converted to the second-order cone by
  /// t = (u + v)/√2, t1 = (u - v)/√2.
  void add_rotated_soc(const SparseMatrix& A_blk, const Eigen::VectorXd& b_blk);
  void set_bounds(const Eigen::VectorXd& lb, const Eigen::VectorXd& ub);
  void set_integer(int var);

  Problem build() const;

 private:
  int n_;
  Problem p_;
  std::vector<Triplet> a_triplets_;
  std::vector<double> b_;
  int m_ = 0;
};

}  // namespace fmpc::miqp
