#pragma once
/// @file bnb_reduce.hpp
/// Problem reductions the branch-and-bound applies before its search, with their postsolve
/// (internal; see docs/miqp_bnb.md, "Reductions"):
///
/// - **Epigraph cones back to a quadratic objective.** A second-order block
///   ‖(w, e_k)‖ ≤ e_0 in which a continuous, unbounded variable τ with objective weight q_τ > 0
///   appears only in e_0 = ατ + b_0 and e_k = ατ + b_k (no other variable in those two rows,
///   d = b_0 − b_k > 0) is the epigraph ‖w‖² ≤ d(2ατ + b_0 + b_k) of a convex quadratic (the
///   form `epigraph_form` writes, and a common CBLIB form). At any optimum τ sits on the
///   boundary, so τ and the block are removed and q_τ/(2αd)·‖w‖² − q_τ(b_0 + b_k)/(2α) is
///   added to the objective. Postsolve recovers τ from the formula.
/// - **Singleton rows to bounds.** A nonnegative-cone row with one nonzero a·x_j ≤ b becomes a
///   bound on x_j (rounded inward for integers) and is dropped; an empty row is checked and
///   dropped.
/// - **Linked SOS1 families merged.** Two SOS1 rows Σ y = 1 over binaries whose members select
///   the same contiguous intervals of one continuous variable θ (through big-M rows on θ alone)
///   and otherwise only switch on interpolation rows v = g_l θ + h_l of their own variables, each
///   continuous across the shared breakpoints (the separate S and C families of a piecewise
///   sin/cos, 2.32-2.34): a point using member l of one family and member l' ≠ l of the other
///   has θ at their shared breakpoint, where both pieces give the same v, so it is the same
///   point as one using member l in both. The second family's binaries become aliases of the
///   first's (their columns added to the first's, their sum row dropped); postsolve copies them.
/// - **Big-M disjunctions given their hull.** Such a family (merged or not) selects, through
///   big-M rows, one of the pieces {θ ∈ [φ_l, φ_{l+1}], v = g_l θ + h_l for each pieced v}. Once
///   it is checked that every member's rows are slack at z = 0 on every other member's piece
///   (the big-M is valid, so the rows describe exactly the union of the pieces), the rows are
///   replaced by the disaggregated (convex-hull) formulation of that union (Balas 1979; Jeroslow
///   and Lowe 1984; for piecewise-linear functions, Vielma, Ahmed and Nemhauser 2010, "DCC"):
///   θ = Σ_l θ_l, φ_l z_l ≤ θ_l ≤ φ_{l+1} z_l, v = Σ_l (g_l θ_l + h_l z_l). Its relaxation is
///   the convex hull of the pieces' union (of the breakpoints (φ_k, v(φ_k))) instead of the much
///   larger set the big-M rows leave at fractional z; the integer-feasible points are the same.
///   Postsolve drops the θ_l.

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "fmpc/miqp/problem.hpp"

namespace fmpc::miqp::detail {

struct Reduction {
  Problem reduced;          ///< the problem the search works on
  int n_original = 0;       ///< variables of the original problem
  std::vector<int> kept;    ///< reduced variable -> original variable
  bool infeasible = false;  ///< an empty or singleton row proved infeasibility
  int epigraphs_removed = 0;
  int singleton_rows_removed = 0;
  int families_merged = 0;
  int disjunctions_hulled = 0;
  std::vector<std::pair<int, int>> aliases;  ///< (removed binary, binary it equals), original
  std::vector<std::string> log;

  struct Epigraph {
    int tau = 0;       ///< original index of τ
    SparseMatrix A_w;  ///< rows of w in original variables (w = b_w − A_w x)
    Eigen::VectorXd b_w;
    double alpha = 1.0, d = 1.0, b0 = 0.0, bk = 0.0;
  };
  std::vector<Epigraph> epigraphs;

  /// A disjunction given its hull: reduced variables first..first+z.size()-1 are the copies
  /// θ_l of θ (θ_l = θ when z_l = 1, else 0).
  struct Hull {
    int theta = 0;       ///< original index of θ
    std::vector<int> z;  ///< original indices of the members
    int first = 0;       ///< reduced index of θ_1
    // θ and the members in reduced indices, with the members' intervals [lo, hi].
    int theta_r = 0;
    std::vector<int> z_r;
    std::vector<double> lo, hi;
    /// Pieced variables (reduced index) and their piece v = g_l θ + h_l per member l.
    std::vector<std::pair<int, std::vector<std::pair<double, double>>>> pieces_r;
  };
  std::vector<Hull> hulls;

  /// Rounding guided by θ: each disjunction's z set to the member whose interval holds θ (the
  /// copies θ_l accordingly) and each pieced variable to that member's piece at θ, so that
  /// the hull rows hold exactly (an incumbent candidate: accepted as it is when the other
  /// rows hold too, else its continuous part is re-optimized by the caller). Returns false
  /// without disjunctions.
  bool round_disjunctions(Eigen::VectorXd& x) const;

  /// Original x from the reduced one (τ of removed epigraphs from their formula).
  Eigen::VectorXd postsolve(const Eigen::Ref<const Eigen::VectorXd>& x_reduced) const;
  /// The same into `x` (its storage reused when the size fits; `w` is scratch for the
  /// epigraphs' w). `x` must not alias `x_reduced`.
  void postsolve(const Eigen::Ref<const Eigen::VectorXd>& x_reduced, Eigen::VectorXd& x,
                 Eigen::VectorXd& w) const;
  /// Reduced x from an original one (drops removed variables).
  Eigen::VectorXd restrict(const Eigen::Ref<const Eigen::VectorXd>& x_original) const;
  /// The same into `x` (its storage reused when the size fits; must not alias x_original).
  void restrict(const Eigen::Ref<const Eigen::VectorXd>& x_original, Eigen::VectorXd& x) const;
};

using RowMajorMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

/// Scratch of the sparse conversions below (kept by the caller with its capacity).
struct SparseScratch {
  std::vector<int> start, order, pos;
};

/// R = A in row-major storage (the same entries, each row by increasing column, as Eigen's
/// conversion), written into R's storage (no allocation when its sizes fit).
void to_row_major(const SparseMatrix& A, RowMajorMatrix& R);

/// out = the matrix of the triplets (rows x cols), duplicates summed in the order given, each
/// column by increasing row: the same entries and sums as SparseMatrix::setFromTriplets,
/// compressed, written into out's storage (no allocation when its sizes and the scratch fit).
void triplets_to_csc(const std::vector<Triplet>& triplets, int rows, int cols, SparseMatrix& out,
                     SparseScratch& scratch);

/// The temporaries of reduce_problem, kept across calls (reduce_problem's internals).
struct ReduceWorkspace {
  struct Member {
    int var = -1;
    double lo = 0.0, hi = 0.0;
    std::vector<std::pair<int, std::pair<double, double>>> pieces;  ///< v -> (g, h)
  };
  struct Family {
    int sum_row = -1, theta = -1;
    std::vector<Member> members;  ///< the first nm are in use, sorted by interval
    std::size_t nm = 0;
  };
  struct HullPlan {
    Reduction::Hull rec;  ///< θ, the members and their intervals (reduced indices filled later)
    /// v -> (g, h) per member; the first npieces are in use.
    std::vector<std::pair<int, std::vector<std::pair<double, double>>>> pieces;
    std::size_t npieces = 0;
  };
  Eigen::VectorXd lb, ub, q;
  SparseMatrix P;
  RowMajorMatrix R;
  std::vector<char> is_int, in_sos, p_empty, drop_row, drop_var, taken, secondary, used;
  std::vector<int> col_count, kind, alias, partner, pieced, member_rows, new_index, row_index;
  std::vector<std::vector<int>> rows_of;  ///< the first n in use
  std::vector<std::pair<int, std::array<double, 3>>> half;
  std::vector<Family> fams;  ///< the first nf in use
  std::vector<HullPlan> hull_plans;
  std::vector<Triplet> p_add, tw, ta, tp;
  std::vector<double> bw, b_extra;
  SparseScratch sparse;
};

/// Applies the reductions to a validated problem (bounds may be empty; integer_vars and
/// sos1_groups are renumbered) into `out`, reusing the storage of `out` and `ws`: on a problem
/// of the pattern of the previous call nothing is allocated, except by the epigraph reduction
/// and by names (only when the problem has variable or row names). `hull` switches the hull
/// reformulation of disjunctions; `log` builds the log lines (else out.log stays empty).
void reduce_problem(const Problem& problem, bool hull, bool log, Reduction& out,
                    ReduceWorkspace& ws);

/// The same into a fresh Reduction (log lines built).
Reduction reduce_problem(const Problem& problem, bool hull = true);

}  // namespace fmpc::miqp::detail
