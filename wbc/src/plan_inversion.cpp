#include "fmpc/wbc/plan_inversion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fmpc::wbc {

using dynamics::IcpSegment;
using dynamics::IcpSegmentKind;
using dynamics::PhaseKind;
using dynamics::Side;

struct PlanInversion::Accumulator {
  std::size_t first = 0;
  std::size_t count = 0;
  Eigen::VectorXd& gamma;
  Eigen::Vector2d& b;
  const std::vector<Eigen::Vector2d>& steps_xy;
};

namespace {

// Last step before step `before` that placed foot `side` (-1: the initial foot).
int last_placement(const dynamics::FootstepPlan& plan, Side side, std::size_t before) {
  for (std::size_t k = before; k-- > 0;) {
    if (plan.steps[k].side == side) return static_cast<int>(k);
  }
  return -1;
}

Eigen::Vector2d foot_xy(const dynamics::FootstepPlan& plan, Side side, int owner) {
  if (owner >= 0) return plan.steps[static_cast<std::size_t>(owner)].position.head<2>();
  return (side == Side::left ? plan.initial_left : plan.initial_right).position.head<2>();
}

// Cubic Hermite basis at s = tau / T (3.6: the rows of C_xi applied to [p0, v0, p1, v1]).
struct Hermite {
  double p0, v0, p1, v1;
};
Hermite hermite(double tau, double T) {
  const double s = tau / T;
  const double s2 = s * s, s3 = s2 * s;
  return {2.0 * s3 - 3.0 * s2 + 1.0, (s3 - 2.0 * s2 + s) * T, -2.0 * s3 + 3.0 * s2, (s3 - s2) * T};
}

}  // namespace

PlanInversion::PlanInversion(const dynamics::FootstepPlan& plan,
                             const dynamics::IcpPlanner& planner) {
  plan.validate();
  const std::size_t n = plan.steps.size();
  if (planner.step_count() != n || planner.corners().size() != 2 * n + 1) {
    throw std::invalid_argument("PlanInversion: expected a planner built on the plan (" +
                                std::to_string(n) + " steps), got " +
                                std::to_string(planner.step_count()) + " steps");
  }
  omega_ = planner.settings().omega;
  initial_dcm_ = planner.initial_dcm();
  segments_ = planner.segments();
  steps_xy_.resize(n);
  for (std::size_t i = 0; i < n; ++i) steps_xy_[i] = plan.steps[i].position.head<2>();

  hold_start_.resize(2 * n + 1);
  sources_.resize(2 * n + 1);
  for (std::size_t j = 0; j <= 2 * n; ++j) hold_start_[j] = planner.corners()[j].time;
  // Holds 2i and 2i+1 are the heel and toe CMPs of the stance foot of step i (3.15: each CMP is
  // its foot's position plus a constant offset for a fixed yaw).
  for (std::size_t i = 0; i < n; ++i) {
    const Side stance = dynamics::opposite(plan.steps[i].side);
    const int owner = last_placement(plan, stance, i);
    const Eigen::Vector2d foot = foot_xy(plan, stance, owner);
    for (std::size_t j : {2 * i, 2 * i + 1}) {
      Source& s = sources_[j];
      s.owners[0] = owner;
      s.owner_weight[0] = 1.0;
      s.fixed = planner.corners()[j].cmp_after - (owner >= 0 ? foot : Eigen::Vector2d::Zero());
    }
  }
  // The final rest is the midpoint of the final feet (plus the sole-centre offsets).
  Source& f = sources_[2 * n];
  f.fixed = planner.final_dcm();
  const Side sides[2] = {Side::left, Side::right};
  for (int k = 0; k < 2; ++k) {
    const int owner = last_placement(plan, sides[k], n);
    f.owners[k] = owner;
    f.owner_weight[k] = 0.5;
    if (owner >= 0) f.fixed -= 0.5 * foot_xy(plan, sides[k], owner);
  }
}

void PlanInversion::add_source(std::size_t s, double w, Accumulator& acc) const {
  const Source& src = sources_[s];
  acc.b += w * src.fixed;
  for (int k = 0; k < 2; ++k) {
    const int owner = src.owners[k];
    if (owner < 0 || src.owner_weight[k] == 0.0) continue;
    const double wk = w * src.owner_weight[k];
    const auto o = static_cast<std::size_t>(owner);
    if (o >= acc.first && o < acc.first + acc.count) {
      acc.gamma[static_cast<Eigen::Index>(o - acc.first)] += wk;
    } else {
      acc.b += wk * acc.steps_xy[o];
    }
  }
}

// Algorithm 1 / eq. 3.14 for corner j: ξ_j = Σ_{k≥j} [Π_{l=j}^{k-1} e_l] (1 - e_k) r_k + γ_f ξ_f
// with e_l = exp(-ω T_l) over the hold durations T_l.
void PlanInversion::add_corner(std::size_t j, double w, Accumulator& acc) const {
  const std::size_t final_index = hold_start_.size() - 1;
  double decay = 1.0;  // Π e_l so far
  for (std::size_t k = j; k < final_index; ++k) {
    const double e = std::exp(-omega_ * (hold_start_[k + 1] - hold_start_[k]));
    add_source(k, w * decay * (1.0 - e), acc);
    decay *= e;
  }
  add_source(final_index, w * decay, acc);  // γ_f
}

// w_pos · ξ(t) + w_vel · ξ̇(t) on the exponential of hold j (4.3): ξ = r + e (ξ_j - r),
// ξ̇ = ω e (ξ_j - r), e = exp(ω (t - t_j)).
void PlanInversion::add_on_hold(std::size_t j, double t, double w_pos, double w_vel,
                                Accumulator& acc) const {
  if (j + 1 == hold_start_.size()) {  // the final rest: ξ = ξ_f, ξ̇ = 0
    add_source(j, w_pos, acc);
    return;
  }
  const double e = std::exp(omega_ * (t - hold_start_[j]));
  const double on_corner = w_pos * e + w_vel * omega_ * e;
  add_source(j, w_pos - on_corner, acc);
  add_corner(j, on_corner, acc);
}

void PlanInversion::map(double t, std::size_t first_step, std::size_t count,
                        StepAdjustmentMap& out) const {
  const std::size_t n = steps_xy_.size();
  if (first_step + count > n) {
    throw std::invalid_argument("PlanInversion::map: expected first_step + count <= " +
                                std::to_string(n) + ", got " + std::to_string(first_step + count));
  }
  if (!std::isfinite(t)) throw std::invalid_argument("PlanInversion::map: expected finite t");
  out.gamma.resize(static_cast<Eigen::Index>(count));
  out.gamma.setZero();
  out.b.setZero();
  Accumulator acc{first_step, count, out.gamma, out.b, steps_xy_};
  if (t < 0.0) {
    out.b = initial_dcm_;
    return;
  }
  // Same segment choice as the planner: the first segment ending after t.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double v, const IcpSegment& s) { return v < s.t_end; });
  const IcpSegment& seg = it == segments_.end() ? segments_.back() : *it;
  const double tau = std::max(0.0, t - seg.t_begin);
  const std::size_t i = seg.step_index;
  if (seg.kind == IcpSegmentKind::hold) {
    add_source(2 * n, 1.0, acc);
    return;
  }
  if (seg.kind == IcpSegmentKind::exponential) {
    const std::size_t j = seg.t_begin < hold_start_[2 * i + 1] ? 2 * i : 2 * i + 1;
    add_on_hold(j, t, 1.0, 0.0, acc);
    return;
  }
  // Cubic: boundary values from the neighbouring holds (3.17), weighted by C_ξ(t) (3.6).
  const double T = seg.t_end - seg.t_begin;
  const Hermite h = hermite(tau, T);
  std::size_t begin_hold = 0, end_hold = 0;
  bool begin_from_rest = false;
  if (seg.phase == PhaseKind::swing) {  // heel-to-toe blend
    begin_hold = 2 * i;
    end_hold = 2 * i + 1;
  } else {  // transfer of step i, or the final transfer (i = n, ending at rest)
    begin_from_rest = i == 0;
    if (!begin_from_rest) begin_hold = 2 * i - 1;
    end_hold = 2 * i;
  }
  if (begin_from_rest) {
    out.b += h.p0 * initial_dcm_;  // at rest: zero initial velocity
  } else {
    add_on_hold(begin_hold, seg.t_begin, h.p0, h.v0, acc);
  }
  add_on_hold(end_hold, seg.t_end, h.p1, h.v1, acc);
}

StepAdjustmentMap PlanInversion::map(double t, std::size_t first_step, std::size_t count) const {
  StepAdjustmentMap out;
  map(t, first_step, count, out);
  return out;
}

}  // namespace fmpc::wbc
