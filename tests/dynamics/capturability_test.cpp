#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "fmpc/dynamics/capturability.hpp"
#include "fmpc/dynamics/lipm.hpp"
#include "rk4.hpp"

namespace fd = fmpc::dynamics;
using fmpc::dynamics::testing::rk4;

namespace {

// Brute force over a grid of ICP offsets e from the stance ankle (the LIPM's capturability does
// not depend on the CoM once the ICP is known). One step: hold a CoP p for a step time t >= dt_s
// (LIPM simulated with RK4 from x = 0, xd = w e), then put the ankle anywhere within l_max.
// capturable[N][i] says whether grid offset i is N-step capturable.
class BruteForce {
 public:
  BruteForce(const fd::CaptureLimits& lim, double half_width, int n_grid)
      : lim_(lim), lo_(-half_width), h_(2 * half_width / (n_grid - 1)), n_(n_grid) {
    const double r = lim.cop_radius;
    const std::vector<double> cops =
        r > 0 ? std::vector<double>{-r, -0.5 * r, 0.0, 0.5 * r, r} : std::vector<double>{0.0};
    for (int i = 0; i < n_; ++i) {
      const double e = offset(i);
      for (double p : cops) {
        for (double scale : {1.0, 1.3, 1.7}) {
          const double w = lim.omega;
          auto f = [&](double, const Eigen::VectorXd& q) {
            Eigen::VectorXd d(2);
            d << q[1], w * w * (q[0] - p);  // eq. 2.1
            return d;
          };
          Eigen::VectorXd q(2);
          q << 0.0, w * e;
          q = rk4(f, 0.0, scale * lim.min_step_time, q, 60);
          touchdown_[i].push_back(q[0] + q[1] / w);
        }
      }
    }
    std::vector<bool> c0(n_);
    for (int i = 0; i < n_; ++i) c0[i] = std::abs(offset(i)) <= r + 0.5 * h_;
    sets_.push_back(c0);
  }

  double offset(int i) const { return lo_ + i * h_; }

  const std::vector<bool>& capturable(int n) {
    while (static_cast<int>(sets_.size()) <= n) {
      const std::vector<bool>& prev = sets_.back();
      std::vector<bool> next(n_, false);
      for (int i = 0; i < n_; ++i) {
        for (double e1 : touchdown_[i]) {
          // Steps on the grid spacing (a point foot must land right under the ICP).
          const long kmax = static_cast<long>(std::floor(lim_.max_step_length / h_));
          for (long k = -kmax; k <= kmax && !next[i]; ++k) {
            const long j = std::lround((e1 - k * h_ - lo_) / h_);
            if (j >= 0 && j < n_ && prev[static_cast<std::size_t>(j)]) next[i] = true;
          }
        }
      }
      sets_.push_back(next);
    }
    return sets_[n];
  }

 private:
  fd::CaptureLimits lim_;
  double lo_, h_;
  int n_;
  std::vector<std::vector<double>> touchdown_ = std::vector<std::vector<double>>(n_);
  std::vector<std::vector<bool>> sets_;
};

void expect_margins_match(const fd::CaptureLimits& lim) {
  const double dinf = fd::capture_margin_infinite(lim);
  BruteForce bf(lim, 1.3 * dinf, 521);
  const double tol = 0.012;
  for (int n : {0, 1, 2, 3, 25}) {
    const double d = n == 25 ? dinf : fd::capture_margin(lim, n);
    const std::vector<bool>& c = bf.capturable(n);
    int inside = 0, outside = 0;
    for (int i = 0; i < static_cast<int>(c.size()); ++i) {
      const double e = std::abs(bf.offset(i));
      if (e < d - tol) {
        EXPECT_TRUE(c[i]) << "N = " << n << ", |e| = " << e << ", d_N = " << d;
        ++inside;
      } else if (e > d + tol) {
        EXPECT_FALSE(c[i]) << "N = " << n << ", |e| = " << e << ", d_N = " << d;
        ++outside;
      }
    }
    EXPECT_GT(outside, 10);
    if (n > 0 || lim.cop_radius > 0) {
      EXPECT_GT(inside, 10);
    }
  }
}

}  // namespace

TEST(Capturability, MarginsFollowTheRecursionAndConverge) {
  fd::CaptureLimits lim{3.2, 0.3, 0.6, 0.05};
  const double b = std::exp(-3.2 * 0.3);
  EXPECT_DOUBLE_EQ(fd::capture_margin(lim, 0), 0.05);
  EXPECT_NEAR(fd::capture_margin(lim, 1), 0.05 + 0.6 * b, 1e-15);
  EXPECT_NEAR(fd::capture_margin(lim, 60), fd::capture_margin_infinite(lim), 1e-12);
  lim.cop_radius = 0.0;
  EXPECT_NEAR(fd::capture_margin(lim, 3), 0.6 * (b + b * b + b * b * b), 1e-15);
  EXPECT_EQ(fd::steps_to_capture({0.0, 0.0}, {0.0, 0.0}, lim, 3).value(), 0);
  EXPECT_EQ(fd::steps_to_capture({0.3, 0.1}, {0.0, 0.0}, lim, 3).value(), 2);
  EXPECT_FALSE(fd::steps_to_capture({2.0, 0.0}, {0.0, 0.0}, lim, 10).has_value());
  lim.min_step_time = 0.0;
  EXPECT_THROW(fd::capture_margin(lim, 1), std::invalid_argument);
}

TEST(Capturability, PointFootMarginsMatchABruteForceSearch) {
  expect_margins_match({3.2, 0.3, 0.5, 0.0});
}

TEST(Capturability, FiniteFootMarginsMatchABruteForceSearch) {
  expect_margins_match({3.2, 0.35, 0.4, 0.08});
}

TEST(SwingSpeedUp, ProjectionRemovesTheComponentAcrossThePlan) {
  const Eigen::Vector2d xr(0.1, 0.0), xt(0.3, 0.1), xi(0.25, 0.3);
  const Eigen::Vector2d p = fd::project_onto_icp_plan(xi, xr, xt);
  EXPECT_NEAR((p - xi).dot(xt - xr), 0.0, 1e-15);  // residual is orthogonal to d
  EXPECT_NEAR((p - xr).x() * (xt - xr).y() - (p - xr).y() * (xt - xr).x(), 0.0, 1e-15);
}

TEST(SwingSpeedUp, TimeAdvanceRecoversTheSimulatedLead) {
  const double w = fd::omega_from_height(0.95);
  const Eigen::Vector2d r(0.05, -0.1);
  const Eigen::Vector2d xr(0.12, -0.04);  // reference ICP now, t = 0.2 s into a 0.7 s swing
  const double t = 0.2, T = 0.7;
  const Eigen::Vector2d xt = fd::dcm_evolve(xr, r, w, T - t);
  auto f = [&](double, const Eigen::VectorXd& y) {
    Eigen::VectorXd d = w * (y - r);  // eq. 3.2
    return d;
  };
  for (double lead : {0.03, 0.08, 0.15}) {
    // The measured ICP is where the plan will be `lead` later, pushed a little sideways.
    const Eigen::Vector2d ahead = rk4(f, 0.0, lead, xr, 400);
    const Eigen::Vector2d d = (xt - xr).normalized();
    const Eigen::Vector2d xi = ahead + 0.02 * Eigen::Vector2d(-d.y(), d.x());
    const fd::SwingSpeedUp s = fd::swing_speed_up(xi, xr, xt, r, w, t, T, 0.4);
    EXPECT_NEAR(s.unclamped_time_advance, lead, 1e-9) << lead;
    const double bound = T - std::max(t, 0.4);
    EXPECT_NEAR(s.time_advance, std::min(lead, bound), 1e-9);
    EXPECT_EQ(s.clamped, lead > bound);
    EXPECT_NEAR(s.speed_up_factor, (T - t) / (T - t - s.time_advance), 1e-12);
  }
  // Behind the plan: no slow-down.
  const Eigen::Vector2d behind = rk4(f, 0.0, -0.05, xr, 200);
  const fd::SwingSpeedUp s = fd::swing_speed_up(behind, xr, xt, r, w, t, T, 0.4);
  EXPECT_NEAR(s.unclamped_time_advance, -0.05, 1e-9);
  EXPECT_DOUBLE_EQ(s.time_advance, 0.0);
  EXPECT_TRUE(s.clamped);
}
