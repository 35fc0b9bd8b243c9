#pragma once
/// @file bnb_propagate.hpp
/// Bound propagation over the linear rows of a problem and SOS1 probing, used by the
/// branch-and-bound at the root and at every node (internal; docs/miqp_bnb.md, "Propagation").
///
/// A row aᵀx ≤ β (nonnegative cone: b − Ax ≥ 0; zero-cone rows both ways) gives, for each j,
/// a_j x_j ≤ β − min activity of the other terms. Integer bounds are rounded inward; derived
/// continuous bounds are widened by a relative 1e-9 so that round-off never cuts off a point
/// the relaxation would accept. SOS1 probing sets each free member of a group to one (the
/// others to zero) and propagates: members whose probe fails are fixed to zero, and every
/// variable's bounds shrink to the union of its bounds over the surviving probes (valid for
/// every integer-feasible point, since exactly one member is one).

#include <vector>

#include "fmpc/miqp/problem.hpp"

namespace fmpc::miqp::detail {

class Propagator {
 public:
  /// Linear rows of `p` (second-order blocks are skipped). is_int has size n. Called again on
  /// a problem of the same shapes and nonzero pattern, it allocates nothing.
  void setup(const Problem& p, const std::vector<char>& is_int);

  /// Tightens [l, u] in place; false when the bounds cross (infeasible). At most `passes`
  /// sweeps over the rows.
  bool propagate(std::vector<double>& l, std::vector<double>& u, int passes) const;

  /// SOS1 probing over `groups` (variable indices of binaries); false when some group has no
  /// feasible member. Tightens [l, u] in place.
  bool probe_sos1(std::vector<double>& l, std::vector<double>& u,
                  const std::vector<std::vector<int>>& groups, int passes) const;

 private:
  int n_ = 0;
  std::vector<int> rp_, ci_;  // row-major linear rows: row r has entries [rp_[r], rp_[r+1])
  std::vector<int> cp_, ri_;  // the same by column: variable j is in rows [cp_[j], cp_[j+1])
  std::vector<double> val_, rhs_;
  std::vector<char> two_sided_;  // zero-cone row: also -aᵀx ≤ -β
  std::vector<char> is_int_;
  std::vector<int> arp_, arc_, fill_;  // setup scratch: the problem's A by rows, fill pointers
  std::vector<double> arv_;
  mutable std::vector<double> pl_, pu_, ul_, uu_;  // probing scratch
  // Event-driven sweeps: a row is visited again only when one of its variables' bounds
  // moved. `dirty_` marks rows still to visit; `pending_` the rows left dirty when the last
  // propagate() stopped at its pass limit, for the bounds `last_l_`, `last_u_` it returned.
  mutable std::vector<char> dirty_, pending_, base_;
  mutable std::vector<double> last_l_, last_u_;
  mutable bool last_valid_ = false;

  /// Processes the rows r in order; a bound change of variable j marks j's rows dirty (those
  /// after r in this round, those before in the next), so each round does what a full sweep
  /// would (a row whose bounds did not move derives nothing new). At most `passes` rounds.
  bool run(std::vector<double>& l, std::vector<double>& u, int passes) const;
  /// Flags every row of variable j in `rows` (dirty_ or base_).
  void mark_rows(int j, std::vector<char>& rows) const {
    for (int p = cp_[j]; p < cp_[j + 1]; ++p) rows[ri_[p]] = 1;
  }
  void mark_var(int j) const { mark_rows(j, dirty_); }
  bool row_pass(int r, double sign, std::vector<double>& l, std::vector<double>& u,
                bool& changed) const;
};

}  // namespace fmpc::miqp::detail
