#include "cvode_ode.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace fmpc::dynamics::detail {
namespace {

struct UserData {
  const OdeRhs* rhs = nullptr;
  long calls = 0;
  Eigen::VectorXd y;
  Eigen::VectorXd ydot;
};

int rhs_adapter(realtype t, N_Vector y, N_Vector ydot, void* data) {
  auto* ud = static_cast<UserData*>(data);
  const long n = N_VGetLength_Serial(y);
  ud->y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer_Serial(y), n);
  ud->ydot.setZero(n);
  (*ud->rhs)(t, ud->y, ud->ydot);
  ++ud->calls;
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer_Serial(ydot), n) = ud->ydot;
  return ud->ydot.allFinite() ? 0 : 1;  // a recoverable error makes CVODE retry smaller steps
}

void check(int flag, const char* what) {
  if (flag < 0)
    throw std::runtime_error(std::string("CVODE ") + what + " failed with flag " +
                             std::to_string(flag));
}

// RAII owners for the SUNDIALS objects.
struct Context {
  SUNContext ctx = nullptr;
  Context() { check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create"); }
  ~Context() { SUNContext_Free(&ctx); }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
};

}  // namespace

OdeSolution integrate_ode(const OdeRhs& rhs, double t_start, const Eigen::VectorXd& y0,
                          const std::vector<double>& times, std::vector<double> breakpoints,
                          const OdeOptions& options) {
  OdeSolution out;
  const long n = y0.size();
  out.states.resize(n, static_cast<Eigen::Index>(times.size()));
  if (times.empty()) return out;
  const double dir = times.back() >= t_start ? 1.0 : -1.0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double prev = i == 0 ? t_start : times[i - 1];
    if (dir * (times[i] - prev) < 0.0) {
      throw std::invalid_argument("times: expected a monotone sequence away from t_start, got " +
                                  std::to_string(times[i]) + " after " + std::to_string(prev));
    }
  }
  // Keep the breakpoints strictly inside the span, in integration order.
  const double t_last = times.back();
  breakpoints.erase(
      std::remove_if(
          breakpoints.begin(), breakpoints.end(),
          [&](double b) { return !(dir * (b - t_start) > 0.0 && dir * (t_last - b) > 0.0); }),
      breakpoints.end());
  std::sort(breakpoints.begin(), breakpoints.end(),
            [dir](double a, double b) { return dir * a < dir * b; });
  // CVode refuses an output time within round-off of its current time ("tout too close to
  // t0"): a breakpoint that close to a sample time is moved onto it, and one that close to the
  // previous stop is crossed without a step (found with the height-plan knots of 0.95 s plans).
  auto close = [](double a, double b) {
    return std::abs(a - b) <= 1e-12 * (1.0 + std::max(std::abs(a), std::abs(b)));
  };
  for (double& b : breakpoints)
    for (double t : times)
      if (close(b, t)) b = t;

  Context context;
  UserData ud;
  ud.rhs = &rhs;
  N_Vector y = N_VNew_Serial(n, context.ctx);
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer_Serial(y), n) = y0;
  SUNMatrix a = SUNDenseMatrix(n, n, context.ctx);
  SUNLinearSolver ls = SUNLinSol_Dense(y, a, context.ctx);
  void* mem = CVodeCreate(CV_BDF, context.ctx);
  auto cleanup = [&]() {
    CVodeFree(&mem);
    SUNLinSolFree(ls);
    SUNMatDestroy(a);
    N_VDestroy(y);
  };
  try {
    check(CVodeInit(mem, rhs_adapter, t_start, y), "CVodeInit");
    check(CVodeSetUserData(mem, &ud), "CVodeSetUserData");
    check(CVodeSStolerances(mem, options.rel_tol, options.abs_tol), "CVodeSStolerances");
    check(CVodeSetLinearSolver(mem, ls, a), "CVodeSetLinearSolver");
    check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
    std::size_t next_break = 0;
    double t_now = t_start;
    auto set_stop = [&]() {
      if (next_break < breakpoints.size()) {
        check(CVodeSetStopTime(mem, breakpoints[next_break]), "CVodeSetStopTime");
      } else {
        check(CVodeSetStopTime(mem, t_last), "CVodeSetStopTime");
      }
    };
    set_stop();
    for (std::size_t i = 0; i < times.size(); ++i) {
      const double target = times[i];
      // Cross every breakpoint before the target: stop there and restart the method.
      while (next_break < breakpoints.size() && dir * (target - breakpoints[next_break]) > 0.0) {
        const double b = breakpoints[next_break];
        if (!close(b, t_now)) {
          realtype t_ret = t_now;
          check(CVode(mem, b, y, &t_ret, CV_NORMAL), "CVode");
          t_now = b;
        }
        ++next_break;
        check(CVodeReInit(mem, t_now, y), "CVodeReInit");
        set_stop();
      }
      if (target != t_now) {
        if (!close(target, t_now)) {
          realtype t_ret = t_now;
          check(CVode(mem, target, y, &t_ret, CV_NORMAL), "CVode");
        }
        t_now = target;
        if (next_break < breakpoints.size() && breakpoints[next_break] == target) {
          ++next_break;
          check(CVodeReInit(mem, t_now, y), "CVodeReInit");
          set_stop();
        }
      }
      out.states.col(static_cast<Eigen::Index>(i)) =
          Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer_Serial(y), n);
    }
  } catch (...) {
    cleanup();
    throw;
  }
  cleanup();
  out.rhs_calls = ud.calls;
  return out;
}

}  // namespace fmpc::dynamics::detail
