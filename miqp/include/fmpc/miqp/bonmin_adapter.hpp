#pragma once
/// @file bonmin_adapter.hpp
/// The mixed-integer problem of problem.hpp solved by Bonmin 1.8 (Bonami et al., "An algorithmic
/// framework for convex mixed integer nonlinear programs", Discrete Optimization 5, 2008) with its
/// NLP-based branch-and-bound B-BB (Ipopt relaxations at every node). Used as the reference peer
/// of our branch-and-bound in tests and benchmarks; see docs/miqp_bnb.md.
///
/// Rows are passed as in the Ipopt adapter: zero and nonnegative rows are linear constraints, a
/// second-order cone (t, u) = b_k - A_k x becomes t ≥ 0 (linear) and ‖u‖² - t² ≤ 0 (quadratic).
/// Integer variables get Bonmin's INTEGER type (BINARY when their bounds are [0, 1]).

#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/problem.hpp"

namespace fmpc::miqp {

/// Options passed to Bonmin (defaults consistent with BnbSettings).
struct BonminSettings {
  double rel_gap = 1e-6;  ///< stop when (upper - lower) ≤ rel_gap · max(1, |upper - r|) ...
  double abs_gap = 1e-9;  ///< ... or upper - lower ≤ abs_gap
  double integrality_tol = 1e-6;  ///< bonmin.integer_tolerance
  long node_limit = 1000000;      ///< bonmin.node_limit
  double time_limit_s = 0.0;      ///< bonmin.time_limit (seconds); 0: none
  double nlp_tol = 1e-8;          ///< Ipopt tol of the node relaxations
  bool verbose = false;           ///< Bonmin's and Ipopt's logs on stdout
};

/// Solves the problem with Bonmin's B-BB. Throws std::invalid_argument (Problem::validate, or
/// invalid settings); every failure inside Bonmin becomes MipStatus::numerical_error (no
/// exception escapes). nodes is Bonmin's node count, relaxations stays 0 (not reported), x and
/// objective are re-evaluated on the problem (objective includes r).
BnbResult solve_bonmin(const Problem& problem, const BonminSettings& settings = {});

}  // namespace fmpc::miqp
