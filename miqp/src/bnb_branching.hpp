#pragma once
/// @file bnb_branching.hpp
/// Bookkeeping of the branching rules: pseudocost tables and an SOS1 group branching
/// (internal; docs/miqp_bnb.md, "Search" and "SOS1 group pseudocosts").

#include <algorithm>
#include <cstddef>
#include <vector>

#include "bnb_node.hpp"

namespace fmpc::miqp::detail {

/// Pseudocosts of a set of entries (integer variables or SOS1 groups): per direction
/// (0 down / left child, 1 up / right child) the sum of the recorded bound gains per unit of
/// distance and their number.
struct PseudocostTable {
  std::vector<double> sum[2];
  std::vector<int> count[2];

  void reset(std::size_t entries) {
    for (int d = 0; d < 2; ++d) {
      sum[d].assign(entries, 0.0);
      count[d].assign(entries, 0);
    }
  }
  /// Both directions of entry k have at least `samples` records.
  bool reliable(int k, int samples) const {
    return count[0][k] >= samples && count[1][k] >= samples;
  }
  void record(int k, int dir, double gain_per_unit) {
    const int d = dir > 0 ? 1 : 0;
    sum[d][k] += gain_per_unit;
    ++count[d][k];
  }
  /// The mean gain of entry k in direction dir; for an entry without records the average over
  /// the entries that have some, or 1 when none has.
  double mean(int k, int dir) const {
    const int d = dir > 0 ? 1 : 0;
    if (count[d][k] > 0) return sum[d][k] / count[d][k];
    double s = 0.0;
    int c = 0;
    for (std::size_t i = 0; i < sum[d].size(); ++i)
      if (count[d][i] > 0) {
        s += sum[d][i] / count[d][i];
        ++c;
      }
    return c > 0 ? s / c : 1.0;
  }
};

/// Product rule of reliability branching (Achterberg, Koch & Martin 2005): predicted gains of
/// the two children, each floored so that one zero side does not hide the other.
inline double product_score(double down, double up) {
  return std::max(down, 1e-6) * std::max(up, 1e-6);
}

/// A branching on an SOS1 group: its free members `grp` at the node (positions in the integer
/// list), split into a left part [0, split] and the rest, the relaxation's mass on each part,
/// and what strong branching solved of the two children (index 0 left, 1 right): whether it
/// kept a relaxation, the relaxation and the bounds it was solved on. The storage is kept by
/// the search (one GroupBranch per candidate group, reused at every node).
struct GroupBranch {
  int g = -1;
  std::vector<int> grp;
  std::size_t split = 0;
  double left = 0.0, right = 0.0;
  struct Solved {
    bool kept = false;  // rel holds the child's solved or infeasible relaxation
    Relaxation rel;
    std::vector<double> lb, ub;
  } child[2];
  /// Fixes to zero, in `ub`, the members outside child `side`'s part.
  void close_other_part(int side, std::vector<double>& ub) const {
    for (std::size_t i = 0; i < grp.size(); ++i)
      if ((side == 0) == (i > split)) ub[grp[i]] = 0.0;
  }
};

}  // namespace fmpc::miqp::detail
