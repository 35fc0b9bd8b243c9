#include "fmpc/wbc/swing_descent.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fmpc::wbc {

namespace {
void check(bool ok, const char* field, const char* expected, double got) {
  if (!ok) {
    throw std::invalid_argument(std::string("SwingDescentSettings: expected ") + field + " " +
                                expected + ", got " + std::to_string(got));
  }
}
}  // namespace

void SwingDescentSettings::validate() const {
  check(std::isfinite(gain) && gain > 0.0, "gain", "> 0", gain);
  check(std::isfinite(fd_step) && fd_step > 0.0, "fd_step", "> 0", fd_step);
  check(std::isfinite(gradient_tol) && gradient_tol > 0.0, "gradient_tol", "> 0", gradient_tol);
  check(std::isfinite(min_time) && min_time > 0.0, "min_time", "> 0", min_time);
  check(std::isfinite(max_time) && max_time > min_time + fd_step, "max_time",
        "> min_time + fd_step", max_time);
  check(max_halvings >= 0, "max_halvings", ">= 0", max_halvings);
  check(iterations_per_tick >= 1, "iterations_per_tick", ">= 1", iterations_per_tick);
}

std::string to_string(DescentStatus status) {
  switch (status) {
    case DescentStatus::converged:
      return "converged";
    case DescentStatus::budget_exhausted:
      return "budget_exhausted";
    case DescentStatus::stalled:
      return "stalled";
  }
  return "unknown";
}

SwingTimeDescent::SwingTimeDescent(const SwingDescentSettings& settings) : settings_(settings) {
  settings_.validate();
  T_ = settings_.min_time;
}

void SwingTimeDescent::start(double T0) {
  if (!std::isfinite(T0))
    throw std::invalid_argument("SwingTimeDescent::start: expected finite T0");
  T_ = std::clamp(T0, settings_.min_time, settings_.max_time);
}

DescentStatus SwingTimeDescent::iterate(const std::function<double(double)>& cost) {
  const SwingDescentSettings& s = settings_;
  evaluations_ = 0;
  auto J = [&](double T) {
    ++evaluations_;
    const double v = cost(T);
    if (!std::isfinite(v)) {
      throw std::invalid_argument("SwingTimeDescent::iterate: expected a finite cost, got " +
                                  std::to_string(v) + " at T = " + std::to_string(T));
    }
    return v;
  };
  double J_T = J(T_);
  for (int it = 0; it < s.iterations_per_tick; ++it) {
    // Forward difference (ERRATA 3.49); backward at the upper bound.
    const double h = T_ + s.fd_step <= s.max_time ? s.fd_step : -s.fd_step;
    const double grad = (J(T_ + h) - J_T) / h;
    if (std::abs(grad) < s.gradient_tol) return DescentStatus::converged;
    // 3.50 with the bound; halve the update until the cost decreases (ERRATA 3.51).
    double update = -s.gain * grad;
    bool decreased = false;
    for (int k = 0; k <= s.max_halvings; ++k, update *= 0.5) {
      const double T_new = std::clamp(T_ + update, s.min_time, s.max_time);
      if (T_new == T_) break;  // pinned at a bound
      const double J_new = J(T_new);
      if (J_new < J_T) {
        T_ = T_new;
        J_T = J_new;
        decreased = true;
        break;
      }
    }
    if (!decreased) return DescentStatus::stalled;
  }
  return DescentStatus::budget_exhausted;
}

}  // namespace fmpc::wbc
