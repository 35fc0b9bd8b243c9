#include "fmpc/reachability/piecewise_trig.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::reachability {
namespace {

using miqp::refuse;

// Largest |f(θ) − (gθ + h)| on [lo, hi] for a chord through the endpoints: the error vanishes at
// both ends, so its extremes are where f'(θ) = g. `roots` lists the solutions of f' = g in one
// period; every 2π shift of them inside [lo, hi] is checked.
template <class F>
double chord_error(F f, double g, double h, double lo, double hi, const double (&roots)[2]) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  double worst = 0.0;
  for (double base : roots) {
    const long k_lo = static_cast<long>(std::floor((lo - base) / two_pi));
    const long k_hi = static_cast<long>(std::ceil((hi - base) / two_pi));
    for (long k = k_lo; k <= k_hi; ++k) {
      const double t = base + two_pi * static_cast<double>(k);
      if (t >= lo && t <= hi) worst = std::max(worst, std::abs(f(t) - (g * t + h)));
    }
  }
  return worst;
}

}  // namespace

double SegmentBigM::max() const {
  return std::max({theta_lower, theta_upper, sin_above, sin_below, cos_above, cos_below});
}

PiecewiseSinCos::PiecewiseSinCos(double theta_min, double theta_max, int segments) {
  if (!std::isfinite(theta_min) || !std::isfinite(theta_max) || !(theta_min < theta_max))
    refuse("theta_min, theta_max", "finite theta_min < theta_max",
           std::to_string(theta_min) + ", " + std::to_string(theta_max));
  if (segments < 1) refuse("segments", "at least 1", std::to_string(segments));
  const int L = segments;
  breakpoints_.resize(L + 1);
  for (int i = 0; i <= L; ++i)
    breakpoints_[i] = theta_min + (theta_max - theta_min) * static_cast<double>(i) / L;
  breakpoints_[L] = theta_max;  // exact end despite rounding

  std::vector<double> sin_at(L + 1), cos_at(L + 1);
  for (int i = 0; i <= L; ++i) {
    sin_at[i] = std::sin(breakpoints_[i]);
    cos_at[i] = std::cos(breakpoints_[i]);
  }
  for (int l = 0; l < L; ++l) {
    const double lo = breakpoints_[l], hi = breakpoints_[l + 1];
    const double gs = (sin_at[l + 1] - sin_at[l]) / (hi - lo);
    const double gc = (cos_at[l + 1] - cos_at[l]) / (hi - lo);
    sin_slope_.push_back(gs);
    sin_intercept_.push_back(sin_at[l] - gs * lo);
    cos_slope_.push_back(gc);
    cos_intercept_.push_back(cos_at[l] - gc * lo);
    // sin' = cos = g at ±acos(g); cos' = −sin = g at −asin(g) and π + asin(g). By the mean value
    // theorem |g| ≤ 1; the clamp guards against rounding.
    const double as = std::acos(std::clamp(gs, -1.0, 1.0));
    const double ac = std::asin(std::clamp(gc, -1.0, 1.0));
    const double sin_roots[2] = {as, -as};
    const double cos_roots[2] = {-ac, std::numbers::pi + ac};
    sin_error_.push_back(chord_error([](double t) { return std::sin(t); }, gs, sin_intercept_[l],
                                     lo, hi, sin_roots));
    cos_error_.push_back(chord_error([](double t) { return std::cos(t); }, gc, cos_intercept_[l],
                                     lo, hi, cos_roots));
  }

  // Tightest big-M: the largest left-hand side over points the exact disjunction admits with
  // segment l not selected. Those points have θ in another closed segment k and (s, c) equal to
  // the piecewise-linear interpolant there. Each difference (interpolant − chord_l) is linear on
  // every segment, so its maximum over the other segments is attained at one of their
  // breakpoints; as segment l shares a breakpoint with a neighbour (L ≥ 2) where the difference is
  // zero, taking all breakpoints gives the same maximum.
  big_m_.resize(L);
  if (L == 1) return;  // Σ z = 1 forces the only binary to one: no row is ever relaxed.
  for (int l = 0; l < L; ++l) {
    SegmentBigM& M = big_m_[l];
    // θ ranges over [φ_0, φ_l] ∪ [φ_{l+1}, φ_L] when segment l is not selected.
    M.theta_lower =
        (l == 0) ? breakpoints_[0] - breakpoints_[1] : breakpoints_[l] - breakpoints_[0];
    M.theta_upper = (l == L - 1) ? breakpoints_[L - 1] - breakpoints_[L]
                                 : breakpoints_[L] - breakpoints_[l + 1];
    M.sin_above = M.sin_below = M.cos_above = M.cos_below = 0.0;
    for (int i = 0; i <= L; ++i) {
      const double ds = sin_at[i] - (sin_slope_[l] * breakpoints_[i] + sin_intercept_[l]);
      const double dc = cos_at[i] - (cos_slope_[l] * breakpoints_[i] + cos_intercept_[l]);
      M.sin_above = std::max(M.sin_above, ds);
      M.sin_below = std::max(M.sin_below, -ds);
      M.cos_above = std::max(M.cos_above, dc);
      M.cos_below = std::max(M.cos_below, -dc);
    }
  }
}

PiecewiseSinCos PiecewiseSinCos::around(double nominal_yaw, double half_width, int segments) {
  if (!(half_width > 0.0)) refuse("half_width", "a positive angle", std::to_string(half_width));
  return PiecewiseSinCos(nominal_yaw - half_width, nominal_yaw + half_width, segments);
}

int PiecewiseSinCos::segment_of(double theta) const {
  if (!(theta >= theta_min() && theta <= theta_max()))
    refuse("theta",
           "a yaw in [" + std::to_string(theta_min()) + ", " + std::to_string(theta_max()) + "]",
           std::to_string(theta));
  const auto it = std::lower_bound(breakpoints_.begin() + 1, breakpoints_.end(), theta);
  return std::min(static_cast<int>(it - breakpoints_.begin()) - 1, segments() - 1);
}

double PiecewiseSinCos::sin(double theta) const {
  const int l = segment_of(theta);
  return sin_slope_[l] * theta + sin_intercept_[l];
}

double PiecewiseSinCos::cos(double theta) const {
  const int l = segment_of(theta);
  return cos_slope_[l] * theta + cos_intercept_[l];
}

double PiecewiseSinCos::max_sin_error() const {
  return *std::max_element(sin_error_.begin(), sin_error_.end());
}

double PiecewiseSinCos::max_cos_error() const {
  return *std::max_element(cos_error_.begin(), cos_error_.end());
}

double PiecewiseSinCos::rotation_error_bound() const {
  return std::hypot(max_sin_error(), max_cos_error());
}

double PiecewiseSinCos::max_big_m() const {
  double m = 0.0;
  for (const SegmentBigM& s : big_m_) m = std::max(m, s.max());
  return m;
}

}  // namespace fmpc::reachability
