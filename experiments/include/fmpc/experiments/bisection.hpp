#pragma once
/// @file bisection.hpp
/// The one threshold bisection of the toolkit: the largest value of a parameter at which a run
/// still passes (a push the robot recovers from), used by the sweep engine's `bisection:` and by
/// max_recoverable_push (`fmpc sim --max-push`, `fmpc compare`).

namespace fmpc::experiments {

/// How a bisection ended.
enum class BisectionOutcome {
  fails_at_low,    ///< the run fails at `low` already (no passing value)
  passes_at_high,  ///< the run passes at `high` (the threshold is above the bracket)
  bracketed,       ///< pass <= threshold < fail with fail - pass <= tolerance
};

/// Result: the largest value known to pass and the smallest known to fail.
struct BisectionResult {
  BisectionOutcome outcome = BisectionOutcome::bracketed;
  double pass = 0.0;  ///< meaningful unless fails_at_low
  double fail = 0.0;  ///< meaningful unless passes_at_high
  int evaluations = 0;
};

/// Evaluates `passes(low)`, then `passes(high)`, then halves [pass, fail] at
/// pass + (fail - pass) / 2 until it is no wider than `tolerance`. `passes` is called once per
/// evaluation, in that order (callers may record what each run produced).
template <typename Passes>
BisectionResult bisect_threshold(double low, double high, double tolerance, Passes&& passes) {
  BisectionResult r;
  ++r.evaluations;
  if (!passes(low)) {
    r.outcome = BisectionOutcome::fails_at_low;
    r.fail = low;
    return r;
  }
  ++r.evaluations;
  if (passes(high)) {
    r.outcome = BisectionOutcome::passes_at_high;
    r.pass = high;
    return r;
  }
  double lo = low, hi = high;
  while (hi - lo > tolerance) {
    const double mid = lo + 0.5 * (hi - lo);
    ++r.evaluations;
    (passes(mid) ? lo : hi) = mid;
  }
  r.pass = lo;
  r.fail = hi;
  return r;
}

}  // namespace fmpc::experiments
