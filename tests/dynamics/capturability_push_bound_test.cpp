// The push bound LP (capturability_push_bound.hpp) against independent references: the 1-D
// capture margins of Koolen et al. (capturability.hpp's closed form) for 0, 1, 2, 3 and many
// steps, a fixed-foothold closed form, and a brute-force enumeration in 2-D that simulates the
// LIPM phase by phase (constant CoPs on grids, footholds on grids, double support as a CoP
// switch at a gridded time) and tests the final ICP against the geometric hull of the feet.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fmpc/dynamics/capturability.hpp"
#include "fmpc/dynamics/capturability_push_bound.hpp"

namespace fd = fmpc::dynamics;
using Eigen::Vector2d;

namespace {

fd::Box2 box(double x0, double x1, double y0, double y1) {
  fd::Box2 b;
  b.lo = Vector2d(x0, y0);
  b.hi = Vector2d(x1, y1);
  return b;
}

// 1-D setting: square sole of half-width r, reach |d| <= l on both axes, no double support,
// every step dt after the previous one, the first dt after the push ends.
fd::PushBoundProblem one_dimensional(double r, double l, double dt, int steps) {
  fd::PushBoundProblem p;
  p.omega = 3.2;
  p.mass = 100.0;
  p.duration = 0.1;
  p.icp = Vector2d(0.01, 0.0);
  p.stance_cop = box(-r, r, -r, r);
  p.touchdown_min = p.touchdown_max = p.duration + dt;
  for (int j = 0; j < steps; ++j) {
    fd::PushBoundStep s;
    s.transfer_time = 0.0;
    s.swing_time = dt;
    s.reach = box(-l, l, -l, l);
    s.cop = p.stance_cop;
    p.steps.push_back(s);
  }
  return p;
}

// Force whose push (CoP held at +r during it) ends with the ICP at margin d from the ankle:
// xi(D) = E xi0 - (E - 1)(r - F / (m w^2)) = d.
double force_for_margin(const fd::PushBoundProblem& p, double r, double d) {
  const double E = std::exp(p.omega * p.duration);
  return p.mass * p.omega * p.omega * (d - E * p.icp.x() + (E - 1.0) * r) / (E - 1.0);
}

TEST(CapturePushBound, OneDimensionalMatchesKoolenMargins) {
  const double r = 0.05, l = 0.4, dt = 0.3;
  const fd::PushBoundProblem p = one_dimensional(r, l, dt, 40);
  fd::CaptureLimits lim;
  lim.omega = p.omega;
  lim.min_step_time = dt;
  lim.max_step_length = l;
  lim.cop_radius = r;
  for (int n : {0, 1, 2, 3}) {
    const fd::PushBound b = fd::max_capturable_push(p, n);
    ASSERT_TRUE(b.capturable) << n;
    const double expected = force_for_margin(p, r, fd::capture_margin(lim, n));
    EXPECT_NEAR(b.force, expected, 1e-6 * expected) << "N = " << n;
  }
  // Many steps: the infinite-step margin.
  const fd::PushBound inf = fd::max_capturable_push(p, 40);
  const double expected = force_for_margin(p, r, fd::capture_margin_infinite(lim));
  EXPECT_NEAR(inf.force, expected, 1e-6 * expected);
  // The same sideways and backward (the problem is symmetric).
  fd::PushBoundProblem q = p;
  q.direction = Vector2d(0.0, -1.0);
  q.icp = Vector2d(0.0, -0.01);
  EXPECT_NEAR(fd::max_capturable_push(q, 2).force,
              force_for_margin(p, r, fd::capture_margin(lim, 2)), 1e-6 * expected);
}

TEST(CapturePushBound, FixedFootholdMatchesClosedForm) {
  // One fixed step d forward: captured iff xi(touchdown) <= d + r, with the CoP at +r all along.
  const double r = 0.05, dt = 0.3, d = 0.25;
  fd::PushBoundProblem p = one_dimensional(r, 0.4, dt, 1);
  p.steps[0].fixed_offset = Vector2d(d, 0.0);
  const double margin = r + d * std::exp(-p.omega * dt);  // xi(D) giving d + r at touchdown
  const fd::PushBound b = fd::max_capturable_push(p, 1);
  ASSERT_TRUE(b.capturable);
  EXPECT_NEAR(b.force, force_for_margin(p, r, margin), 1e-6 * b.force);
  // Free footholds can only do better.
  p.steps[0].fixed_offset.reset();
  EXPECT_GT(fd::max_capturable_push(p, 1).force, b.force * 1.1);
}

// ---- Brute force in 2-D ----

struct Halfplane {
  Vector2d n;
  double h;
};

// Convex hull (Andrew's monotone chain) of points as half-planes n.x <= h.
std::vector<Halfplane> hull(std::vector<Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vector2d& a, const Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  const auto cross = [](const Vector2d& o, const Vector2d& a, const Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (const Vector2d& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);  // counter-clockwise
  std::vector<Halfplane> out;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Vector2d e = h[(i + 1) % h.size()] - h[i];
    const Vector2d n = Vector2d(e.y(), -e.x()).normalized();
    out.push_back({n, n.dot(h[i])});
  }
  return out;
}

std::vector<Vector2d> corners(const fd::Box2& b, const Vector2d& at) {
  return {at + b.lo, at + Vector2d(b.hi.x(), b.lo.y()), at + b.hi,
          at + Vector2d(b.lo.x(), b.hi.y())};
}

// Points of a box: its corners, edge midpoints and centre (k = 3) or corners and centre (k = 2).
std::vector<Vector2d> box_points(const fd::Box2& b, int k) {
  std::vector<Vector2d> out = corners(b, Vector2d::Zero());
  out.push_back(0.5 * (b.lo + b.hi));
  if (k == 3) {
    out.push_back(Vector2d(0.5 * (b.lo.x() + b.hi.x()), b.lo.y()));
    out.push_back(Vector2d(0.5 * (b.lo.x() + b.hi.x()), b.hi.y()));
    out.push_back(Vector2d(b.lo.x(), 0.5 * (b.lo.y() + b.hi.y())));
    out.push_back(Vector2d(b.hi.x(), 0.5 * (b.lo.y() + b.hi.y())));
  }
  return out;
}

std::vector<Vector2d> box_grid(const fd::Box2& b, double h) {
  std::vector<Vector2d> out;
  const int nx = static_cast<int>(std::round((b.hi.x() - b.lo.x()) / h));
  const int ny = static_cast<int>(std::round((b.hi.y() - b.lo.y()) / h));
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j)
      out.push_back(Vector2d(b.lo.x() + (b.hi.x() - b.lo.x()) * i / std::max(nx, 1),
                             b.lo.y() + (b.hi.y() - b.lo.y()) * j / std::max(ny, 1)));
  return out;
}

// The ICP after holding the (effective) CoP p for T: p + e^{wT} (xi - p), for the two
// components of an affine-in-F state (value at F = 0, derivative per newton).
struct State {
  Vector2d a, b;  // xi = a + F b
};
State hold(const State& s, const Vector2d& p, double T, double w, const Vector2d& push_per_n,
           double push_time) {
  // Constant CoP p for T; the push F u acts over the first push_time of it (as a CoP shift of
  // -F u / (m w^2)): split in two exact pieces.
  const double E1 = std::exp(w * push_time), E2 = std::exp(w * (T - push_time));
  State o;
  o.a = p + E1 * (s.a - p);
  o.b = E1 * s.b + (E1 - 1.0) * push_per_n;
  o.a = p + E2 * (o.a - p);
  o.b = E2 * o.b;
  return o;
}

// Largest F >= 0 with a + F b in the polygon (or -inf).
double max_force_inside(const State& s, const std::vector<Halfplane>& poly) {
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  for (const Halfplane& hp : poly) {
    const double na = hp.n.dot(s.a) - hp.h, nb = hp.n.dot(s.b);
    if (std::abs(nb) < 1e-15) {
      if (na > 1e-12) return -std::numeric_limits<double>::infinity();
    } else if (nb > 0) {
      hi = std::min(hi, -na / nb);
    } else {
      lo = std::max(lo, -na / nb);
    }
  }
  return lo <= hi ? hi : -std::numeric_limits<double>::infinity();
}

struct Atlas {
  fd::PushBoundProblem p;
  fd::Box2 sole = box(-0.088, 0.173, -0.065, 0.065);
  fd::Box2 reach_left = box(-0.3, 0.7, 0.15, 0.55);
  fd::Box2 reach_right = box(-0.3, 0.7, -0.55, -0.15);
  Atlas(double yaw_deg, double margin) {
    p.omega = std::sqrt(9.81 / 0.95);
    p.mass = 156.0;
    p.duration = 0.1;
    p.direction = Vector2d(std::cos(yaw_deg * M_PI / 180), std::sin(yaw_deg * M_PI / 180));
    p.icp = Vector2d(0.04, 0.06);  // right stance foot at the origin, ICP toward the left foot
    sole = sole.grown(margin);
    p.stance_cop = sole;
    p.touchdown_min = p.touchdown_max = 0.25;
    fd::PushBoundStep left, right;
    left.reach = reach_left;
    left.cop = sole;
    right.reach = reach_right;
    right.cop = sole;
    right.transfer_time = left.transfer_time = 0.25;
    right.swing_time = left.swing_time = 0.7;
    p.steps = {left, right, left};
  }
};

TEST(CapturePushBound, OneStepEqualsBruteForceOverCopAndFootholds) {
  for (double margin : {0.0, 0.06}) {
    for (int deg = 0; deg < 360; deg += 45) {
      const Atlas a(deg, margin);
      const fd::PushBound lp = fd::max_capturable_push(a.p, 1);
      ASSERT_TRUE(lp.capturable);
      const Vector2d push = a.p.direction.normalized() / (a.p.mass * a.p.omega * a.p.omega);
      const State s0{a.p.icp, Vector2d::Zero()};
      double best = -std::numeric_limits<double>::infinity();
      const std::vector<Vector2d> feet = box_grid(a.reach_left, 0.02);
      std::vector<std::vector<Halfplane>> hulls;
      for (const Vector2d& d : feet) {
        std::vector<Vector2d> pts = corners(a.sole, Vector2d::Zero());
        for (const Vector2d& c : corners(a.sole, d)) pts.push_back(c);
        hulls.push_back(hull(pts));
      }
      for (const Vector2d& p0 : box_grid(a.sole, 0.0435)) {
        // The push shifts the effective CoP: hold p0 - F u/(m w^2) for D, then p0.
        const State s = hold(s0, p0, a.p.touchdown_max, a.p.omega, push, a.p.duration);
        for (const auto& h : hulls) best = std::max(best, max_force_inside(s, h));
      }
      EXPECT_LE(best, lp.force * (1 + 1e-7) + 1e-6) << deg << " margin " << margin;
      EXPECT_GE(best, lp.force * 0.995) << deg << " margin " << margin;
    }
  }
}

// Two steps, by enumeration; `touchdown` < the push duration puts part of the push into the
// double support.
void two_steps_against_brute_force(double touchdown) {
  // The second step needs the double support (a CoP switch between the feet at a free time):
  // the LP's perspective variables against an enumeration of switch times.
  for (int deg = 0; deg < 360; deg += 45) {
    Atlas a(deg, 0.0);
    a.p.touchdown_min = a.p.touchdown_max = touchdown;
    const fd::PushBound lp = fd::max_capturable_push(a.p, 2);
    ASSERT_TRUE(lp.capturable);
    const double w = a.p.omega, D = a.p.duration;
    const Vector2d push = a.p.direction.normalized() / (a.p.mass * w * w);
    const State s0{a.p.icp, Vector2d::Zero()};
    const std::vector<Vector2d> cops = box_points(a.sole, 2);
    const std::vector<Vector2d> d1s = box_grid(a.reach_left, 0.1);
    const std::vector<Vector2d> d2s = box_grid(a.reach_right, 0.1);
    // Final hulls about foot 1 (the frame after the double support) for each second step.
    std::vector<std::vector<Halfplane>> hulls;
    for (const Vector2d& d : d2s) {
      std::vector<Vector2d> pts = corners(a.sole, Vector2d::Zero());
      for (const Vector2d& c : corners(a.sole, d)) pts.push_back(c);
      hulls.push_back(hull(pts));
    }
    const double Td = a.p.steps[1].transfer_time, Ts = a.p.steps[1].swing_time;
    // Push time inside a hold starting at t0 of length T (the push covers [0, D]).
    const auto overlap = [&](double t0, double T) { return std::clamp(D - t0, 0.0, T); };
    double best = -std::numeric_limits<double>::infinity();
    for (const Vector2d& p0 : cops) {
      const State s1 = hold(s0, p0, touchdown, w, push, overlap(0.0, touchdown));
      for (const Vector2d& d1 : d1s) {
        for (double frac : {0.0, 0.25, 0.5, 0.75, 1.0}) {
          for (const Vector2d& qa : cops) {
            // Double support, in the frame of the first stance foot: CoP qa on it for frac Td,
            // then qb on the landed foot (at d1); then move to the landed foot's frame.
            const State s2 = hold(s1, qa, frac * Td, w, push, overlap(touchdown, frac * Td));
            for (const Vector2d& qb : cops) {
              const double t2 = touchdown + frac * Td;
              State s3 = hold(s2, d1 + qb, (1 - frac) * Td, w, push, overlap(t2, (1 - frac) * Td));
              s3.a -= d1;
              for (const Vector2d& p1 : cops) {
                const State s4 = hold(s3, p1, Ts, w, push, overlap(touchdown + Td, Ts));
                for (const auto& h : hulls) best = std::max(best, max_force_inside(s4, h));
              }
            }
          }
        }
      }
    }
    EXPECT_LE(best, lp.force * (1 + 1e-7) + 1e-6) << deg;
    EXPECT_GE(best, lp.force * 0.99) << deg;
  }
}

TEST(CapturePushBound, TwoStepsWithDoubleSupportEqualsBruteForce) {
  two_steps_against_brute_force(0.25);
}

TEST(CapturePushBound, PushIntoTheDoubleSupportEqualsBruteForce) {
  two_steps_against_brute_force(0.05);
}

TEST(CapturePushBound, PushOutlastingTheLastTouchdownMatchesClosedForm) {
  // 1-D, one step at tau < D: after the touchdown the CoP may use the whole hull [-r, d + r]
  // while the push goes on; best is d = l and the CoP at l + r, and the ICP must end in the hull:
  // xi(tau) = E1 xi0 - (E1 - 1)(r - f), xi(D) = E2 xi(tau) - (E2 - 1)(l + r - f) <= l + r.
  const double r = 0.05, l = 0.4, tau = 0.04;
  fd::PushBoundProblem p = one_dimensional(r, l, 0.3, 1);
  p.touchdown_min = p.touchdown_max = tau;
  const double w = p.omega, E1 = std::exp(w * tau), E2 = std::exp(w * (p.duration - tau));
  // xi(D) = E2 E1 xi0 - E2 (E1 - 1) r - (E2 - 1)(l + r) + f (E2 (E1 - 1) + E2 - 1)
  const double f = (l + r - E2 * E1 * p.icp.x() + E2 * (E1 - 1) * r + (E2 - 1) * (l + r)) /
                   (E2 * (E1 - 1) + E2 - 1);
  const fd::PushBound b = fd::max_capturable_push(p, 1);
  ASSERT_TRUE(b.capturable);
  EXPECT_NEAR(b.force, f * p.mass * w * w, 1e-6 * b.force);
}

TEST(CapturePushBound, TouchdownWindowIsTheBestGridTime) {
  Atlas a(0.0, 0.0);
  a.p.touchdown_min = 0.15;
  a.p.touchdown_max = 0.25;
  a.p.touchdown_grid = 0.01;
  const fd::PushBound win = fd::max_capturable_push(a.p, 3);
  EXPECT_EQ(win.lp_solves, 11);
  double best = 0.0;
  for (int k = 0; k <= 10; ++k) {
    const double td = 0.15 + 0.01 * k;
    const std::optional<double> f = fd::max_capturable_push_at(a.p, 3, td);
    ASSERT_TRUE(f.has_value());
    best = std::max(best, *f);
  }
  EXPECT_NEAR(win.force, best, 1e-9 * best);
  // A forward push is better met by an earlier step.
  EXPECT_LT(win.touchdown, 0.25);
  EXPECT_GT(win.force, *fd::max_capturable_push_at(a.p, 3, 0.25));
}

TEST(CapturePushBound, ConvergesAsStepsAreAdded) {
  for (int deg = 0; deg < 360; deg += 45) {
    Atlas a(deg, 0.0);
    const fd::PushBoundStep left = a.p.steps[0], right = a.p.steps[1];
    a.p.steps = {left, right, left, right, left, right};
    std::vector<double> f;
    for (int n = 1; n <= 6; ++n) f.push_back(fd::max_capturable_push(a.p, n).force);
    // Each step changes the bound by about e^{-w 0.95} ~ 5 % of the previous change.
    EXPECT_LT(std::abs(f[5] - f[4]), 1e-3 * f[5]) << deg;
  }
}

TEST(CapturePushBound, RefusesBadInput) {
  const auto expect_throw = [](fd::PushBoundProblem p, const std::string& field) {
    try {
      fd::max_capturable_push(p, 1);
      FAIL() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field + ": expected"), std::string::npos) << e.what();
    }
  };
  const fd::PushBoundProblem good = one_dimensional(0.05, 0.4, 0.3, 2);
  fd::PushBoundProblem p = good;
  p.omega = -1;
  expect_throw(p, "omega");
  p = good;
  p.touchdown_max = p.touchdown_min - 0.1;
  expect_throw(p, "touchdown_max");
  p = good;
  p.steps[1].reach.hi.x() = -1.0;
  expect_throw(p, "steps[1].reach.x");
  p = good;
  p.steps[0].fixed_offset = Vector2d(2.0, 0.0);
  expect_throw(p, "steps[0].fixed_offset");
  EXPECT_THROW(fd::max_capturable_push(good, 3), std::invalid_argument);
}

}  // namespace
