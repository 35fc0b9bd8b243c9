#pragma once
// Test helper: fixed-step classical Runge-Kutta, the independent integrator the closed forms and
// CVODE results are compared against.

#include <functional>

#include <Eigen/Core>

namespace fmpc::dynamics::testing {

using Rhs = std::function<Eigen::VectorXd(double, const Eigen::VectorXd&)>;

/// Integrate y' = f(t, y) from t0 to t1 (t1 may be below t0) in n equal RK4 steps.
inline Eigen::VectorXd rk4(const Rhs& f, double t0, double t1, Eigen::VectorXd y, int n) {
  const double h = (t1 - t0) / n;
  double t = t0;
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd k1 = f(t, y);
    const Eigen::VectorXd k2 = f(t + 0.5 * h, y + 0.5 * h * k1);
    const Eigen::VectorXd k3 = f(t + 0.5 * h, y + 0.5 * h * k2);
    const Eigen::VectorXd k4 = f(t + h, y + h * k3);
    y += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    t = t0 + (i + 1) * h;
  }
  return y;
}

}  // namespace fmpc::dynamics::testing
