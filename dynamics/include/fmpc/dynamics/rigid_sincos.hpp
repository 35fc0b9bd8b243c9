#pragma once
// Inline sine and cosine of a joint angle for the rigid-body traversals (rigid_body.cpp).
//
// The libm call (`sincos`) costs about a third of an RNEA on the 36-DoF humanoids: it is an
// out-of-line call through the PLT with a general range reduction. Joint angles are small, so
// this version reduces x by the nearest multiple n of pi/2 in three 33-bit pieces (Cody and
// Waite; each n * piece is exact for |n| < 2^20, so the reduced r is accurate to about half an
// ulp) and evaluates the classic fdlibm minimax polynomials on |r| <= pi/4, which are accurate to
// below one ulp there; the quadrant n mod 4 then swaps and negates without branches. Arguments
// with |x| > 1e5, infinities and NaN go to the libm call. Tested against std::sin / std::cos in
// tests/dynamics/rigid_algorithms_test.cpp (within 2 ulp of the result's magnitude, at most 1).

#include <cmath>

namespace fmpc::dynamics {

/// Largest |x| the inline reduction takes; larger arguments, infinities and NaN go to libm.
inline constexpr double kJointSincosMax = 1e5;

/// sin and cos of x for |x| <= kJointSincosMax (no check; branch-free, so loops over it can be
/// vectorized).
[[gnu::always_inline]] inline void joint_sincos_unchecked(double x, double& s, double& c) {
  // n = round(x 2/pi) by the 1.5 * 2^52 shift (round to nearest; |x 2/pi| < 2^51).
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52
  const double fn = (x * kTwoOverPi + kShift) - kShift;
  const int n = static_cast<int>(fn);
  // pi/2 = kPio2a + kPio2b + kPio2c + O(1e-31), kPio2a and kPio2b with 33 significant bits.
  constexpr double kPio2a = 1.57079632673412561417e+00;
  constexpr double kPio2b = 6.07710050630396597660e-11;
  constexpr double kPio2c = 2.02226624871116645580e-21;
  const double r = ((x - fn * kPio2a) - fn * kPio2b) - fn * kPio2c;
  const double z = r * r;
  // sin(r) = r + r^3 (S1 + z S2 + ... + z^5 S6) on |r| <= pi/4 (fdlibm __kernel_sin).
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double ps = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  const double sr = r + (z * r) * (S1 + z * ps);
  // cos(r) = 1 - z/2 + z^2 (C1 + ... + z^5 C6) (fdlibm __kernel_cos), 1 - z/2 compensated.
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double pc = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
  const double hz = 0.5 * z;
  const double w = 1.0 - hz;
  const double cr = w + (((1.0 - w) - hz) + z * pc);
  // Quadrant n mod 4: (sin, cos)(x) = (sr, cr), (cr, -sr), (-sr, -cr), (-cr, sr). The selects
  // are products with 0 or 1 (exact), the signs products with +-1.
  const double swap = static_cast<double>(n & 1);
  const double keep = 1.0 - swap;
  const double sign_s = 1.0 - static_cast<double>(n & 2);
  const double sign_c = 1.0 - static_cast<double>((n + 1) & 2);
  s = sign_s * (keep * sr + swap * cr);
  c = sign_c * (keep * cr + swap * sr);
}

/// sin and cos of x (any double).
[[gnu::always_inline]] inline void joint_sincos(double x, double& s, double& c) {
  if (!(std::fabs(x) <= kJointSincosMax)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  joint_sincos_unchecked(x, s, c);
}

/// s[k], c[k] = sin, cos of x[k] for k < n: one range check over the batch, then the
/// branch-free kernel (independent iterations, so their latencies overlap).
inline void joint_sincos(const double* x, int n, double* s, double* c) {
  bool in_range = true;
  for (int k = 0; k < n; ++k) in_range &= std::fabs(x[k]) <= kJointSincosMax;
  if (in_range) {
    for (int k = 0; k < n; ++k) joint_sincos_unchecked(x[k], s[k], c[k]);
  } else {
    for (int k = 0; k < n; ++k) joint_sincos(x[k], s[k], c[k]);
  }
}

}  // namespace fmpc::dynamics
