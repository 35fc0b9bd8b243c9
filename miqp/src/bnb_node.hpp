#pragma once
/// @file bnb_node.hpp
/// The node of the branch-and-bound search and the outcome of its relaxation (internal;
/// docs/miqp_bnb.md, "Search").

#include <Eigen/Dense>
#include <chrono>
#include <limits>
#include <vector>

namespace fmpc::miqp::detail {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Outcome of one node relaxation.
struct Relaxation {
  /// cutoff: stopped early with a dual bound (objective) at which the node is pruned.
  enum class Kind { solved, infeasible, unbounded, failed, cutoff } kind = Kind::failed;
  double objective = kInf;
  Eigen::VectorXd x;
};

/// One open node: bounds of the integer variables (in the order of the search's integer list)
/// and the lower bound inherited from its parent's relaxation.
struct Node {
  long id = 0;
  int depth = 0;
  double bound = -kInf;
  std::vector<double> lb, ub;
  // Pseudocost bookkeeping: the branching that created this node.
  int branch_int = -1;    // index into the integer list, -1 for SOS1 / root
  int branch_group = -1;  // SOS1 group of the branching, -1 for a variable / root
  int direction = 0;      // -1 down (left part of a group), +1 up (right part)
  double fraction = 0.0;  // distance the branching moved the variable (group: mass removed)
  /// The node's relaxation when strong branching solved it already (bounds propagated): its
  /// index in the search's pool of kept relaxations, -1 when there is none.
  int pre = -1;
};

/// Best-bound order of the open nodes; ties go to the oldest node, so the search is
/// deterministic.
struct NodeOrder {
  bool operator()(const Node& a, const Node& b) const {
    if (a.bound != b.bound) return a.bound > b.bound;  // smallest bound first
    return a.id > b.id;                                // then oldest
  }
};

}  // namespace fmpc::miqp::detail
