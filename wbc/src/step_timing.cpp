#include "fmpc/wbc/step_timing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "fmpc/miqp/active_set.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/problem.hpp"
#include "fmpc/wbc/step_timing_problem.hpp"

namespace fmpc::wbc {

namespace fd = fmpc::dynamics;

namespace {

void check(bool ok, const char* where, const std::string& field, const char* expected, double got) {
  if (!ok) {
    throw std::invalid_argument(std::string(where) + ": expected " + field + " " + expected +
                                ", got " + std::to_string(got));
  }
}

Eigen::Vector2d xy(const Eigen::Vector3d& p) { return p.head<2>(); }

}  // namespace

// ------------------------------------------------------------------------------ geometry

void LegGeometry::validate() const {
  const char* w = "LegGeometry";
  check(std::isfinite(thigh) && thigh > 0.0, w, "thigh", "> 0", thigh);
  check(std::isfinite(shank) && shank > 0.0, w, "shank", "> 0", shank);
  check(std::isfinite(ankle_height) && ankle_height >= 0.0, w, "ankle_height", ">= 0",
        ankle_height);
  check(std::isfinite(hip_half_width) && hip_half_width >= 0.0, w, "hip_half_width", ">= 0",
        hip_half_width);
}

LegGeometry LegGeometry::from_robot(const fd::RobotDescription& robot) {
  if (!robot.has_leg_geometry()) {
    throw std::invalid_argument(
        "LegGeometry::from_robot: expected a robot with leg geometry, got " + robot.name +
        " without thigh/shank/ankle_height");
  }
  LegGeometry leg;
  leg.thigh = robot.thigh_length;
  leg.shank = robot.shank_length;
  leg.ankle_height = robot.ankle_height;
  leg.hip_half_width = robot.hip_half_width;
  leg.validate();
  return leg;
}

double leg_length(const LegGeometry& leg, double knee_bend) {
  const double a = leg.thigh, b = leg.shank;
  return std::sqrt(a * a + b * b + 2.0 * a * b * std::cos(knee_bend));
}

double knee_bend_from_length(const LegGeometry& leg, double length) {
  const double a = leg.thigh, b = leg.shank;
  const double c = (length * length - a * a - b * b) / (2.0 * a * b);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

void KneeBounds::validate() const {
  check(std::isfinite(min_bend) && min_bend >= 0.0, "KneeBounds", "min_bend", ">= 0", min_bend);
  check(std::isfinite(max_bend) && max_bend > min_bend && max_bend < std::numbers::pi, "KneeBounds",
        "max_bend", "in (min_bend, pi)", max_bend);
}

double FeasibilityRegion::best_hip_height(const Eigen::Vector2d& com) const {
  // Each leg is at most l_max long, so the hip height H is at most z_j + √(l_max² − d_j²); the
  // hips stay above both ankles (a leg never points up).
  const double d_t = (com - trail_center).norm(), d_l = (com - lead_center).norm();
  const double l2 = max_length * max_length;
  if (d_t > max_length || d_l > max_length) return std::numeric_limits<double>::quiet_NaN();
  const double h =
      std::min(trail_height + std::sqrt(l2 - d_t * d_t), lead_height + std::sqrt(l2 - d_l * d_l));
  if (h < std::max(trail_height, lead_height)) return std::numeric_limits<double>::quiet_NaN();
  return h;
}

bool FeasibilityRegion::contains(const Eigen::Vector2d& com, double tol) const {
  // Both leg lengths grow with the hip height above their ankles, so the highest allowed height
  // is the best: the region holds `com` exactly when both legs are at least l_min long there.
  const double d_t = (com - trail_center).norm(), d_l = (com - lead_center).norm();
  const double l = max_length + tol;
  if (d_t > l || d_l > l) return false;
  const double h = std::min(trail_height + std::sqrt(std::max(0.0, l * l - d_t * d_t)),
                            lead_height + std::sqrt(std::max(0.0, l * l - d_l * d_l)));
  if (h < std::max(trail_height, lead_height) - tol) return false;
  const double zt = std::max(0.0, h - trail_height), zl = std::max(0.0, h - lead_height);
  return std::min(std::sqrt(d_t * d_t + zt * zt), std::sqrt(d_l * d_l + zl * zl)) >=
         min_length - tol;
}

namespace {

// u coordinates of the intersections of two circles in the vertical (u, z) plane.
void circle_intersections(double ua, double za, double ra, double ub, double zb, double rb,
                          std::vector<double>& out) {
  const double du = ub - ua, dz = zb - za;
  const double d2 = du * du + dz * dz, d = std::sqrt(d2);
  if (!(d > 0.0) || d > ra + rb || d < std::abs(ra - rb)) return;
  const double a = (ra * ra - rb * rb + d2) / (2.0 * d);  // from centre a along the centre line
  const double h = std::sqrt(std::max(0.0, ra * ra - a * a));
  const double um = ua + a * du / d;
  out.push_back(um + h * dz / d);
  out.push_back(um - h * dz / d);
}

// u coordinates where a circle (centre uc, zc, radius r) crosses the horizontal line z.
void circle_at_height(double uc, double zc, double r, double z, std::vector<double>& out) {
  const double dz = z - zc;
  if (std::abs(dz) > r) return;
  const double w = std::sqrt(r * r - dz * dz);
  out.push_back(uc - w);
  out.push_back(uc + w);
}

}  // namespace

std::vector<AxisInterval> FeasibilityRegion::intervals(double v) const {
  // On the line at normal offset v the spheres of radius l about the ankles cut the vertical
  // plane through the line in circles of radius √(l² − v²) about (∓D/2, z_ankle). The region's
  // edges on the line are where one of the two conditions of a common hip height changes sign:
  // the trailing leg's lowest height (on its inner circle, or its ankle height) meets the
  // leading leg's highest (on its outer circle), or the other way round; and the ends of the
  // outer disks. Those are circle-circle and circle-line intersections, in closed form; between
  // consecutive candidates the region is tested at the midpoint.
  std::vector<AxisInterval> out;
  const double r_max2 = max_length * max_length - v * v;
  if (!(r_max2 > 0.0)) return out;
  const double r_max = std::sqrt(r_max2);
  const double r_min = std::sqrt(std::max(0.0, min_length * min_length - v * v));
  const double ut = -0.5 * distance, ul = 0.5 * distance;
  const double lo = std::max(ut - r_max, ul - r_max), hi = std::min(ut + r_max, ul + r_max);
  if (!(hi > lo)) return out;
  std::vector<double> c = {lo, hi, ut - r_min, ut + r_min, ul - r_min, ul + r_min};
  circle_intersections(ut, trail_height, r_min, ul, lead_height, r_max, c);
  circle_intersections(ul, lead_height, r_min, ut, trail_height, r_max, c);
  circle_at_height(ul, lead_height, r_max, trail_height, c);
  circle_at_height(ut, trail_height, r_max, lead_height, c);
  std::vector<double> u;
  for (double x : c)
    if (x >= lo && x <= hi) u.push_back(x);
  std::sort(u.begin(), u.end());
  const Eigen::Vector2d m = midpoint();
  for (std::size_t k = 0; k + 1 < u.size(); ++k) {
    if (!(u[k + 1] > u[k])) continue;
    const double mid = 0.5 * (u[k] + u[k + 1]);
    if (!contains(m + mid * axis + v * normal)) continue;
    if (!out.empty() && out.back().upper >= u[k]) {
      out.back().upper = u[k + 1];
    } else {
      out.push_back({u[k], u[k + 1]});
    }
  }
  return out;
}

double FeasibilityRegion::edge(double v, double u, bool lower) const {
  double best = std::numeric_limits<double>::quiet_NaN();
  for (const AxisInterval& i : intervals(v)) {
    const double e = lower ? i.lower : i.upper;
    if (std::isnan(best) || std::abs(e - u) < std::abs(best - u)) best = e;
  }
  return best;
}

double FeasibilityRegion::required_adjustment(const Eigen::Vector2d& com) const {
  const double u = along(com);
  std::vector<AxisInterval> iv = intervals(across(com));
  if (iv.empty()) iv = intervals(0.0);
  double best = std::numeric_limits<double>::infinity();
  for (const AxisInterval& i : iv) {
    if (u >= i.lower && u <= i.upper) return 0.0;
    // beyond F_max: move back; behind F_min: move forward (4.12)
    const double move = u > i.upper ? i.upper - u : i.lower - u;
    if (std::abs(move) < std::abs(best)) best = move;
  }
  return std::isfinite(best) ? best : 0.0;
}

double FeasibilityRegion::required_knee_bend(const LegGeometry& leg,
                                             const Eigen::Vector2d& com) const {
  // The hip height is free: the best one is the highest both legs reach (best_hip_height),
  // where the leg that limits it is as long as allowed and the other one bends most.
  const double h = best_hip_height(com);
  if (std::isnan(h)) return std::numeric_limits<double>::infinity();
  const double d_t = (com - trail_center).norm(), d_l = (com - lead_center).norm();
  const double zt = h - trail_height, zl = h - lead_height;
  const double shorter = std::min(std::sqrt(d_t * d_t + zt * zt), std::sqrt(d_l * d_l + zl * zl));
  return knee_bend_from_length(leg, std::min(shorter, max_length));
}

FeasibilityRegion feasibility_region(const LegGeometry& leg, const KneeBounds& bounds,
                                     const fd::FootPose& trail, fd::Side trail_side,
                                     const fd::FootPose& lead) {
  leg.validate();
  bounds.validate();
  // Hips ±hip_half_width across the mean yaw; a sphere about an ankle becomes, for the CoM, a
  // sphere about the ankle minus that hip's offset (the CoM-to-hip vector is held constant).
  const double yaw = std::atan2(std::sin(trail.yaw) + std::sin(lead.yaw),
                                std::cos(trail.yaw) + std::cos(lead.yaw));
  const Eigen::Vector2d left_of(-std::sin(yaw), std::cos(yaw));
  const double trail_sign = trail_side == fd::Side::left ? 1.0 : -1.0;
  FeasibilityRegion r;
  r.trail_center = xy(trail.position) - trail_sign * leg.hip_half_width * left_of;
  r.lead_center = xy(lead.position) + trail_sign * leg.hip_half_width * left_of;
  r.trail_height = trail.position.z();
  r.lead_height = lead.position.z();
  const Eigen::Vector2d d = r.lead_center - r.trail_center;
  r.distance = d.norm();
  if (!(r.distance > 1e-6)) {
    throw std::invalid_argument(
        "feasibility_region: expected the sphere centres apart, got distance " +
        std::to_string(r.distance));
  }
  r.axis = d / r.distance;
  r.normal = Eigen::Vector2d(-r.axis.y(), r.axis.x());
  r.min_length = leg_length(leg, bounds.max_bend);
  r.max_length = leg_length(leg, bounds.min_bend);
  const double rise = std::abs(r.lead_height - r.trail_height);
  if (!(rise < r.max_length)) {
    throw std::invalid_argument("feasibility_region: expected the ankles less than l_max = " +
                                std::to_string(r.max_length) + " m apart in height, got " +
                                std::to_string(rise));
  }
  // Flat ground: d_l² − d_r² = 2 u D along the axis (u from the midpoint), so
  // |u| ≤ (l_max² − l_min²)/(2D).
  r.half_width = (r.max_length * r.max_length - r.min_length * r.min_length) / (2.0 * r.distance);
  return r;
}

FeasibilityRegion touchdown_region(const LegGeometry& leg, const KneeBounds& bounds,
                                   const fd::FootstepPlan& plan, std::size_t step) {
  if (step >= plan.steps.size()) {
    throw std::invalid_argument("touchdown_region: expected step < " +
                                std::to_string(plan.steps.size()) + ", got " +
                                std::to_string(step));
  }
  const fd::Step& s = plan.steps[step];
  const fd::Side trail_side = fd::opposite(s.side);
  const fd::FootPose trail = plan.foot_before(trail_side, step);
  fd::FootPose lead;
  lead.position = s.position;
  lead.yaw = s.yaw;
  return feasibility_region(leg, bounds, trail, trail_side, lead);
}

// ------------------------------------------------------------------------- settings

void TimingSettings::validate() const {
  knee.validate();
  const char* w = "TimingSettings";
  check(std::isfinite(weights.parallel) && weights.parallel > 0.0, w, "weights.parallel", "> 0",
        weights.parallel);
  check(std::isfinite(weights.perpendicular) && weights.perpendicular >= 0.0, w,
        "weights.perpendicular", ">= 0", weights.perpendicular);
  check(std::isfinite(weights.timing) && weights.timing > 0.0, w, "weights.timing", "> 0",
        weights.timing);
  check(std::isfinite(weights.symmetry) && weights.symmetry >= 0.0, w, "weights.symmetry", ">= 0",
        weights.symmetry);
  check(std::isfinite(min_transfer_segment) && min_transfer_segment >= 0.0, w,
        "min_transfer_segment", ">= 0", min_transfer_segment);
  check(std::isfinite(min_swing_segment) && min_swing_segment > 0.0, w, "min_swing_segment", "> 0",
        min_swing_segment);
  check(
      std::isfinite(max_segment) && max_segment > std::max(min_transfer_segment, min_swing_segment),
      w, "max_segment", "> the minimum segments", max_segment);
  check(std::isfinite(feedback_gain) && feedback_gain > 0.0 && feedback_gain < 2.0, w,
        "feedback_gain", "in (0, 2)", feedback_gain);
  check(std::isfinite(tolerance) && tolerance > 0.0, w, "tolerance", "> 0", tolerance);
  check(std::isfinite(timing_tolerance) && timing_tolerance > 0.0, w, "timing_tolerance", "> 0",
        timing_tolerance);
  check(max_iterations >= 1, w, "max_iterations", ">= 1", max_iterations);
  check(std::isfinite(gradient_step) && gradient_step > 0.0 && gradient_step < 1e-2, w,
        "gradient_step", "in (0, 0.01)", gradient_step);
  check(std::isfinite(trust_region) && trust_region > 0.0, w, "trust_region", "> 0", trust_region);
}

std::string to_string(TimingStatus status) {
  switch (status) {
    case TimingStatus::unchanged:
      return "unchanged";
    case TimingStatus::converged:
      return "converged";
    case TimingStatus::max_iterations:
      return "max_iterations";
    case TimingStatus::qp_failed:
      return "qp_failed";
  }
  return "unknown";
}

// --------------------------------------------------------------------- timing vector

Eigen::VectorXd extended_timing(const fd::IcpPlanner& planner) {
  const Eigen::VectorXd t = planner.timing_vector();
  Eigen::VectorXd out(t.size() + 2);
  out << t, planner.final_transfer_durations();
  return out;
}

void set_extended_timing(fd::IcpPlanner& planner, const Eigen::VectorXd& timing) {
  const auto n = static_cast<Eigen::Index>(4 * planner.step_count());
  if (timing.size() != n + 2) {
    throw std::invalid_argument("set_extended_timing: expected " + std::to_string(n + 2) +
                                " entries, got " + std::to_string(timing.size()));
  }
  planner.set_timing_vector(timing.head(n));
  planner.set_final_transfer_durations(timing.tail<2>());
}

fd::FootstepPlan plan_with_timing(const fd::FootstepPlan& plan, const Eigen::VectorXd& timing) {
  const auto n = static_cast<Eigen::Index>(plan.steps.size());
  if (timing.size() != 4 * n + 2) {
    throw std::invalid_argument("plan_with_timing: expected " + std::to_string(4 * n + 2) +
                                " entries, got " + std::to_string(timing.size()));
  }
  auto split = [](double first, double total) {
    return total > 0.0 ? first / total : std::numeric_limits<double>::quiet_NaN();
  };
  fd::FootstepPlan out = plan;
  for (Eigen::Index i = 0; i < n; ++i) {
    fd::Step& s = out.steps[static_cast<std::size_t>(i)];
    s.transfer_time = timing[4 * i] + timing[4 * i + 1];
    s.transfer_split = split(timing[4 * i], s.transfer_time);
    s.swing_time = timing[4 * i + 2] + timing[4 * i + 3];
    s.swing_split = split(timing[4 * i + 2], s.swing_time);
  }
  out.final_transfer_time = timing[4 * n] + timing[4 * n + 1];
  out.final_transfer_split = split(timing[4 * n], out.final_transfer_time);
  out.validate();
  return out;
}

Eigen::Vector2d touchdown_com(const fd::IcpPlanner& planner, std::size_t step) {
  return planner.sample(planner.transfer_start(step + 1)).com;
}

// ----------------------------------------------------------------------- the problem

TimingProblem::TimingProblem(TouchdownReference& reference, const fd::FootstepPlan& plan,
                             const LegGeometry& leg, std::size_t step,
                             const TimingSettings& settings)
    : reference_(&reference), step_(step), settings_(settings) {
  settings_.validate();
  if (step >= reference.step_count() || reference.step_count() != plan.steps.size()) {
    throw std::invalid_argument(
        "TimingProblem: expected step < " + std::to_string(reference.step_count()) +
        " of a reference built on the plan, got step " + std::to_string(step) + " (plan with " +
        std::to_string(plan.steps.size()) + " steps)");
  }
  region_ = touchdown_region(leg, settings_.knee, plan, step);
  T0_ = reference.timing();
  // 4.14 entries of this step (transfer, swing) and of the next transfer (the final one after
  // the last step, stored at 4n, 4n + 1).
  const int base = 4 * static_cast<int>(step);
  if (settings_.adjust_current_transfer) {
    vars_.push_back(base);
    vars_.push_back(base + 1);
  }
  vars_.push_back(base + 2);
  vars_.push_back(base + 3);
  vars_.push_back(base + 4);
  vars_.push_back(base + 5);
  const int m = size();
  lo_.resize(m);
  hi_.resize(m);
  W_ = settings_.weights.timing * Eigen::MatrixXd::Identity(m, m);
  for (int j = 0; j < m; ++j) {
    const int idx = vars_[static_cast<std::size_t>(j)];
    const bool swing = (idx % 4) >= 2 && idx < 4 * static_cast<int>(reference.step_count());
    const double lo = swing ? settings_.min_swing_segment : settings_.min_transfer_segment;
    lo_[j] = std::min(lo, T0_[idx]) - T0_[idx];
    hi_[j] = std::max(settings_.max_segment, T0_[idx]) - T0_[idx];
  }
  // J_α (4.21): each phase's pair (ini, end) is adjacent in vars_.
  for (int j = 0; j + 1 < m; j += 2) {
    const double r = settings_.weights.symmetry;
    W_(j, j) += r;
    W_(j + 1, j + 1) += r;
    W_(j, j + 1) -= r;
    W_(j + 1, j) -= r;
  }
  work_ = T0_;
  f0_ = reference.touchdown_com(step);
  ++evaluations_;
  required_ = region_.required_adjustment(f0_);
}

double TimingProblem::remaining(const Eigen::Vector2d& f) const {
  const double e = region_.edge(region_.across(f), region_.along(f), required_ > 0.0);
  if (std::isnan(e)) return required_ - region_.axis.dot(f - f0_);
  return e - region_.along(f);
}

Eigen::Vector2d TimingProblem::remaining_gradient(const Eigen::Vector2d& f) const {
  // d(edge(v) − u)/df = edge'(v) n̂ − ŝ; edge'(v) by a central difference (zero on flat ground).
  const double v = region_.across(f), u = region_.along(f), h = 1e-6;
  const bool lower = required_ > 0.0;
  const double ep = region_.edge(v + h, u, lower), em = region_.edge(v - h, u, lower);
  const double slope = std::isnan(ep) || std::isnan(em) ? 0.0 : (ep - em) / (2.0 * h);
  return slope * region_.normal - region_.axis;
}

Eigen::VectorXd TimingProblem::timing(const Eigen::VectorXd& dT) const {
  Eigen::VectorXd T = T0_;
  for (int j = 0; j < size(); ++j) T[vars_[static_cast<std::size_t>(j)]] += dT[j];
  return T;
}

Eigen::Vector2d TimingProblem::com(const Eigen::VectorXd& dT) {
  work_ = T0_;
  for (int j = 0; j < size(); ++j) work_[vars_[static_cast<std::size_t>(j)]] += dT[j];
  reference_->set_timing(work_);
  ++evaluations_;
  return reference_->touchdown_com(step_);
}

Eigen::Matrix<double, 2, Eigen::Dynamic> TimingProblem::gradient(const Eigen::VectorXd& dT) {
  const int m = size();
  Eigen::Matrix<double, 2, Eigen::Dynamic> G(2, m);
  const double h = settings_.gradient_step;
  Eigen::VectorXd p = dT;
  for (int j = 0; j < m; ++j) {
    const double t = T0_[vars_[static_cast<std::size_t>(j)]] + dT[j];
    const bool central = t - h >= 0.0;
    p[j] = dT[j] + h;
    const Eigen::Vector2d fp = com(p);
    p[j] = central ? dT[j] - h : dT[j];
    const Eigen::Vector2d fm = com(p);
    G.col(j) = (fp - fm) / (central ? 2.0 * h : h);  // 4.16, 4.17
    p[j] = dT[j];
  }
  return G;
}

void TimingProblem::apply(const Eigen::VectorXd& dT) { com(dT); }

// ---------------------------------------------------------------------- the QP loop

namespace {

// One QP of 4.18-4.23: minimize Q∥(c∥ + g∥ᵀΔT)² + Q⊥(c⊥ + g⊥ᵀΔT)² + ΔTᵀWΔT, lo ≤ ΔT ≤ hi.
struct TimingQp {
  miqp::ActiveSetQp active_set;
  Eigen::MatrixXd H, A_in, A_eq;
  Eigen::VectorXd g, b_in, b_eq;

  bool solve(TimingQpSolver solver, const Eigen::MatrixXd& W, const Eigen::VectorXd& g_par,
             double c_par, const Eigen::VectorXd& g_perp, double c_perp, double q_par,
             double q_perp, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
             Eigen::VectorXd& x, std::string& message) {
    const auto m = W.rows();
    H = 2.0 * (W + q_par * g_par * g_par.transpose() + q_perp * g_perp * g_perp.transpose());
    H = 0.5 * (H + H.transpose());
    g = 2.0 * (q_par * c_par * g_par + q_perp * c_perp * g_perp);
    A_in.resize(2 * m, m);
    A_in << Eigen::MatrixXd::Identity(m, m), -Eigen::MatrixXd::Identity(m, m);
    b_in.resize(2 * m);
    b_in << hi, -lo;
    if (solver == TimingQpSolver::active_set) {
      A_eq.resize(0, m);
      b_eq.resize(0);
      active_set.setup(H, g, A_eq, b_eq, A_in, b_in);
      const miqp::ActiveSetResult& r = active_set.solve();
      if (r.status != miqp::Status::solved) {
        message = "active-set QP: " + std::string(miqp::to_string(r.status));
        return false;
      }
      x = r.x;
      return true;
    }
    miqp::DenseProblem d;
    d.P = H;
    d.q = g;
    d.A = A_in;
    d.b = b_in;
    d.cones.push_back({miqp::ConeType::nonnegative, static_cast<int>(2 * m)});
    miqp::IpmSettings s;
    s.eps_abs = 1e-10;
    s.eps_rel = 1e-10;
    const miqp::Result r = miqp::solve_ipm(d.to_sparse(), s);
    if (r.status != miqp::Status::solved && r.status != miqp::Status::almost_solved) {
      message = "interior-point QP: " + std::string(miqp::to_string(r.status));
      return false;
    }
    x = r.x;
    return true;
  }
};

}  // namespace

TimingResult start_timing_result(const TimingProblem& p, const LegGeometry& leg) {
  TimingResult out;
  out.step = p.step();
  out.region = p.region();
  out.variables = p.variables();
  out.initial_timing = p.initial_timing();
  out.timing = p.initial_timing();
  out.initial_com = p.initial_com();
  out.com = p.initial_com();
  out.required = p.required();
  out.initial_knee_bend = p.region().required_knee_bend(leg, p.initial_com());
  out.knee_bend = out.initial_knee_bend;
  return out;
}

void finish_timing_result(TimingProblem& p, const LegGeometry& leg, const TimingSettings& s,
                          const Eigen::VectorXd& dT, TimingResult& out) {
  out.com = p.com(dT);
  out.timing = p.timing(dT);
  out.achieved = p.region().axis.dot(out.com - p.initial_com());
  out.knee_bend = p.region().required_knee_bend(leg, out.com);
  const double perp = p.region().normal.dot(out.com - p.initial_com());
  out.objective = dT.dot(p.regularization() * dT) + s.weights.perpendicular * perp * perp;
  out.evaluations = p.evaluations();
}

TimingResult optimize_step_timing(fd::IcpPlanner& planner, const fd::FootstepPlan& plan,
                                  const LegGeometry& leg, std::size_t step,
                                  const TimingSettings& settings) {
  IcpPlannerReference reference(planner);
  return optimize_step_timing(reference, plan, leg, step, settings);
}

TimingResult optimize_step_timing(TouchdownReference& reference, const fd::FootstepPlan& plan,
                                  const LegGeometry& leg, std::size_t step,
                                  const TimingSettings& settings) {
  TimingProblem p(reference, plan, leg, step, settings);
  TimingResult out = start_timing_result(p, leg);
  const int m = p.size();
  Eigen::VectorXd dT = Eigen::VectorXd::Zero(m);
  if (p.required() == 0.0) {  // the bound already holds: nothing moves
    out.status = TimingStatus::unchanged;
    finish_timing_result(p, leg, settings, dT, out);
    return out;
  }
  const Eigen::Vector2d& s_par = p.region().axis;
  const Eigen::Vector2d& s_perp = p.region().normal;
  const TimingWeights& w = settings.weights;
  TimingQp qp;
  Eigen::Matrix<double, 2, Eigen::Dynamic> G = p.gradient(dT);
  Eigen::Vector2d f = p.initial_com();
  double target = p.required();  // Δx∥^0 = Δx∥,r
  Eigen::VectorXd x(m), lo(m), hi(m);
  out.status = TimingStatus::max_iterations;
  for (int it = 0; it < settings.max_iterations; ++it) {
    // Linear model of f about the current ΔT (or about ΔT = 0 without relinearization).
    const Eigen::VectorXd g_par = (s_par.transpose() * G).transpose();
    const Eigen::VectorXd g_perp = (s_perp.transpose() * G).transpose();
    double c_par = -target, c_perp = 0.0;
    if (settings.relinearize) {
      c_par += s_par.dot(f - p.initial_com()) - g_par.dot(dT);
      c_perp += s_perp.dot(f - p.initial_com()) - g_perp.dot(dT);
      lo = p.lower().array().max(dT.array() - settings.trust_region).matrix();
      hi = p.upper().array().min(dT.array() + settings.trust_region).matrix();
    } else {
      lo = p.lower();
      hi = p.upper();
    }
    if (!qp.solve(settings.solver, p.regularization(), g_par, c_par, g_perp, c_perp, w.parallel,
                  w.perpendicular, lo, hi, x, out.message)) {
      out.status = TimingStatus::qp_failed;
      break;
    }
    ++out.iterations;
    const double change = (x - dT).cwiseAbs().maxCoeff();
    dT = x;
    f = p.com(dT);
    TimingIteration rec;
    rec.target = target;
    rec.achieved = s_par.dot(f - p.initial_com());
    rec.error = p.remaining(f);  // e∥ of 4.24, on the line through the new CoM
    out.history.push_back(rec);
    if (std::abs(rec.error) < settings.tolerance && change < settings.timing_tolerance) {
      out.status = TimingStatus::converged;
      break;
    }
    target += settings.feedback_gain * rec.error;  // 4.24
    if (settings.relinearize) G = p.gradient(dT);
  }
  finish_timing_result(p, leg, settings, dT, out);
  out.iterations = static_cast<int>(out.history.size());
  return out;
}

}  // namespace fmpc::wbc
