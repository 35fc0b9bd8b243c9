#pragma once
/// @file bisection.hpp
/// The one threshold bisection of the toolkit: the largest value of a parameter at which a run
/// still passes (a push the robot recovers from), used by the sweep engine's `bisection:` and by
/// max_recoverable_push (`fmpc sim --max-push`, `fmpc compare`). Bisection finds one crossing
/// from pass to fail; when success is not monotone in the parameter (a full-body walk that falls
/// at 384 N and recovers at 391 N) that crossing need not be the lowest one, so the search can
/// check its result on a few more values below it (BisectionVerify) and report what it found.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace fmpc::experiments {

/// How a bisection ended.
enum class BisectionOutcome {
  fails_at_low,    ///< the run fails at `low` already (no passing value)
  passes_at_high,  ///< the run passes at `high` (the threshold is above the bracket)
  bracketed,       ///< pass <= threshold < fail with fail - pass <= tolerance
};

/// The check of monotonicity after the bisection: `count` values pass - spacing, pass -
/// 2 spacing, ... below the result (those above `low`, which is known to pass), repeated below
/// each lower result a failure leads to. count 0: no check (the plain bisection).
struct BisectionVerify {
  int count = 0;
  double spacing = 0.0;  ///< > 0 when count > 0
};

/// Result: the largest value known to pass and the smallest known to fail.
struct BisectionResult {
  BisectionOutcome outcome = BisectionOutcome::bracketed;
  /// Largest value below which every evaluated value passed (the reported threshold); it passed
  /// itself. Meaningful unless fails_at_low.
  double pass = 0.0;
  double fail = 0.0;    ///< smallest evaluated value that failed; meaningful unless passes_at_high
  int evaluations = 0;  ///< calls of `passes` (each value is evaluated once)
  /// Every evaluated failure lies above every evaluated pass. False when the verification found
  /// a failure below the bisection's pass; `pass`/`fail` are then re-bracketed below the lowest
  /// failure found.
  bool monotone = true;
  /// Largest evaluated value that passed (the bisection's own pass; above `fail` when not
  /// monotone). Meaningful unless fails_at_low.
  double largest_pass = 0.0;
  int verify_evaluations = 0;  ///< evaluations of the verification values (all repetitions)
  /// Lowest verification value of the last check, the one below `pass` (NaN when none was
  /// evaluated: no check asked, fails_at_low, or every value was at or below `low`).
  double verified_from = std::numeric_limits<double>::quiet_NaN();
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
    r.pass = r.largest_pass = high;
    return r;
  }
  double lo = low, hi = high;
  while (hi - lo > tolerance) {
    const double mid = lo + 0.5 * (hi - lo);
    ++r.evaluations;
    (passes(mid) ? lo : hi) = mid;
  }
  r.pass = r.largest_pass = lo;
  r.fail = hi;
  return r;
}

/// The bisection above, then its check (a plain bisection when verify.count is 0):
///  1. evaluates the verification values t - k spacing (k = 1..count, only those above `low`)
///     below t, the bisection's pass;
///  2. when one of them fails, the result is not monotone: [largest passing value below the
///     lowest failing value evaluated, that failure] is bisected to `tolerance` again, t becomes
///     its lower end, and step 1 is repeated below the new t, until the `count` values below t
///     all pass. Then `pass` = t is the largest value below which every evaluated value passed,
///     and the `count` values t - spacing, ... (above `low`) are among them.
/// Every evaluation of the plain bisection comes first and in its order; a value is never
/// evaluated twice. Bisection alone keeps its invariant (every evaluated pass lies below every
/// evaluated failure), so only values outside its path can show a failure below its pass. Each
/// repetition lowers t by more than `spacing`, so the search ends (at `low` at the latest).
template <typename Passes>
BisectionResult bisect_threshold(double low, double high, double tolerance,
                                 const BisectionVerify& verify, Passes&& passes) {
  std::vector<std::pair<double, bool>> seen;
  int calls = 0;
  const auto evaluate = [&](double x) {
    for (const auto& [value, ok] : seen)
      if (value == x) return ok;
    ++calls;
    const bool ok = passes(x);
    seen.emplace_back(x, ok);
    return ok;
  };
  const auto lowest_fail = [&] {
    double f = std::numeric_limits<double>::infinity();
    for (const auto& [value, ok] : seen)
      if (!ok) f = std::min(f, value);
    return f;
  };
  BisectionResult r = bisect_threshold(low, high, tolerance, evaluate);
  if (verify.count <= 0 || r.outcome == BisectionOutcome::fails_at_low) return r;
  double top = r.largest_pass;
  while (true) {
    const int before = calls;
    r.verified_from = std::numeric_limits<double>::quiet_NaN();
    for (int k = 1; k <= verify.count; ++k) {
      const double x = top - static_cast<double>(k) * verify.spacing;
      if (!(x > low)) break;
      evaluate(x);
      r.verified_from = x;
    }
    r.verify_evaluations += calls - before;
    const double fail = lowest_fail();
    if (fail > top) break;  // every checked value below `top` passed
    // A failure below a pass: bisect again between it and the largest pass below it (`low` at
    // worst, which passed), then check below the new lower end.
    r.monotone = false;
    double lo = low;
    for (const auto& [value, ok] : seen)
      if (ok && value < fail) lo = std::max(lo, value);
    double hi = fail;
    while (hi - lo > tolerance) {
      const double mid = lo + 0.5 * (hi - lo);
      (evaluate(mid) ? lo : hi) = mid;
    }
    r.outcome = BisectionOutcome::bracketed;
    top = lo;
  }
  r.pass = top;
  if (!r.monotone) r.fail = lowest_fail();
  r.evaluations = calls;
  return r;
}

}  // namespace fmpc::experiments
