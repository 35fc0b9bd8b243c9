// The time-varying DCM MPC as one MIQCP (dissertation 2.16-2.38, Appendix A/B, ERRATA.md).
#include "fmpc/mpc/mpc_problem.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "fmpc/miqp/refuse.hpp"
#include "fmpc/reachability/constraints.hpp"
#include "square_root_cost.hpp"

namespace fmpc::mpc {
namespace {

using miqp::refuse;

void check_weight(const char* name, double w) {
  if (!std::isfinite(w) || w < 0.0) refuse(name, "a finite non-negative weight", w);
}

constexpr int kLeftInitial = -1;
constexpr int kRightInitial = -2;

// Foot id (see vrp_reference_weights) of `side` before step `index` is taken.
int foot_id_before(const dynamics::FootstepPlan& plan, dynamics::Side side, std::size_t index) {
  for (std::size_t k = index; k-- > 0;) {
    if (plan.steps[k].side == side) return static_cast<int>(k);
  }
  return side == dynamics::Side::left ? kLeftInitial : kRightInitial;
}

// Stance foot id during the swing of step i.
int stance_id(const dynamics::FootstepPlan& plan, std::size_t i) {
  return foot_id_before(plan, dynamics::opposite(plan.steps[i].side), i);
}

// Quintic minimum-jerk blend with zero end velocity and acceleration.
double min_jerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

// Foot weights of the VRP reference at one time (at most two feet blended into two): a fixed
// capacity, so that building a window's reference allocates nothing per sample.
struct FootWeights {
  std::array<std::pair<int, double>, 4> w{};
  int n = 0;
  void add(int id, double v) { w[static_cast<std::size_t>(n++)] = {id, v}; }
  const std::pair<int, double>* begin() const { return w.data(); }
  const std::pair<int, double>* end() const { return w.data() + n; }
};

FootWeights midpoint(int a, int b) {
  FootWeights f;
  f.add(a, 0.5);
  f.add(b, 0.5);
  return f;
}

FootWeights single(int a) {
  FootWeights f;
  f.add(a, 1.0);
  return f;
}

FootWeights blend(const FootWeights& from, const FootWeights& to, double beta) {
  FootWeights f;
  for (const auto& [id, v] : from) f.add(id, (1.0 - beta) * v);
  for (const auto& [id, v] : to) f.add(id, beta * v);
  return f;
}

// vrp_reference_weights without allocation (same weights, same order).
FootWeights reference_weights(const dynamics::FootstepPlan& plan, double t) {
  const std::size_t n = plan.steps.size();
  const FootWeights start = midpoint(kLeftInitial, kRightInitial);
  if (t <= 0.0) return start;
  double tb = 0.0;
  FootWeights previous = start;
  for (std::size_t i = 0; i < n; ++i) {
    const FootWeights stance = single(stance_id(plan, i));
    const double ts = tb + plan.steps[i].transfer_time;  // swing start
    const double te = ts + plan.steps[i].swing_time;     // touchdown
    if (t < ts) return blend(previous, stance, min_jerk((t - tb) / (ts - tb)));
    if (t < te) return stance;
    previous = stance;
    tb = te;
  }
  const FootWeights end = midpoint(foot_id_before(plan, dynamics::Side::left, n),
                                   foot_id_before(plan, dynamics::Side::right, n));
  const double tf = tb + plan.final_transfer_time;
  if (t < tf) return blend(previous, end, min_jerk((t - tb) / (tf - tb)));
  return end;
}

struct FootInfo {
  Eigen::Vector2d ankle;
  double yaw = 0.0;
  dynamics::Side side = dynamics::Side::left;
};

FootInfo foot_info(const dynamics::FootstepPlan& plan, int id) {
  if (id == kLeftInitial) {
    return {plan.initial_left.position.head<2>(), plan.initial_left.yaw, dynamics::Side::left};
  }
  if (id == kRightInitial) {
    return {plan.initial_right.position.head<2>(), plan.initial_right.yaw, dynamics::Side::right};
  }
  const dynamics::Step& s = plan.steps.at(static_cast<std::size_t>(id));
  return {s.position.head<2>(), s.yaw, s.side};
}

Eigen::Matrix2d rotation(double yaw) {
  Eigen::Matrix2d r;
  r << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
  return r;
}

// Adds ½ w ‖F z − g‖² to (P, q, r) (dense, full vector).
void add_least_squares(Eigen::MatrixXd& P, Eigen::VectorXd& q, double& r, double w,
                       const Eigen::MatrixXd& F, const Eigen::VectorXd& g) {
  if (w == 0.0) return;
  P.noalias() += w * F.transpose() * F;
  q.noalias() -= w * F.transpose() * g;
  r += 0.5 * w * g.squaredNorm();
}

// PlanVrpTable of a plan: the phase boundaries summed exactly as reference_weights() sums them
// and every foot's ankle and CoP point, so that the table's weights and points are the same
// numbers. Resizes the vectors in place (no allocation once they have the plan's size).
void fill_vrp_table(const dynamics::FootstepPlan& plan, const dynamics::RobotDescription& robot,
                    double offset, PlanVrpTable& table) {
  const std::size_t n = plan.steps.size();
  table.transfer_begin.resize(n);
  table.swing_begin.resize(n);
  table.touchdown.resize(n);
  table.stance.resize(n);
  double tb = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ts = tb + plan.steps[i].transfer_time;
    const double te = ts + plan.steps[i].swing_time;
    table.transfer_begin[i] = tb;
    table.swing_begin[i] = ts;
    table.touchdown[i] = te;
    table.stance[i] = stance_id(plan, i);
    tb = te;
  }
  table.final_begin = tb;
  table.final_end = tb + plan.final_transfer_time;
  table.final_left = foot_id_before(plan, dynamics::Side::left, n);
  table.final_right = foot_id_before(plan, dynamics::Side::right, n);
  table.ankle.resize(n + 2);
  table.cop.resize(n + 2);
  for (int id = kRightInitial; id < static_cast<int>(n); ++id) {
    const FootInfo f = foot_info(plan, id);
    const std::size_t k = static_cast<std::size_t>(id + 2);
    table.ankle[k] = f.ankle;
    table.cop[k] = cop_point(f.ankle, f.yaw, f.side, robot, offset);
  }
}

// reference_weights() read from the plan's table: the same comparisons on the same numbers.
FootWeights reference_weights(const PlanVrpTable& table, double t) {
  const std::size_t n = table.touchdown.size();
  const FootWeights start = midpoint(kLeftInitial, kRightInitial);
  if (t <= 0.0) return start;
  for (std::size_t i = 0; i < n; ++i) {
    const FootWeights stance = single(table.stance[i]);
    const double tb = table.transfer_begin[i];
    const double ts = table.swing_begin[i];
    if (t < ts) {
      const FootWeights previous = i == 0 ? start : single(table.stance[i - 1]);
      return blend(previous, stance, min_jerk((t - tb) / (ts - tb)));
    }
    if (t < table.touchdown[i]) return stance;
  }
  const FootWeights previous = n == 0 ? start : single(table.stance[n - 1]);
  const FootWeights end = midpoint(table.final_left, table.final_right);
  const double tb = table.final_begin;
  const double tf = table.final_end;
  if (t < tf) return blend(previous, end, min_jerk((t - tb) / (tf - tb)));
  return end;
}

// The plan's nominal VRP (CoP) point at t (2.16), from its table.
Eigen::Vector2d nominal_vrp(const PlanVrpTable& table, double t) {
  Eigen::Vector2d y = Eigen::Vector2d::Zero();
  for (const auto& [id, w] : reference_weights(table, t)) {
    y += w * table.cop[static_cast<std::size_t>(id + 2)];
  }
  return y;
}

// The VRP reference at t split into what the window steps first..last move and the rest
// (2.16): y = constant + Σ_i steps[i] p_i per axis, p_i the ankle of window step i (its CoP
// offset, rotated by the nominal yaw, is part of the constant).
struct SplitVrp {
  Eigen::Vector2d constant = Eigen::Vector2d::Zero();
  Eigen::VectorXd steps;
};

SplitVrp split_vrp(const PlanVrpTable& table, double t, std::size_t first, std::size_t last) {
  SplitVrp y;
  y.steps = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(last - first + 1));
  for (const auto& [id, w] : reference_weights(table, t)) {
    const std::size_t k = static_cast<std::size_t>(id + 2);
    const Eigen::Vector2d& cop = table.cop[k];
    if (id >= static_cast<int>(first) && id <= static_cast<int>(last)) {
      y.steps[id - static_cast<int>(first)] += w;
      y.constant += w * (cop - table.ankle[k]);
    } else {
      y.constant += w * cop;
    }
  }
  return y;
}

}  // namespace

void MpcWeights::validate() const {
  check_weight("q_xi", q_xi);
  check_weight("q_f", q_f);
  check_weight("q_v", q_v);
  check_weight("q_fp", q_fp);
  check_weight("r_xi", r_xi);
  check_weight("r_f", r_f);
  check_weight("r_theta", r_theta);
  if (steps < 1) refuse("steps", "at least 1", steps);
}

MpcWeights table_2_1(int plan_row) {
  // Dissertation Table 2.1: Q_ξ, Q_f, Q_v, Q_f,p, R_ξ as in row 1; R_f and m per row.
  MpcWeights w;
  w.q_xi = 1e-2;
  w.q_f = 1e6;
  w.q_v = 100.0;
  w.q_fp = 5e-4;
  w.r_xi = 5e-2;
  w.r_theta = 2.5;
  switch (plan_row) {
    case 1:
      w.r_f = 10.0;
      w.steps = 2;
      break;
    case 2:
      w.r_f = 5.0;
      w.steps = 4;
      break;
    case 3:
      w.r_f = 2.0;
      w.steps = 8;
      break;
    default:
      refuse("plan_row", "1, 2 or 3", plan_row);
  }
  return w;
}

MpcWeights table_2_2() {
  MpcWeights w;
  w.q_xi = 1e-4;
  w.q_f = 1e6;
  w.q_v = 100.0;
  w.q_fp = 5e-4;
  w.r_xi = 1e-3;
  w.r_f = 2.5;
  w.r_theta = 2.5;
  w.steps = 1;
  return w;
}

void MpcOptions::validate() const {
  if (!std::isfinite(dt) || dt <= 0.0) refuse("dt", "a positive sample period", dt);
  if (!std::isfinite(cop_inward_offset) || cop_inward_offset < 0.0) {
    refuse("cop_inward_offset", "a finite non-negative offset", cop_inward_offset);
  }
  if (!std::isfinite(yaw_half_range) || yaw_half_range <= 0.0) {
    refuse("yaw_half_range", "a positive half range", yaw_half_range);
  }
  if (yaw_segments < 1) refuse("yaw_segments", "at least 1", yaw_segments);
  if (!std::isfinite(sliding_window_s) || sliding_window_s <= 0.0) {
    refuse("sliding_window_s", "a positive window duration", sliding_window_s);
  }
}

std::vector<std::pair<int, double>> vrp_reference_weights(const dynamics::FootstepPlan& plan,
                                                          double t) {
  const FootWeights f = reference_weights(plan, t);
  return {f.begin(), f.end()};
}

Eigen::Vector2d cop_point(const Eigen::Vector2d& ankle, double yaw, dynamics::Side side,
                          const dynamics::RobotDescription& robot, double inward_offset) {
  // Inward = toward the other foot: −y of a left foot's frame, +y of a right foot's.
  const double inward = side == dynamics::Side::left ? -inward_offset : inward_offset;
  const Eigen::Vector2d local(robot.sole_center_x(), robot.sole_center_y() + inward);
  return ankle + rotation(yaw) * local;
}

reachability::ReachLimits reach_limits(const dynamics::RobotDescription& robot,
                                       dynamics::Side swing) {
  const reachability::ReachLimits left{robot.reach_x_min, robot.reach_x_max, robot.reach_y_min,
                                       robot.reach_y_max};
  // The robot's lateral limits are distances toward the swing side: +y for a left step.
  return swing == dynamics::Side::left ? left : left.mirrored();
}

void check_nominal_reach(const dynamics::FootstepPlan& plan,
                         const dynamics::RobotDescription& robot, double tolerance) {
  if (!std::isfinite(tolerance) || tolerance < 0.0) {
    refuse("tolerance", "a finite non-negative distance", tolerance);
  }
  for (std::size_t j = 0; j < plan.steps.size(); ++j) {
    const dynamics::Step& st = plan.steps[j];
    const int stance = stance_id(plan, j);
    const FootInfo f = foot_info(plan, stance);
    const reachability::TwoCircleReach reach =
        reachability::two_circle_reach(reach_limits(robot, st.side));
    // The step in the stance foot's frame (2.38).
    const Eigen::Vector2d local = rotation(f.yaw).transpose() * (st.position.head<2>() - f.ankle);
    const double outside = reach.disc_violation(local);
    if (outside > tolerance) {
      std::ostringstream os;
      os << "plan.steps[" << j << "]: the nominal step at (" << st.position.x() << ", "
         << st.position.y() << ") is " << outside << " m outside the reach of its stance foot ("
         << (stance >= 0 ? "steps[" + std::to_string(stance) + "]"
                         : std::string(stance == kLeftInitial ? "initial left" : "initial right"))
         << " at (" << f.ankle.x() << ", " << f.ankle.y()
         << ")); the reach constraint (2.38) cannot hold it";
      throw std::invalid_argument(os.str());
    }
  }
}

dynamics::OmegaSamples MpcProblem::omega_samples() const {
  dynamics::OmegaSamples s;
  s.t0 = omega_storage.t0;
  s.dt = omega_storage.dt;
  s.omega = omega();
  s.omega_dot = omega_dot();
  s.dcm_rate_gain = dcm_rate_gain();
  return s;
}

Eigen::VectorXd MpcProblem::nominal_point() const {
  Eigen::VectorXd x;
  nominal_point(x);
  return x;
}

void MpcProblem::nominal_point(Eigen::VectorXd& x) const {
  x.setZero(problem.num_vars());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const StepVars& v = steps[i];
    x[v.px] = nominal_steps[i].x();
    x[v.py] = nominal_steps[i].y();
    x[v.theta] = nominal_yaws[i];
    if (v.c < 0) continue;
    const reachability::PiecewiseSinCos& pwl = sin_cos[i];
    x[v.c] = pwl.cos(nominal_yaws[i]);
    x[v.s] = pwl.sin(nominal_yaws[i]);
    const int seg = pwl.segment_of(nominal_yaws[i]);
    x[v.first_binary + seg] = 1.0;
    if (v.num_binaries == 2 * pwl.segments()) x[v.first_binary + pwl.segments() + seg] = 1.0;
  }
  fill_residuals(x);
}

void MpcProblem::fill_residuals(Eigen::Ref<Eigen::VectorXd> x) const {
  if (!residual_form) return;
  if (x.size() != problem.num_vars()) {
    refuse("x", std::to_string(problem.num_vars()) + " entries", static_cast<double>(x.size()));
  }
  // w = residual_map x + residual_offset, each product accumulated over the columns from
  // zero, as the matrix-vector product sums it, without a temporary. residual_map is zero on
  // the w columns (the last ones), so the sum stops before them.
  for (int i = 0; i < residuals; ++i) {
    double acc = 0.0;
    for (int j = 0; j < first_residual; ++j) acc += residual_map(i, j) * x[j];
    x[first_residual + i] = acc + residual_offset[i];
  }
}

namespace {

// The cost 2.35 in residual form (MpcOptions::residual_cost): the accelerations minimized out
// by the square-root sweep, then per axis the value at s_0 stacked with the step rows (R_f,
// Q_f,p) and triangularized once more; the yaw rows (R_θ) are residuals already. Fills
// mp.feedback_storage, mp.residual_map, mp.residual_offset and mp.problem.r (½Σρ²).
// Workspaces of residual_cost (MpcBuildCache keeps them across ticks; a build without a cache
// uses fresh ones).
struct ResidualWorkspace {
  Eigen::MatrixXd* stage;
  Eigen::MatrixXd* value0;
  Eigen::MatrixXd* block;
};

void residual_cost(MpcProblem& mp, double sum_scale, int n, const ResidualWorkspace& ws) {
  const int N = mp.samples;
  const int m = static_cast<int>(mp.steps.size());
  const MpcWeights& w = mp.weights;
  detail::SweepData data;
  data.samples = N;
  data.steps = m;
  data.dt = mp.dt;
  data.omega = &mp.omega_storage;
  data.vrp_steps = &mp.vrp_steps_storage;
  data.vrp_const = &mp.vrp_const_storage;
  data.dcm_final = mp.dcm_final;
  if (mp.dcm_final_steps.size() > 0) data.dcm_final_steps = &mp.dcm_final_steps;
  data.sqrt_q_f = std::sqrt(w.q_f);
  data.sqrt_q_v = std::sqrt(sum_scale * w.q_v);
  data.sqrt_q_xi = std::sqrt(sum_scale * w.q_xi);
  data.sqrt_r_xi = std::sqrt(sum_scale * w.r_xi);
  // The sweep writes into the kept feedback rows and value factor (swapped in and back out, so
  // that their storage is reused).
  detail::SweepResult sweep;
  sweep.feedback.swap(mp.feedback_storage);
  sweep.value0.swap(*ws.value0);
  const bool ok = detail::square_root_sweep(data, sweep, *ws.stage);
  mp.feedback_storage.swap(sweep.feedback);
  ws.value0->swap(sweep.value0);
  if (!ok) refuse("weights", "a positive definite acceleration block", 0);
  const Eigen::MatrixXd& value0 = *ws.value0;
  mp.residual_map.setZero(mp.residuals, n);
  mp.residual_offset.setZero(mp.residuals);
  const int nv = m + 4;
  Eigen::MatrixXd& t = *ws.block;
  t.resize(nv + 2 * m, m + 1);
  double rho2 = 0.0;
  for (int axis = 0; axis < 2; ++axis) {
    t.setZero();
    t.topLeftCorner(nv, m) = value0.middleCols(2, m);
    // value0.leftCols(2) s_0 + value0.col(2 + m + axis), row by row (the same two products
    // and sums as the matrix-vector product, without its temporary).
    const double s0 = mp.initial_state(0, axis), s1 = mp.initial_state(1, axis);
    for (int r = 0; r < nv; ++r) {
      t(r, m) = (value0(r, 0) * s0 + value0(r, 1) * s1) + value0(r, 2 + m + axis);
    }
    for (int i = 0; i < m; ++i) {
      const std::size_t si = static_cast<std::size_t>(i);
      t(nv + i, i) = std::sqrt(w.r_f);
      t(nv + i, m) = -std::sqrt(w.r_f) * mp.nominal_steps[si][axis];
      t(nv + m + i, i) = std::sqrt(w.q_fp);
      t(nv + m + i, m) = -std::sqrt(w.q_fp) * mp.previous_steps[si][axis];
    }
    detail::triangularize(t);
    for (int i = 0; i < m; ++i) {
      for (int j = i; j < m; ++j) {
        const StepVars& v = mp.steps[static_cast<std::size_t>(j)];
        mp.residual_map(axis * m + i, axis == 0 ? v.px : v.py) = t(i, j);
      }
      mp.residual_offset[axis * m + i] = t(i, m);
    }
    rho2 += t(m, m) * t(m, m);
  }
  for (int i = 0; i < m; ++i) {
    const std::size_t si = static_cast<std::size_t>(i);
    mp.residual_map(2 * m + i, mp.steps[si].theta) = std::sqrt(w.r_theta);
    mp.residual_offset[2 * m + i] = -std::sqrt(w.r_theta) * mp.nominal_yaws[si];
  }
  mp.problem.r = 0.5 * rho2;
}

}  // namespace

namespace {

bool same_pose(const dynamics::FootPose& a, const dynamics::FootPose& b) {
  return a.position == b.position && a.yaw == b.yaw;
}

// Exact equality of everything in a plan that the VRP reference (2.16) and the timeline read.
bool same_plan(const dynamics::FootstepPlan& a, const dynamics::FootstepPlan& b) {
  if (!same_pose(a.initial_left, b.initial_left) || !same_pose(a.initial_right, b.initial_right) ||
      a.final_transfer_time != b.final_transfer_time || a.steps.size() != b.steps.size())
    return false;
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    const dynamics::Step& x = a.steps[i];
    const dynamics::Step& y = b.steps[i];
    if (x.side != y.side || x.position != y.position || x.yaw != y.yaw ||
        x.swing_time != y.swing_time || x.transfer_time != y.transfer_time)
      return false;
  }
  return true;
}

// Exactly the options that shape the rows (the sin/cos families, the reach rows, the layout).
bool same_layout_options(const MpcOptions& a, const MpcOptions& b) {
  return a.dt == b.dt && a.cop_inward_offset == b.cop_inward_offset &&
         a.yaw_half_range == b.yaw_half_range && a.yaw_segments == b.yaw_segments &&
         a.binaries == b.binaries && a.reachability == b.reachability &&
         a.eliminate_accelerations == b.eliminate_accelerations &&
         a.residual_cost == b.residual_cost && a.integral_weights == b.integral_weights &&
         a.preview_window == b.preview_window && a.sliding_window_s == b.sliding_window_s;
}

bool same_regions(const std::vector<StepRegion>& a, const std::vector<StepRegion>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].step != b[i].step || a[i].margin != b[i].margin ||
        a[i].region.vertices() != b[i].region.vertices())
      return false;
  }
  return true;
}

Eigen::Vector4d reach_key(const dynamics::RobotDescription& r) {
  return {r.reach_x_min, r.reach_x_max, r.reach_y_min, r.reach_y_max};
}

// ω samples of the window written into the first intervals + 1 entries of `s`
// (dynamics::sample_omega or constant_omega_samples, the same arithmetic). Its vectors are
// resized only when shorter: longer ones (a larger earlier window) keep their storage and their
// entries past the window are left as they are.
void fill_omega_samples(const dynamics::OmegaTrajectory* omega, double omega0, double t0, double dt,
                        int intervals, dynamics::OmegaSamples& s) {
  if (intervals < 1) refuse("n_intervals", "at least 1", intervals);
  s.t0 = t0;
  s.dt = dt;
  const Eigen::Index n = intervals + 1;
  if (s.omega.size() < n) s.omega.resize(n);
  if (s.omega_dot.size() < n) s.omega_dot.resize(n);
  if (s.dcm_rate_gain.size() < n) s.dcm_rate_gain.resize(n);
  if (omega == nullptr) {
    if (!std::isfinite(omega0) || omega0 <= 0.0) refuse("omega", "a positive frequency", omega0);
    s.omega.head(n).setConstant(omega0);
    s.omega_dot.head(n).setZero();
    s.dcm_rate_gain.head(n).setConstant(omega0);
    return;
  }
  for (int k = 0; k <= intervals; ++k) {
    const double t = t0 + k * dt;
    omega->evaluate(t, s.omega[k], s.omega_dot[k]);
    s.dcm_rate_gain[k] = s.omega[k] - s.omega_dot[k] / s.omega[k];  // D = ω − ω'/ω
  }
}

// The DCM rate gain D(t) = ω − ω'/ω at t0 + k dt, as fill_omega_samples computes it.
double rate_gain_at(const dynamics::OmegaTrajectory* omega, double omega0, double t0, double dt,
                    int k) {
  if (omega == nullptr) return omega0;
  double w = 0.0, wd = 0.0;
  omega->evaluate(t0 + k * dt, w, wd);
  return w - wd / w;
}

// The residual rows' entries of A (w − residual_map x = residual_offset): for every nonzero of
// residual_map (row-major), its position in A's CSC value array.
void record_residual_slots(const MpcProblem& mp,
                           std::vector<MpcProblem::Layout::ResidualSlot>& slots) {
  slots.clear();
  const miqp::SparseMatrix& a = mp.problem.A;
  for (int i = 0; i < mp.residuals; ++i) {
    for (int j = 0; j < mp.first_residual; ++j) {
      if (mp.residual_map(i, j) == 0.0) continue;
      int index = -1;
      for (int k = a.outerIndexPtr()[j]; k < a.outerIndexPtr()[j + 1]; ++k) {
        if (a.innerIndexPtr()[k] == i) index = k;
      }
      if (index < 0) refuse("residual rows", "an entry of A for every nonzero", j);
      slots.push_back({i, j, index});
    }
  }
}

// True when residual_map has exactly the recorded nonzero pattern (then the problem's A keeps
// its sparsity and only the values move).
bool same_residual_pattern(const MpcProblem& mp,
                           const std::vector<MpcProblem::Layout::ResidualSlot>& slots) {
  std::size_t s = 0;
  for (int i = 0; i < mp.residuals; ++i) {
    for (int j = 0; j < mp.first_residual; ++j) {
      if (mp.residual_map(i, j) == 0.0) continue;
      if (s >= slots.size() || slots[s].row != i || slots[s].col != j) return false;
      ++s;
    }
  }
  return s == slots.size();
}

// True when the kept problem's rows were built for this window: the same first step, m,
// options, reach limits and regions, and window steps of the same side, nominal position and
// yaw with the same stance feet (the rows and the nominal point read nothing else of the plan
// but the poses of fixed stance feet, which refresh_fixed_stances writes).
bool same_layout(const MpcProblem::Layout& lay, const dynamics::FootstepPlan& plan,
                 std::size_t first, std::size_t m, const MpcOptions& options,
                 const MpcInput& input) {
  if (!lay.valid || lay.first != first || lay.m != m || lay.window.size() != m ||
      !same_layout_options(lay.options, options) || lay.reach != reach_key(input.robot) ||
      !same_regions(lay.regions, input.step_regions))
    return false;
  for (std::size_t i = 0; i < m; ++i) {
    const dynamics::Step& st = plan.steps[first + i];
    const MpcProblem::Layout::WindowStep& w = lay.window[i];
    if (st.side != w.side || st.position != w.position || st.yaw != w.yaw ||
        stance_id(plan, first + i) != w.stance)
      return false;
  }
  return true;
}

// The reach rows (2.38) of a window step whose stance is a fixed foot carry that foot's pose
// in their right-hand side only: where the foot moved (a landed step's adjusted pose), the six
// values are written again with the arithmetic add_two_circle_reach uses.
void refresh_fixed_stances(const dynamics::FootstepPlan& plan,
                           const dynamics::RobotDescription& robot, MpcProblem& mp) {
  for (MpcProblem::Layout::FixedStance& fs : mp.layout.fixed_stances) {
    const MpcProblem::Layout::WindowStep& w = mp.layout.window[fs.window_step];
    const FootInfo f = foot_info(plan, w.stance);
    if (f.ankle == fs.ankle && f.yaw == fs.yaw) continue;
    const reachability::TwoCircleReach reach =
        reachability::two_circle_reach(reach_limits(robot, w.side));
    const StepVars& v = mp.steps[fs.window_step];
    int row = fs.row;
    for (const Eigen::Vector2d& centre : reach.centres) {
      const Eigen::Vector3d rhs = reachability::two_circle_reach_rhs(
          reach, centre, reachability::PositionRef::constant(f.ankle),
          reachability::RotationRef::fixed(f.yaw),
          reachability::PositionRef::variables(v.px, v.py));
      mp.problem.b.segment<3>(row) = rhs;
      row += 3;
    }
    fs.ankle = f.ankle;
    fs.yaw = f.yaw;
  }
}

void build_into(const MpcInput& input, const MpcWeights& weights, const MpcOptions& options,
                MpcBuildCache* cache, MpcProblem& mp, bool in_place) {
  weights.validate();
  options.validate();
  input.robot.validate();
  const dynamics::FootstepPlan& plan = input.plan;
  // The plan part of the cache (its timeline and VRP table) when the plan and the CoP geometry
  // are exactly the cached ones, else computed here (and stored in the cache).
  const bool plan_cached =
      cache != nullptr && cache->valid && cache->offset == options.cop_inward_offset &&
      cache->sole_x == input.robot.sole_center_x() &&
      cache->sole_y == input.robot.sole_center_y() && same_plan(cache->plan, plan);
  std::vector<dynamics::Phase> local_phases;
  PlanVrpTable local_table;
  if (plan_cached) {
    plan.validate();  // what timeline() validates; the rest equals a plan already validated
    ++cache->plan_hits;
  } else if (cache != nullptr) {
    // Recomputed into the cache's own storage (a plan of the same step count, e.g. one whose
    // step landed, allocates nothing); invalid until complete.
    cache->valid = false;
    cache->final_valid = false;
    dynamics::timeline(plan, cache->phases);  // validates the plan
    fill_vrp_table(plan, input.robot, options.cop_inward_offset, cache->vrp);
    cache->offset = options.cop_inward_offset;
    cache->sole_x = input.robot.sole_center_x();
    cache->sole_y = input.robot.sole_center_y();
    cache->plan = plan;
    cache->valid = true;
    ++cache->plan_misses;
  } else {
    local_phases = dynamics::timeline(plan);  // validates the plan
    fill_vrp_table(plan, input.robot, options.cop_inward_offset, local_table);
  }
  const std::vector<dynamics::Phase>& phases = cache != nullptr ? cache->phases : local_phases;
  const PlanVrpTable& vrp_table = cache != nullptr ? cache->vrp : local_table;
  if (!input.dcm.allFinite() || !input.dcm_velocity.allFinite()) {
    refuse("dcm", "a finite initial DCM state", std::numeric_limits<double>::quiet_NaN());
  }
  const std::size_t n_steps = plan.steps.size();
  const double duration = plan.duration();
  if (!std::isfinite(input.time) || input.time < 0.0) refuse("time", "a time >= 0", input.time);

  // First adjustable step: the first one that has not touched down.
  std::size_t first = n_steps;
  for (const dynamics::Phase& ph : phases) {
    if (ph.kind == dynamics::PhaseKind::swing && ph.t_end > input.time) {
      first = ph.step_index;
      break;
    }
  }
  if (first >= n_steps) refuse("time", "a time before the last touchdown", input.time);
  // m shrinks near the end of the plan (ERRATA, 2.4.7).
  const std::size_t m =
      std::min<std::size_t>(static_cast<std::size_t>(weights.steps), n_steps - first);
  const std::size_t last = first + m - 1;
  // Window end (2.4.7): end of the double support after step m+1 (= start of the swing of
  // step last + 2); the end of the plan when that step does not exist. A sliding window ends a
  // fixed duration after t0 instead.
  double t_end = duration;
  const bool sliding = options.preview_window == PreviewWindow::sliding;
  if (sliding) {
    t_end = std::min(duration, input.time + options.sliding_window_s);
  } else if (last + 2 < n_steps) {
    for (const dynamics::Phase& ph : phases) {
      if (ph.kind == dynamics::PhaseKind::swing && ph.step_index == last + 2) t_end = ph.t_begin;
    }
  }

  // The kept problem's layout is reused when everything that shapes its rows is unchanged
  // (the plan may differ in what only the values read: a fixed stance foot's pose, the timing).
  const bool reuse = in_place && cache != nullptr && !sliding && options.eliminate_accelerations &&
                     options.residual_cost &&
                     same_layout(mp.layout, plan, first, m, options, input);
  if (in_place) mp.layout.valid = false;  // until this build completes
  if (!reuse) mp = MpcProblem{};
  if (reuse) refresh_fixed_stances(plan, input.robot, mp);
  mp.weights = weights;
  mp.weights.steps = static_cast<int>(m);
  mp.t0 = input.time;
  mp.dt = options.dt;
  const int N = std::max(1, static_cast<int>(std::ceil((t_end - input.time) / options.dt - 1e-9)));
  mp.samples = N;
  const double omega0 = std::sqrt(dynamics::kGravity / input.robot.com_height);
  auto omega_samples = [&](double t0, int intervals) {
    return input.omega ? dynamics::sample_omega(*input.omega, t0, options.dt, intervals)
                       : dynamics::constant_omega_samples(omega0, t0, options.dt, intervals);
  };
  fill_omega_samples(input.omega, omega0, input.time, options.dt, N, mp.omega_storage);
  mp.residual_form = options.eliminate_accelerations && options.residual_cost;

  // ξ_f: the nominal plan's DCM at the window end, reverse-integrated (same Heun operators) from
  // the final resting point; constant whatever the adjustment (2.4.7).
  const double t_window = input.time + N * options.dt;
  const Eigen::Vector2d rest = nominal_vrp(vrp_table, duration + 1.0);
  const bool cached = !sliding && cache != nullptr && cache->final_valid &&
                      cache->t_window == t_window && cache->dt == options.dt &&
                      cache->omega == input.omega && cache->omega0 == omega0;
  if (sliding) {
    // ξ_f through the VRP of the adjusted steps: the backward Heun steps below are linear in
    // the VRP, so the constant part and each window step's part are integrated alongside.
    const SplitVrp end = split_vrp(vrp_table, duration + 1.0, first, last);
    Eigen::Vector2d xi = end.constant;
    Eigen::VectorXd xi_steps = end.steps;
    if (t_window < duration - 1e-12) {
      const int tail = std::max(1, static_cast<int>(std::ceil((duration - t_window) / options.dt)));
      const dynamics::OmegaSamples om = omega_samples(t_window, tail);
      SplitVrp y_next = end;
      for (int k = tail; k >= 1; --k) {
        const SplitVrp y = split_vrp(vrp_table, t_window + (k - 1) * options.dt, first, last);
        const dynamics::HeunCoefficients h =
            dynamics::heun_reverse_step(om.dcm_rate_gain[k - 1], om.dcm_rate_gain[k], options.dt);
        xi = h.a * xi + h.b * y.constant + h.c * y_next.constant;
        xi_steps = h.a * xi_steps + h.b * y.steps + h.c * y_next.steps;
        y_next = y;
      }
    }
    mp.dcm_final = xi;
    mp.dcm_final_steps = xi_steps;
  } else if (cached) {
    mp.dcm_final = cache->dcm_final;
    ++cache->hits;
  } else if (t_window >= duration - 1e-12) {
    mp.dcm_final = rest;
  } else {
    const int tail = std::max(1, static_cast<int>(std::ceil((duration - t_window) / options.dt)));
    // Backward Heun steps (ERRATA 2.21) from the rest point; the plan ends at rest, y_tail = ξ_f.
    // The rate gains of the tail samples are evaluated as the loop reaches them (no storage).
    Eigen::Vector2d xi = rest;
    Eigen::Vector2d y_next = rest;
    double gain_next = rate_gain_at(input.omega, omega0, t_window, options.dt, tail);
    for (int k = tail; k >= 1; --k) {
      const Eigen::Vector2d y = nominal_vrp(vrp_table, t_window + (k - 1) * options.dt);
      const double gain = rate_gain_at(input.omega, omega0, t_window, options.dt, k - 1);
      const dynamics::HeunCoefficients h = dynamics::heun_reverse_step(gain, gain_next, options.dt);
      xi = h.a * xi + h.b * y + h.c * y_next;
      y_next = y;
      gain_next = gain;
    }
    mp.dcm_final = xi;
  }
  if (cache != nullptr && !cached && !sliding) {
    cache->final_valid = true;
    cache->t_window = t_window;
    cache->dt = options.dt;
    cache->omega = input.omega;
    cache->omega0 = omega0;
    cache->dcm_final = mp.dcm_final;
    ++cache->misses;
  }

  // Variable layout: u_x (N), u_y (N), then per step px, py, θ, [c, s, binaries].
  // With the accelerations eliminated (PERFORMANCE.md: they carry no constraints) the steps
  // start at 0; the cost is still assembled in the full space [u_x, u_y, steps] first.
  mp.eliminated = options.eliminate_accelerations;
  const int shift = mp.eliminated ? 2 * N : 0;  // full index = problem index + shift (steps)
  mp.ux = mp.eliminated ? -1 : 0;
  mp.uy = mp.eliminated ? -1 : N;
  int n = 2 * N - shift;
  for (std::size_t i = 0; i < m && !reuse; ++i) {
    const dynamics::Step& st = plan.steps[first + i];
    StepVars v;
    v.plan_index = first + i;
    v.px = n++;
    v.py = n++;
    v.theta = n++;
    mp.nominal_steps.push_back(st.position.head<2>());
    mp.nominal_yaws.push_back(st.yaw);
    mp.sin_cos.push_back(reachability::PiecewiseSinCos::around(st.yaw, options.yaw_half_range,
                                                               options.yaw_segments));
    if (i + 1 < m) {  // only a step that is the stance of a later window step needs c, s
      v.c = n++;
      v.s = n++;
      v.first_binary = n;
      v.num_binaries = reachability::num_sin_cos_binaries(options.yaw_segments, options.binaries);
      n += v.num_binaries;
    }
    mp.steps.push_back(v);
  }
  if (reuse) {
    n = mp.problem.num_vars();    // the kept layout (steps, sin/cos, residual variables)
  } else if (mp.residual_form) {  // w: m residuals per axis, then one per yaw
    mp.first_residual = n;
    mp.residuals = 3 * static_cast<int>(m);
    n += mp.residuals;
  }
  mp.previous_steps = input.previous_steps.empty() ? mp.nominal_steps : input.previous_steps;
  if (mp.previous_steps.size() != m) {
    refuse("previous_steps", std::to_string(m) + " steps (or none)",
           static_cast<double>(mp.previous_steps.size()));
  }

  // VRP reference (2.16) on k = 0..N: y_s = vrp_const + vrp_steps p.
  // The storage keeps its rows when it has enough (a larger earlier window): only the live
  // N + 1 rows are cleared and filled.
  if (mp.vrp_steps_storage.rows() < N + 1 ||
      mp.vrp_steps_storage.cols() != static_cast<Eigen::Index>(m)) {
    mp.vrp_steps_storage.resize(N + 1, static_cast<Eigen::Index>(m));
  }
  if (mp.vrp_const_storage.rows() < N + 1) mp.vrp_const_storage.resize(N + 1, 2);
  mp.vrp_steps_storage.topRows(N + 1).setZero();
  mp.vrp_const_storage.topRows(N + 1).setZero();
  for (int k = 0; k <= N; ++k) {
    const double t = input.time + k * options.dt;
    for (const auto& [id, w] : reference_weights(vrp_table, t)) {
      const Eigen::Vector2d& cop = vrp_table.cop[static_cast<std::size_t>(id + 2)];
      if (id >= static_cast<int>(first) && id <= static_cast<int>(last)) {
        // The CoP offset is rotated by the nominal yaw (constant), the ankle is the variable.
        const Eigen::Vector2d& ankle = vrp_table.ankle[static_cast<std::size_t>(id + 2)];
        mp.vrp_steps_storage(k, id - static_cast<int>(first)) += w;
        mp.vrp_const_storage.row(k) += w * (cop - ankle).transpose();
      } else {
        mp.vrp_const_storage.row(k) += w * cop.transpose();
      }
    }
  }

  // Cost 2.35 per axis, with Appendix B's reading (ERRATA): z = [u (N); p_axis (m)]. With
  // integral_weights the per-sample sums are scaled by Δt (Riemann sums of integrals).
  const double sum_scale = options.integral_weights ? options.dt : 1.0;
  mp.initial_state.col(0) << input.dcm.x(), input.dcm_velocity.x();
  mp.initial_state.col(1) << input.dcm.y(), input.dcm_velocity.y();
  Eigen::MatrixXd P;
  Eigen::VectorXd q;
  double r = 0.0;
  if (mp.residual_form) {
    MpcBuildCache::SweepWorkspace local;
    MpcBuildCache::SweepWorkspace* sw = &local;
    if (cache != nullptr) {
      if (cache->sweep.size() < m) cache->sweep.resize(m);
      sw = &cache->sweep[m - 1];
    }
    residual_cost(mp, sum_scale, n,
                  ResidualWorkspace{&sw->stage, &sw->value0, &sw->residual_block});
    if (reuse && same_residual_pattern(mp, mp.layout.residual_slots)) {
      // The same rows: write the moved values (the residual rows come first in A and b, and
      // each of their entries is one triplet, so the values are what a fresh build stores).
      double* values = mp.problem.A.valuePtr();
      for (const MpcProblem::Layout::ResidualSlot& slot : mp.layout.residual_slots) {
        values[slot.index] = -mp.residual_map(slot.row, slot.col);
      }
      mp.problem.b.head(mp.residuals) = mp.residual_offset;
      ++cache->layout_hits;
      mp.layout.valid = true;
      return;
    }
    // Another residual pattern (an entry became exactly zero): the rows are built anew below
    // on the kept variable layout.
    P = Eigen::MatrixXd::Zero(n, n);
    P.diagonal().segment(mp.first_residual, mp.residuals).setOnes();
    q = Eigen::VectorXd::Zero(n);
    r = mp.problem.r;  // ½(ρ_x² + ρ_y²), set by residual_cost
  } else {
    const dynamics::OmegaSamples live = mp.omega_samples();
    mp.forward = dynamics::forward_dcm_operators(live);
    mp.reverse = dynamics::reverse_dcm_operators(live);
    const int n_full = n + shift;
    P = Eigen::MatrixXd::Zero(n_full, n_full);
    q = Eigen::VectorXd::Zero(n_full);
    const Eigen::MatrixXd sel_pos = mp.forward.select_position();
    const Eigen::MatrixXd sel_vel = mp.forward.select_velocity();
    const Eigen::MatrixXd pos_u = sel_pos * mp.forward.phiu_state;  // N x N
    const Eigen::MatrixXd vel_u = sel_vel * mp.forward.phiu_state;
    for (int axis = 0; axis < 2; ++axis) {
      const int u0 = axis * N;  // full space
      const Eigen::Vector2d s0 = mp.initial_state.col(axis);
      auto place_u = [&](const Eigen::MatrixXd& Fu) {
        Eigen::MatrixXd F = Eigen::MatrixXd::Zero(Fu.rows(), n_full);
        F.middleCols(u0, N) = Fu;
        return F;
      };
      // Q_f: terminal DCM position against the reverse-time reference at k = N (= ξ_f).
      {
        Eigen::MatrixXd F = place_u(pos_u.row(N - 1));
        for (Eigen::Index i = 0; i < mp.dcm_final_steps.size(); ++i) {  // sliding window
          const StepVars& v = mp.steps[static_cast<std::size_t>(i)];
          F(0, (axis == 0 ? v.px : v.py) + shift) -= mp.dcm_final_steps[i];
        }
        Eigen::VectorXd g(1);
        g[0] = mp.dcm_final[axis] - (sel_pos * mp.forward.phi0_state).row(N - 1).dot(s0);
        add_least_squares(P, q, r, weights.q_f, F, g);
      }
      // Q_v: VRP y_k (k = 1..N) against the step-defined reference.
      {
        Eigen::MatrixXd F = place_u(mp.forward.phiu_vrp);
        for (std::size_t i = 0; i < m; ++i) {
          const int col = (axis == 0 ? mp.steps[i].px : mp.steps[i].py) + shift;
          F.col(col) -= mp.vrp_steps().col(static_cast<Eigen::Index>(i)).tail(N);
        }
        const Eigen::VectorXd g = mp.vrp_const().col(axis).tail(N) - mp.forward.phi0_vrp * s0;
        add_least_squares(P, q, r, sum_scale * weights.q_v, F, g);
      }
      // Q_ξ: DCM velocity k = 1..N; R_ξ: DCM acceleration.
      add_least_squares(P, q, r, sum_scale * weights.q_xi, place_u(vel_u),
                        -(sel_vel * mp.forward.phi0_state) * s0);
      add_least_squares(P, q, r, sum_scale * weights.r_xi, place_u(Eigen::MatrixXd::Identity(N, N)),
                        Eigen::VectorXd::Zero(N));
      // R_f, Q_f,p on the steps.
      for (std::size_t i = 0; i < m; ++i) {
        const int col = (axis == 0 ? mp.steps[i].px : mp.steps[i].py) + shift;
        Eigen::MatrixXd F = Eigen::MatrixXd::Zero(1, n_full);
        F(0, col) = 1.0;
        add_least_squares(P, q, r, weights.r_f, F,
                          Eigen::VectorXd::Constant(1, mp.nominal_steps[i][axis]));
        add_least_squares(P, q, r, weights.q_fp, F,
                          Eigen::VectorXd::Constant(1, mp.previous_steps[i][axis]));
      }
    }
    for (std::size_t i = 0; i < m; ++i) {
      Eigen::MatrixXd F = Eigen::MatrixXd::Zero(1, n_full);
      F(0, mp.steps[i].theta + shift) = 1.0;
      add_least_squares(P, q, r, weights.r_theta, F,
                        Eigen::VectorXd::Constant(1, mp.nominal_yaws[i]));
    }
    P = 0.5 * (P + P.transpose());
    if (mp.eliminated) {
      // Schur complement of the acceleration block: the u of each axis enter only the cost, so
      // min over u of ½[u; z]ᵀP[u; z] + qᵀ[u; z] is attained at u = −P_uu⁻¹(q_u + P_uz z). The
      // x and y blocks of P_uu are the same matrix (same operators and weights): factor it once.
      const Eigen::LLT<Eigen::MatrixXd> llt(P.topLeftCorner(N, N));
      if (llt.info() != Eigen::Success)
        refuse("weights", "a positive definite acceleration block", 0);
      mp.u_from_vars = Eigen::MatrixXd::Zero(2 * N, n);
      mp.u_const = Eigen::VectorXd::Zero(2 * N);
      Eigen::MatrixXd Pr = P.bottomRightCorner(n, n);
      Eigen::VectorXd qr = q.tail(n);
      for (int axis = 0; axis < 2; ++axis) {
        const Eigen::MatrixXd Puz = P.block(axis * N, 2 * N, N, n);
        const Eigen::VectorXd qu = q.segment(axis * N, N);
        const Eigen::MatrixXd K = llt.solve(Puz);
        const Eigen::VectorXd k = llt.solve(qu);
        mp.u_from_vars.middleRows(axis * N, N) = -K;
        mp.u_const.segment(axis * N, N) = -k;
        Pr.noalias() -= Puz.transpose() * K;
        qr.noalias() -= Puz.transpose() * k;
        r -= 0.5 * qu.dot(k);
      }
      P = 0.5 * (Pr + Pr.transpose());
      q = qr;
    }
  }

  miqp::ProblemBuilder builder(n);
  builder.set_objective(P.sparseView(0.0, 0.0), q, r);
  int rows = 0;  // rows written so far (the reach rows of a fixed stance are recorded by index)
  mp.layout.fixed_stances.clear();
  if (mp.residual_form) {
    // w − (residual_map x) = residual_offset, as zero-cone rows A x + s = b, s = 0.
    std::vector<miqp::Triplet> t;
    for (int i = 0; i < mp.residuals; ++i) {
      t.emplace_back(i, mp.first_residual + i, 1.0);
      for (int j = 0; j < mp.first_residual; ++j) {
        if (mp.residual_map(i, j) != 0.0) t.emplace_back(i, j, -mp.residual_map(i, j));
      }
    }
    miqp::SparseMatrix a(mp.residuals, n);
    a.setFromTriplets(t.begin(), t.end());
    builder.add_rows(miqp::ConeType::zero, a, mp.residual_offset);
    rows += mp.residuals;
  }

  // Bounds: yaws inside their piecewise range, c, s in [-1, 1], binaries in [0, 1].
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd lb = Eigen::VectorXd::Constant(n, -inf);
  Eigen::VectorXd ub = Eigen::VectorXd::Constant(n, inf);
  for (std::size_t i = 0; i < m; ++i) {
    const StepVars& v = mp.steps[i];
    lb[v.theta] = mp.sin_cos[i].theta_min();
    ub[v.theta] = mp.sin_cos[i].theta_max();
    if (v.c < 0) continue;
    lb[v.c] = lb[v.s] = -1.0;
    ub[v.c] = ub[v.s] = 1.0;
    reachability::set_binary_bounds(lb, ub, n, v.first_binary, v.num_binaries);
  }
  builder.set_bounds(lb, ub);

  // Piecewise sin/cos (2.36, 2.37) for every step with c, s.
  reachability::SinCosOptions sc;
  sc.binaries = options.binaries;
  for (std::size_t i = 0; i < m; ++i) {
    const StepVars& v = mp.steps[i];
    if (v.c < 0) continue;
    reachability::VarIndex vi;
    vi.px = v.px;
    vi.py = v.py;
    vi.theta = v.theta;
    vi.c = v.c;
    vi.s = v.s;
    vi.first_binary = v.first_binary;
    rows += reachability::add_piecewise_sin_cos(builder, n, mp.sin_cos[i], vi, sc);
  }

  // Two-circle reachability with rotation (2.38): each step from its stance foot, which is a
  // window step (variables, rotation (c, s)) or a fixed foot (constant pose and yaw).
  if (options.reachability) {
    for (std::size_t i = 0; i < m; ++i) {
      const StepVars& v = mp.steps[i];
      const std::size_t j = v.plan_index;
      const int stance = stance_id(plan, j);
      const reachability::TwoCircleReach reach =
          reachability::two_circle_reach(reach_limits(input.robot, plan.steps[j].side));
      reachability::PositionRef prev;
      reachability::RotationRef prev_rot;
      if (stance >= static_cast<int>(first)) {
        const StepVars& sv = mp.steps[static_cast<std::size_t>(stance) - first];
        if (sv.c < 0) refuse("plan", "a stance step with rotation variables", stance);
        prev = reachability::PositionRef::variables(sv.px, sv.py);
        prev_rot = reachability::RotationRef::variables(sv.c, sv.s);
      } else {
        const FootInfo f = foot_info(plan, stance);
        prev = reachability::PositionRef::constant(f.ankle);
        prev_rot = reachability::RotationRef::fixed(f.yaw);
        mp.layout.fixed_stances.push_back({i, f.ankle, f.yaw, rows});
      }
      rows += reachability::add_two_circle_reach(builder, n, reach, prev, prev_rot,
                                                 reachability::PositionRef::variables(v.px, v.py));
    }
  }
  // Optional terrain regions: the step's ankle inside its convex region (linear rows).
  for (const StepRegion& reg : input.step_regions) {
    if (reg.step >= n_steps) refuse("step_regions.step", "a plan step index", reg.step);
    if (!std::isfinite(reg.margin) || reg.margin < 0.0) {
      refuse("step_regions.margin", "a finite non-negative margin", reg.margin);
    }
    if (reg.step < first || reg.step > last) continue;
    const StepVars& v = mp.steps[reg.step - first];
    reachability::add_region_membership(
        builder, n, reg.region, reachability::PositionRef::variables(v.px, v.py), reg.margin);
  }
  mp.problem = builder.build();
  mp.problem.name = "dcm_mpc";
  if (in_place && cache != nullptr && mp.residual_form && !sliding) {
    MpcProblem::Layout& lay = mp.layout;
    record_residual_slots(mp, lay.residual_slots);
    lay.first = first;
    lay.m = m;
    lay.options = options;
    lay.reach = reach_key(input.robot);
    lay.regions = input.step_regions;
    lay.window.clear();
    for (std::size_t i = 0; i < m; ++i) {
      const dynamics::Step& st = plan.steps[first + i];
      lay.window.push_back({st.side, st.position, st.yaw, stance_id(plan, first + i)});
    }
    lay.valid = true;
    ++cache->layout_misses;
  }
}

}  // namespace

MpcProblem build_problem(const MpcInput& input, const MpcWeights& weights,
                         const MpcOptions& options, MpcBuildCache* cache) {
  MpcProblem mp;
  build_into(input, weights, options, cache, mp, false);
  return mp;
}

void build_problem_in_place(const MpcInput& input, const MpcWeights& weights,
                            const MpcOptions& options, MpcBuildCache& cache, MpcProblem& out) {
  build_into(input, weights, options, &cache, out, true);
}

MpcSolution decode(const MpcProblem& mp, const Eigen::Ref<const Eigen::VectorXd>& x) {
  MpcSolution sol;
  decode(mp, x, sol);
  return sol;
}

void decode(const MpcProblem& mp, const Eigen::Ref<const Eigen::VectorXd>& x, MpcSolution& sol) {
  if (x.size() != mp.problem.num_vars()) {
    refuse("x", std::to_string(mp.problem.num_vars()) + " entries", static_cast<double>(x.size()));
  }
  const int N = mp.samples;
  const std::size_t m = mp.steps.size();
  sol.x = x;
  // The trajectories' storage grows to the largest window decoded and is then reused: only
  // its first N + 1 columns (N acceleration rows) are written and live.
  sol.samples = N;
  if (sol.accelerations_storage.rows() < N) sol.accelerations_storage.resize(N, 2);
  sol.steps.resize(m);
  sol.yaws.resize(m);
  sol.yaw_segments.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    const StepVars& v = mp.steps[i];
    sol.steps[i] = Eigen::Vector2d(x[v.px], x[v.py]);
    sol.yaws[i] = x[v.theta];
    int seg = -1;
    if (v.c >= 0) {
      for (int l = 0; l < mp.sin_cos[i].segments(); ++l) {
        if (x[v.first_binary + l] > 0.5) seg = l;
      }
    }
    sol.yaw_segments[i] = seg;
  }
  sol.times.resize(static_cast<std::size_t>(N) + 1);
  for (int k = 0; k <= N; ++k) sol.times[static_cast<std::size_t>(k)] = mp.t0 + k * mp.dt;
  for (Eigen::Matrix2Xd* a : {&sol.dcm_storage, &sol.dcm_velocity_storage, &sol.vrp_storage,
                              &sol.vrp_reference_storage, &sol.dcm_reference_storage}) {
    if (a->cols() < N + 1) a->resize(2, N + 1);
  }
  const double dt = mp.dt;
  const int mi = static_cast<int>(m);
  Eigen::VectorXd u_expanded;  // the expanded form only
  if (mp.eliminated && !mp.residual_form) u_expanded = mp.u_const + mp.u_from_vars * x;
  for (int axis = 0; axis < 2; ++axis) {
    // This axis' coordinate of window step i (read in place: no temporary vector).
    auto p = [&](int i) { return sol.steps[static_cast<std::size_t>(i)][axis]; };
    // Zero-order hold of the accelerations (2.17), integrated step by step; in residual form
    // each u_k comes from the sweep's feedback row on the state reached.
    Eigen::Vector2d st = mp.initial_state.col(axis);
    sol.dcm_storage(axis, 0) = st[0];
    sol.dcm_velocity_storage(axis, 0) = st[1];
    for (int k = 0; k < N; ++k) {
      double u = 0.0;
      if (mp.residual_form) {
        const auto g = mp.feedback_storage.row(k);
        // g.segment(3, m) · p summed in order (a row of a column-major matrix: Eigen sums it
        // the same way, so the result is the same).
        double gp = g[3] * p(0);
        for (int i = 1; i < mi; ++i) gp += g[3 + i] * p(i);
        u = -(g[1] * st[0] + g[2] * st[1] + gp + g[3 + mi + axis]) / g[0];
      } else if (mp.eliminated) {
        u = u_expanded[axis * N + k];
      } else {
        u = x[(axis == 0 ? mp.ux : mp.uy) + k];
      }
      sol.accelerations_storage(k, axis) = u;
      st = Eigen::Vector2d(st[0] + dt * st[1] + 0.5 * dt * dt * u, st[1] + dt * u);
      sol.dcm_storage(axis, k + 1) = st[0];
      sol.dcm_velocity_storage(axis, k + 1) = st[1];
    }
    // y_k = C_k s_k (2.18), k = 0..N.
    for (int k = 0; k <= N; ++k) {
      const double w = mp.omega_storage.omega[k];
      sol.vrp_storage(axis, k) =
          sol.dcm_storage(axis, k) -
          w / (w * w - mp.omega_storage.omega_dot[k]) * sol.dcm_velocity_storage(axis, k);
    }
    // y_ref = vrp_const + vrp_steps p, the product accumulated column by column from zero
    // (as a matrix-vector product sums it), written in place.
    for (int k = 0; k <= N; ++k) {
      double acc = 0.0;
      for (int i = 0; i < mi; ++i) acc += mp.vrp_steps_storage(k, i) * p(i);
      sol.vrp_reference_storage(axis, k) = mp.vrp_const_storage(k, axis) + acc;
    }
    const auto yref = sol.vrp_reference_storage.row(axis);
    // Reverse-time reference (2.22): backward Heun steps (ERRATA 2.21) from ξ_N = ξ_f.
    sol.dcm_reference_storage(axis, N) = mp.dcm_final[axis];
    if (mp.dcm_final_steps.size() > 0) {  // sliding window (allocates; not the default)
      Eigen::VectorXd pv(mi);
      for (int i = 0; i < mi; ++i) pv[i] = p(i);
      sol.dcm_reference_storage(axis, N) += mp.dcm_final_steps.dot(pv);
    }
    for (int k = N; k >= 1; --k) {
      const dynamics::HeunCoefficients h = dynamics::heun_reverse_step(
          mp.omega_storage.dcm_rate_gain[k - 1], mp.omega_storage.dcm_rate_gain[k], dt);
      sol.dcm_reference_storage(axis, k - 1) =
          h.a * sol.dcm_reference_storage(axis, k) + h.b * yref[k - 1] + h.c * yref[k];
    }
  }
  // mp.problem.objective(x) = ½xᵀPx + qᵀx + r, with P x written into a per-thread scratch
  // vector instead of a temporary (the same products and sums).
  // The scratch keeps the storage of the largest problem decoded on this thread (a resized
  // Eigen vector reallocates), and its head is the live P x.
  thread_local Eigen::VectorXd px;
  if (px.size() < x.size()) px.resize(x.size());
  auto px_live = px.head(x.size());
  px_live.noalias() = mp.problem.P * x;
  sol.objective = 0.5 * x.dot(px_live) + mp.problem.q.dot(x) + mp.problem.r;
}

void MpcSolution::reserve(int max_samples, std::size_t max_steps) {
  if (max_samples < 0) refuse("samples", "a sample count >= 0", max_samples);
  const Eigen::Index cols = max_samples + 1;
  for (Eigen::Matrix2Xd* a : {&dcm_storage, &dcm_velocity_storage, &vrp_storage,
                              &vrp_reference_storage, &dcm_reference_storage}) {
    if (a->cols() < cols) a->conservativeResize(2, cols);
  }
  if (accelerations_storage.rows() < max_samples) {
    accelerations_storage.conservativeResize(max_samples, 2);
  }
  times.reserve(static_cast<std::size_t>(cols));
  steps.reserve(max_steps);
  yaws.reserve(max_steps);
  yaw_segments.reserve(max_steps);
}

miqp::BnbSettings default_bnb_settings() {
  miqp::BnbSettings s;
  s.sos1_branching = false;
  s.branching = miqp::Branching::most_fractional;
  // The residual form's objective and node bounds are accurate relative to the optimum itself
  // (docs/mpc.md), and loop optima are about 1e-3: a gap relative to max(1, |f − r|) would
  // stop 1e-6 away, a thousandth of the optimum. Purely relative to the whole objective (its
  // constant ½ρ² is a genuine part of the cost, often most of it, and cancels nothing), with
  // abs_gap (1e-9) as the floor.
  s.gap_floor = 0.0;
  s.gap_includes_constant = true;
  // Set up every control tick: the presolve report keeps its counts but composes no log lines.
  s.presolve_log = false;
  return s;
}

MpcSolution solve(const MpcProblem& mp, const miqp::BnbSettings& settings,
                  const Eigen::VectorXd* previous) {
  miqp::BranchAndBound bnb;
  return solve(mp, bnb, settings, previous);
}

MpcSolution solve(const MpcProblem& mp, miqp::BranchAndBound& bnb,
                  const miqp::BnbSettings& settings, const Eigen::VectorXd* previous) {
  MpcSolution sol;
  solve(mp, bnb, settings, previous, sol);
  return sol;
}

void solve(const MpcProblem& mp, miqp::BranchAndBound& bnb, const miqp::BnbSettings& settings,
           const Eigen::VectorXd* previous, MpcSolution& out) {
  bnb.setup(mp.problem, settings);
  // The previous solution of this layout, else the nominal steps and yaws (binaries on the
  // nominal yaw's segment), is the candidate incumbent. It is evaluated (its continuous part
  // re-optimized, one more interior-point solve) only when the root's bound and its rounding
  // of the yaw segments leave the gap open: with the sin/cos families hulled the rounded
  // relaxation is optimal whenever the reach rows are slack at it, and then the candidate
  // costs nothing.
  if (previous != nullptr && previous->size() == mp.problem.num_vars()) {
    bnb.add_candidate(*previous);
  } else {
    bnb.add_candidate(mp.nominal_point());
  }
  const miqp::BnbResult& res = bnb.solve();
  if (res.x.size() == mp.problem.num_vars()) {
    decode(mp, res.x, out);
  } else {
    out.x.resize(0);  // no point: the caller sees an empty decision vector
  }
  out.status = res.status;
  out.objective = res.objective;
  out.best_bound = res.best_bound;
  out.gap = res.gap;
  out.nodes = res.nodes;
  out.solve_time_s = res.solve_time_s;
}

}  // namespace fmpc::mpc
