#pragma once
// Private helper: integrate y' = f(t, y) with SUNDIALS CVODE (6.x API, one SUNContext per call),
// forward or backward in t, restarting at breakpoints where the right-hand side is not smooth.

#include <functional>
#include <vector>

#include <Eigen/Core>

namespace fmpc::dynamics::detail {

using OdeRhs = std::function<void(double t, const Eigen::VectorXd& y, Eigen::VectorXd& ydot)>;

struct OdeOptions {
  double rel_tol = 1e-10;
  double abs_tol = 1e-12;
  long max_steps = 200000;
};

struct OdeSolution {
  Eigen::MatrixXd states;  ///< one column per output time
  long rhs_calls = 0;      ///< counted here (CVodeReInit resets CVODE's own counters)
};

/// Integrate from (t_start, y0) through `times` (monotone, all on one side of t_start; the
/// direction is taken from them). At each breakpoint strictly between, the integrator stops
/// exactly there and restarts.
OdeSolution integrate_ode(const OdeRhs& rhs, double t_start, const Eigen::VectorXd& y0,
                          const std::vector<double>& times, std::vector<double> breakpoints,
                          const OdeOptions& options = {});

}  // namespace fmpc::dynamics::detail
