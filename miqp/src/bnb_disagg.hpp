#pragma once
/// @file bnb_disagg.hpp
/// Disaggregation of an epigraph variable shared by switched cones (internal; docs/miqp_bnb.md,
/// "Reductions").
///
/// A continuous t ≥ 0 with a positive objective weight that is bounded below by several
/// second-order blocks C_1..C_K (t enters them directly or through auxiliary variables w
/// defined by one equality row each) means t ≥ max_k g_k. When every block k has a binary y_k
/// with (i) y_k = 0 fixing, by bound propagation, every other variable of the block so that the
/// block holds at t = 0, (ii) the direction of t inside the block lying in the cone (the block
/// stays satisfied when t grows), and (iii) at most one y_k = 1 at a time (propagation from
/// y_k = 1 fixes the others to zero), then on integer-feasible points max_k g_k = Σ_k g_k, and
/// t is replaced inside block k by a copy s_k ≥ 0 with one row t ≥ Σ_k s_k. Both formulations
/// have the same integer-feasible points (projected on the original variables); the new one's
/// relaxation is the disaggregated (perspective-hull) one of Ceria and Soares (1999) and
/// Günlük and Linderoth (2010) instead of the max, which a fractional y exploits by spreading a
/// load over several blocks. The CBLIB sssd-* (service system design) instances have exactly
/// this form: one congestion variable per facility, one cone per capacity level.
///
/// Perspective: when y_k = 0 fixes every other variable of block k at zero, the block at
/// y_k = 0 reduces to t·d ∈ K (true) once its constants are dropped, so the constants b are
/// replaced by b·y_k: the block is unchanged at y_k = 1 and still satisfied at y_k = 0, and
/// the relaxation is the perspective (the strong formulation of the sssd-weak instances,
/// (1 + t)(t - x) ≥ t² becoming (y + t)(t - x) ≥ t²).

#include <string>
#include <utility>
#include <vector>

#include "bnb_propagate.hpp"
#include "bnb_reduce.hpp"
#include "fmpc/miqp/problem.hpp"

namespace fmpc::miqp::detail {

struct Disaggregation {
  int n_before = 0;      ///< variables before; the copies s_k are appended after them
  int shared = 0;        ///< shared variables t split
  int perspectives = 0;  ///< blocks whose constants were multiplied by their binary
  struct Copy {
    int t = 0;       ///< the shared variable
    int binary = 0;  ///< y_k: s_k = t when y_k = 1, else 0
  };
  std::vector<Copy> copies;  ///< copy k is variable n_before + k
  /// Definition rows (as before the transformation) of the split blocks' auxiliaries
  /// w = (b - Σ a_j x_j) / a_w: in the new problem they are defined through s_k (and b y_k).
  struct Definition {
    int w = -1;
    double a_w = 1.0, b = 0.0;
    std::vector<std::pair<int, double>> terms;  ///< the row's other entries
  };
  std::vector<Definition> definitions;
  std::vector<std::string> log;

  /// A point of the problem before the transformation from one of the new problem: the
  /// copies dropped, the auxiliaries recomputed from their original definitions with t (the
  /// blocks stay satisfied: t >= s_k and t's direction lies in the cone; at y_k = 0 the block
  /// holds for every t >= 0).
  Eigen::VectorXd restore(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// The same into `out` (its storage reused when the size fits; must not alias x).
  void restore(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd& out) const;

  /// Extends a point of the problem before the transformation (s_k = t when y_k rounds to 1).
  Eigen::VectorXd extend(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// The same into `out` (its storage reused when the size fits; must not alias x).
  void extend(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd& out) const;
};

/// The temporaries of disaggregate_shared_epigraphs, kept across calls.
struct DisaggWorkspace {
  std::vector<int> kind, block, nonneg_count, block_count, first_block, aux_in_row;
  std::vector<std::pair<int, int>> blocks;
  std::vector<std::vector<int>> zero_rows;  ///< the first n in use
  /// Rows of the candidate shared variable per second-order block (slots reused).
  std::vector<std::pair<int, std::vector<int>>> groups;
  std::vector<double> l0, u0;
  RowMajorMatrix R;
  Propagator prop;
};

/// Applies the disaggregation to `p` in place (p.lb and p.ub of size n; is_int of size n),
/// recording it in `out` and reusing the storage of `out` and `ws`. Nothing is allocated on a
/// problem of the previous call's pattern as long as no variable is shared by two or more
/// second-order blocks (the search for switching binaries, and the transformation when it
/// applies, still allocate). `log`: compose the log lines.
void disaggregate_shared_epigraphs(Problem& p, const std::vector<char>& is_int, bool log,
                                   Disaggregation& out, DisaggWorkspace& ws);

/// The same into a fresh Disaggregation (log lines composed).
Disaggregation disaggregate_shared_epigraphs(Problem& p, const std::vector<char>& is_int);

}  // namespace fmpc::miqp::detail
