// The CVODE wrapper of dynamics (dynamics/src/cvode_ode.cpp): breakpoints within round-off of a
// sample time or of each other (height-plan knots of 0.95 s plans) must not stop the
// integration ("tout too close to t0"); the result is the closed form exp(-t) either way.
#include <gtest/gtest.h>

#include <cmath>

#include "../../dynamics/src/cvode_ode.hpp"

namespace fmpc::dynamics::detail {
namespace {

TEST(CvodeOde, BreakpointsWithinRoundOffOfSamplesAreCrossed) {
  const OdeRhs rhs = [](double, const Eigen::VectorXd& y, Eigen::VectorXd& ydot) { ydot = -y; };
  const std::vector<double> times = {0.1, 0.2, 0.30000000000000004, 0.95};
  // Knots a few ulps off the samples, two knots that coincide, one next to the start.
  const std::vector<double> breaks = {0.1 + 1e-17, 0.2 - 2e-17, 0.3,   0.3 + 1e-16,
                                      0.5,         0.5,         1e-18, 0.95 - 1e-16};
  for (const bool backward : {false, true}) {
    std::vector<double> t = times, b = breaks;
    const double t0 = backward ? 1.0 : 0.0;
    if (backward) {
      for (double& v : t) v = 1.0 - v;
      for (double& v : b) v = 1.0 - v;
    }
    const OdeSolution sol = integrate_ode(rhs, t0, Eigen::VectorXd::Ones(1), t, b, OdeOptions{});
    for (std::size_t i = 0; i < t.size(); ++i)
      EXPECT_NEAR(sol.states(0, static_cast<Eigen::Index>(i)), std::exp(-(t[i] - t0)),
                  1e-7 * std::exp(-(t[i] - t0)))
          << "backward " << backward << " sample " << i;
  }
}

}  // namespace
}  // namespace fmpc::dynamics::detail
