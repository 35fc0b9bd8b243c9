#pragma once
/// @file swing_descent.hpp
/// Optimization-based swing speed-up (dissertation 3.5, eqs. 3.47-3.51): gradient descent on a
/// cost J_total(T) = J(T) + R_t (T − T_desired)² in the swing time T, with the forward
/// difference of ERRATA 3.49, (J(T + δT) − J(T)) / δT, and backtracking that halves the update
/// (ERRATA 3.51) until the cost decreases. Runs a bounded number of iterations per control tick
/// and resumes from its current T on the next tick.

#include <functional>
#include <string>

namespace fmpc::wbc {

/// Settings of the swing-time descent.
struct SwingDescentSettings {
  double gain = 0.05;           ///< α of 3.50 [s² per unit cost]
  double fd_step = 1e-4;        ///< δT of 3.49 [s]
  double gradient_tol = 1e-6;   ///< stop when |∇J| is below this
  double min_time = 0.3;        ///< minimum swing time [s]
  double max_time = 2.0;        ///< maximum swing time [s]
  int max_halvings = 30;        ///< backtracking halvings per iteration (3.51)
  int iterations_per_tick = 3;  ///< gradient evaluations per tick
  /// Throws std::invalid_argument ("expected ..., got ...") naming the bad field.
  void validate() const;
};

/// Outcome of one tick of the descent.
enum class DescentStatus { converged, budget_exhausted, stalled };

/// "converged", "budget_exhausted" or "stalled".
std::string to_string(DescentStatus status);

/// Resumable gradient descent on the swing time.
class SwingTimeDescent {
 public:
  explicit SwingTimeDescent(const SwingDescentSettings& settings);
  /// Restart from T0 (clamped to [min_time, max_time]).
  void start(double T0);
  /// Up to iterations_per_tick iterations on `cost` from the current T; cost(T) must be finite.
  DescentStatus iterate(const std::function<double(double)>& cost);
  /// Current swing time.
  double time() const { return T_; }
  /// Cost evaluations made by the last iterate().
  int evaluations() const { return evaluations_; }

 private:
  SwingDescentSettings settings_;
  double T_ = 0.0;
  int evaluations_ = 0;
};

}  // namespace fmpc::wbc
