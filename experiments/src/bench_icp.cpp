/// @file bench_icp.cpp
/// `fmpc bench icp [--json OUT]`: time per control tick of the chapter 3 ICP feedback variants
/// (wbc/feedback_qp.hpp with the simple or plan-inversion step adjustment, with and without
/// angular momentum, slack and the dynamics-based swing speed-up), the QP alone and the whole
/// tick, replaying a deterministic walk with a perturbed ICP; our interior point (miqp::Ipm) and
/// Ipopt solve the same QPs in-process as peers.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <sstream>
#include <vector>

#include "fmpc/dynamics/capturability.hpp"
#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/experiments/args.hpp"
#include "fmpc/experiments/commands.hpp"
#include "fmpc/experiments/json_util.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/reachability/polygon.hpp"
#include "fmpc/reachability/support.hpp"
#include "fmpc/wbc/feedback_input.hpp"
#include "fmpc/wbc/feedback_qp.hpp"
#include "fmpc/wbc/plan_inversion.hpp"
#include "fmpc/wbc/simple_adjustment.hpp"
#include "fmpc/wbc/swing_descent.hpp"

namespace fmpc::experiments {
namespace {

namespace fd = fmpc::dynamics;
namespace rc = fmpc::reachability;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

const char* kBenchIcpUsage =
    "usage: fmpc bench icp [--json OUT] [--reps N] [--peer-every K] [--peers LIST]\n"
    "Times one control tick of each ICP feedback variant (dissertation 3.4) on a deterministic\n"
    "replay: the Atlas-like robot walking 8 steps of 0.3 m (0.7 s swing, 0.25 s transfer) at\n"
    "250 Hz with the measured ICP pushed off the reference in every swing (0.04-0.14 m, a new\n"
    "direction each step, decaying over 0.3 s). Per variant: the QP alone (IcpFeedbackQp::solve:\n"
    "build and active-set solve, warm-started) and the whole tick (support and reach rows on a\n"
    "contact change, reference evaluation, step-adjustment multipliers, QP, speed-up: the\n"
    "closed form 3.10-3.13, or for simple_descent one gradient-descent iteration 3.47-3.51 on\n"
    "the QP cost re-timed by gamma(T), each cost a second QP solve), median\n"
    "and 99th percentile over all ticks of all repetitions. Every K-th tick's QP is also solved\n"
    "by our interior point (setup + solve) and Ipopt; their medians, the ratio to ours and the\n"
    "largest difference in x are reported. Targets (issue 6): QP <= 3 us, tick <= 10 us median\n"
    "for the simple variant.\n";

Args bench_icp_args() {
  Args a;
  a.option("json", true, "write the results as JSON to this file")
      .option("reps", true, "repetitions of the replay for our timings (default 20)")
      .option("peer-every", true, "solve every K-th tick with the peers (default 10)")
      .option("peers", true, "comma list of peers: ipm, ipopt (default both; 'none' for none)")
      .option("help", false, "show this help");
  return a;
}

struct Variant {
  std::string name;
  wbc::StepAdjustmentModel model = wbc::StepAdjustmentModel::simple;
  int num_steps = 1;
  bool slack = true;
  bool angular = true;
  bool speed_up = false;
  bool step_adjustment = true;
  bool descent = false;  ///< optimization-based speed-up (3.47-3.51), one iteration per tick
};

std::vector<Variant> variants() {
  using M = wbc::StepAdjustmentModel;
  return {
      {"simple", M::simple, 1, true, true, false, true},
      {"simple_no_slack", M::simple, 1, false, true, false, true},
      {"simple_no_angular", M::simple, 1, true, false, false, true},
      {"simple_speed_up", M::simple, 1, true, true, true, true},
      {"simple_descent", M::simple, 1, true, true, false, true, true},
      {"feedback_only", M::simple, 1, true, false, false, false},
      {"plan_inversion", M::plan_inversion, 2, true, true, false, true},
      {"plan_inversion_no_slack", M::plan_inversion, 2, false, true, false, true},
      {"plan_inversion_no_angular", M::plan_inversion, 2, true, false, false, true},
      {"plan_inversion_speed_up", M::plan_inversion, 2, true, true, true, true},
  };
}

// Support polygons of one timeline phase: CoP polygon (shrunk) and CMP polygon (expanded).
struct PhaseRows {
  double t_begin = 0.0, t_end = 0.0;
  fd::PhaseKind kind = fd::PhaseKind::transfer;
  std::size_t step = 0;
  Eigen::MatrixX2d cop_A, cmp_A;
  Eigen::VectorXd cop_b, cmp_b;
};

rc::FootContact contact(const fd::RobotDescription& r, fd::Side side, const fd::FootPose& pose) {
  rc::FootContact c;
  c.pose.position = pose.position.head<2>();
  c.pose.yaw = pose.yaw;
  c.shape = side == fd::Side::left
                ? rc::FootShape{r.sole_x_min, r.sole_x_max, r.sole_y_min, r.sole_y_max}
                : rc::FootShape{r.sole_x_min, r.sole_x_max, -r.sole_y_max, -r.sole_y_min};
  return c;
}

std::vector<PhaseRows> phase_rows(const fd::FootstepPlan& plan, const fd::IcpPlanner& planner,
                                  const fd::RobotDescription& robot, double cmp_margin) {
  std::vector<PhaseRows> out;
  for (const fd::Phase& ph : fd::timeline(plan)) {
    std::vector<rc::FootContact> contacts;
    const std::size_t i = ph.step_index;
    if (ph.kind == fd::PhaseKind::swing) {
      contacts.push_back(contact(robot, ph.stance_side, ph.stance));
    } else {
      for (fd::Side s : {fd::Side::left, fd::Side::right})
        contacts.push_back(contact(robot, s, plan.foot_before(s, i)));
    }
    const rc::ConvexPolygon support = rc::support_polygon(contacts);
    const rc::ConvexPolygon cop = support.shrink(0.005);
    const rc::ConvexPolygon cmp = support.expand(cmp_margin);
    PhaseRows r;
    // The planner's own phase boundaries (equal to the timeline's).
    r.t_begin =
        ph.kind == fd::PhaseKind::swing ? planner.swing_start(i) : planner.transfer_start(i);
    r.t_end = ph.t_end;
    r.kind = ph.kind;
    r.step = i;
    r.cop_A = cop.A();
    r.cop_b = cop.b();
    r.cmp_A = cmp.A();
    r.cmp_b = cmp.b();
    out.push_back(std::move(r));
  }
  return out;
}

// Reach rectangle (3.46) of step i from its stance foot, in the world.
rc::ConvexPolygon reach(const fd::RobotDescription& r, const fd::FootstepPlan& plan,
                        std::size_t i) {
  const fd::Side side = plan.steps[i].side;
  const fd::FootPose stance = plan.foot_before(fd::opposite(side), i);
  const rc::ConvexPolygon box =
      side == fd::Side::left
          ? rc::ConvexPolygon::rectangle(r.reach_x_min, r.reach_x_max, r.reach_y_min, r.reach_y_max)
          : rc::ConvexPolygon::rectangle(r.reach_x_min, r.reach_x_max, -r.reach_y_max,
                                         -r.reach_y_min);
  return box.transformed(stance.position.head<2>(), stance.yaw);
}

struct Tick {
  double t = 0.0;
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();
};

// The measured ICP: the reference plus a push-like error in every swing (a new direction and
// size each step, decaying with 0.3 s) and a small ripple; deterministic.
std::vector<Tick> replay(const fd::IcpPlanner& planner, double dt, double t_end) {
  std::vector<Tick> ticks;
  const std::size_t n = planner.step_count();
  for (int k = 0;; ++k) {
    const double t = k * dt;
    if (t >= t_end) break;
    Eigen::Vector2d e(0.004 * std::sin(23.0 * t), 0.003 * std::cos(17.0 * t));
    for (std::size_t i = 0; i < n; ++i) {
      const double tp = planner.swing_start(i) + 0.35 * planner.step_durations(i).swing();
      if (t < tp) continue;
      const double angle = 2.0 * std::numbers::pi * static_cast<double>(i) / 5.0 + 0.3;
      const double size = 0.04 + 0.10 * static_cast<double>((3 * i) % 5) / 4.0;
      e += size * std::exp(-(t - tp) / 0.3) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
    ticks.push_back({t, planner.sample(t).dcm + e});
  }
  return ticks;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// One variant's controller: everything a tick needs, set up once.
class TickRunner {
 public:
  TickRunner(const Variant& v, const fd::FootstepPlan& plan, const fd::IcpPlanner& planner,
             const wbc::PlanInversion& inversion, const fd::RobotDescription& robot)
      : v_(v),
        plan_(plan),
        planner_(planner),
        inversion_(inversion),
        qp_(settings(v)),
        probe_(settings(v)),
        descent_(descent_settings()) {
    const double margin = v.model == wbc::StepAdjustmentModel::plan_inversion
                              ? robot.cmp_margin_plan_inversion
                              : robot.cmp_margin;
    phases_ = phase_rows(plan, planner, robot, margin);
    for (std::size_t i = 0; i < plan.steps.size(); ++i) {
      const rc::ConvexPolygon r = reach(robot, plan, i);
      reach_A_.push_back(r.A());
      reach_b_.push_back(r.b());
    }
    min_swing_ = kMinSwing;
    in_.gamma.resize(v.num_steps);
    in_.nominal_steps.resize(v.num_steps, 2);
    scratch_.gamma.resize(v.num_steps);
  }

  static constexpr double kMinSwing = 0.6;  // minimum swing after a speed-up [s] (issue 6)

  static wbc::SwingDescentSettings descent_settings() {
    wbc::SwingDescentSettings d;
    d.gain = 0.02;
    d.min_time = kMinSwing;
    d.max_time = 1.4;
    d.iterations_per_tick = 1;
    return d;
  }

  static wbc::FeedbackQpSettings settings(const Variant& v) {
    wbc::FeedbackQpSettings s;
    s.num_steps = v.num_steps;
    s.use_slack = v.slack;
    s.angular_momentum = v.angular;
    s.step_adjustment = v.step_adjustment;
    return s;
  }

  void reset() {
    qp_.reset();
    probe_.reset();
    phase_ = static_cast<std::size_t>(-1);
    step_ = static_cast<std::size_t>(-1);
    speed_up_sum_ = 0.0;
    speed_up_ticks_ = 0;
  }

  // The whole tick; `qp_seconds` receives the time of the QP alone.
  const wbc::FeedbackOutput& tick(const Tick& k, double& qp_seconds) {
    // Contact change: new support rows (3.44, 3.45).
    std::size_t ph = phase_ == static_cast<std::size_t>(-1) ? 0 : phase_;
    while (ph + 1 < phases_.size() && k.t >= phases_[ph + 1].t_begin) ++ph;
    if (ph != phase_) {
      const PhaseRows& r = phases_[ph];
      qp_.set_support(r.cop_A, r.cop_b, r.cmp_A, r.cmp_b);
      if (v_.descent) probe_.set_support(r.cop_A, r.cop_b, r.cmp_A, r.cmp_b);
      if (v_.descent && r.kind == fd::PhaseKind::swing)
        descent_.start(planner_.step_durations(r.step).swing());
      phase_ = ph;
    }
    const std::size_t i = wbc::upcoming_step(planner_, k.t);
    if (i != step_) {  // new upcoming steps: their reach rows (3.46)
      for (int j = 0; j < v_.num_steps; ++j)
        qp_.set_step_region(j, reach_A_[i + j], reach_b_[i + j]);
      if (v_.descent) probe_.set_step_region(0, reach_A_[i], reach_b_[i]);
      step_ = i;
    }
    // Reference and step-adjustment multipliers (3.19 or 3.28).
    if (v_.model == wbc::StepAdjustmentModel::simple) {
      wbc::simple_input(planner_, inversion_.step_position(i), k.t, 1.0, k.dcm, in_);
    } else {
      wbc::plan_inversion_input(inversion_, planner_, k.t, i,
                                static_cast<std::size_t>(v_.num_steps), k.dcm, scratch_, in_);
    }
    const auto q0 = Clock::now();
    const wbc::FeedbackOutput& out = qp_.solve(in_);
    qp_seconds = seconds(q0, Clock::now());
    // Dynamics-based swing speed-up (3.10-3.13, ERRATA) during a swing.
    if (v_.speed_up && phases_[phase_].kind == fd::PhaseKind::swing) {
      const double ts = planner_.swing_start(i);
      const double T = planner_.step_durations(i).swing();
      const fd::IcpSample ref = planner_.sample(k.t);
      const fd::SwingSpeedUp su =
          fd::swing_speed_up(k.dcm, ref.dcm, planner_.sample(ts + T).dcm, ref.cmp,
                             planner_.settings().omega, k.t - ts, T, min_swing_);
      speed_up_sum_ += su.time_advance;
      ++speed_up_ticks_;
    }
    // Optimization-based speed-up (3.47-3.51): one descent iteration on J(T) = the feedback
    // QP's optimum with the simple adjustment re-timed to swing time T (the reference ICP and γ
    // recursed back from the constant-CMP corner, 3.22-3.29), plus R_t (T − T_desired)².
    if (v_.descent && phases_[phase_].kind == fd::PhaseKind::swing) {
      const double ts = planner_.swing_start(i);
      const double T_desired = planner_.step_durations(i).swing();
      wbc::SimpleAdjustmentInput si;
      si.omega = planner_.settings().omega;
      si.next_transfer = i + 1 < planner_.step_count()
                             ? planner_.step_durations(i + 1).initial_transfer
                             : planner_.final_transfer_durations()[0];
      si.transfer_split = 1.0;
      si.remaining_swing = std::max(0.0, ts + T_desired - k.t);
      const Eigen::Vector2d corner = wbc::predicted_corner_icp(
          si, in_.b + in_.gamma[0] * in_.nominal_steps.row(0).transpose(), in_.cmp_ref);
      probe_in_ = in_;
      const auto cost = [&](double T) {
        si.remaining_swing = std::max(0.0, ts + T - k.t);
        const double gamma = wbc::simple_step_multiplier(si);
        const Eigen::Vector2d ref = in_.cmp_ref + gamma * (corner - in_.cmp_ref);
        probe_in_.gamma[0] = gamma;
        probe_in_.b = ref - gamma * in_.nominal_steps.row(0).transpose();
        const wbc::FeedbackOutput& o = probe_.solve(probe_in_);
        const double J = o.status == miqp::Status::solved ? o.objective : 1e9;
        return J + 0.5 * (T - T_desired) * (T - T_desired);
      };
      descent_.iterate(cost);
      speed_up_sum_ += T_desired - descent_.time();
      ++speed_up_ticks_;
    }
    return out;
  }

  wbc::IcpFeedbackQp& qp() { return qp_; }
  /// Mean swing shortening [s] over the swing ticks since the last reset.
  double mean_speed_up() const {
    return speed_up_ticks_ > 0 ? speed_up_sum_ / speed_up_ticks_ : 0.0;
  }

 private:
  Variant v_;
  const fd::FootstepPlan& plan_;
  const fd::IcpPlanner& planner_;
  const wbc::PlanInversion& inversion_;
  wbc::IcpFeedbackQp qp_;
  wbc::IcpFeedbackQp probe_;  // candidate swing times of the descent (keeps qp_'s warm start)
  wbc::SwingTimeDescent descent_;
  wbc::FeedbackInput probe_in_;
  std::vector<PhaseRows> phases_;
  std::vector<Eigen::MatrixX2d> reach_A_;
  std::vector<Eigen::VectorXd> reach_b_;
  wbc::FeedbackInput in_;
  wbc::StepAdjustmentMap scratch_;
  std::size_t phase_ = static_cast<std::size_t>(-1);
  std::size_t step_ = static_cast<std::size_t>(-1);
  double min_swing_ = 0.0;
  double speed_up_sum_ = 0.0;
  int speed_up_ticks_ = 0;
};

struct PeerStats {
  std::vector<double> times;
  int solved = 0;
  double max_dx = 0.0;
};

}  // namespace

int cmd_bench_icp(const CommandArgs& argv, std::ostream& out, std::ostream& err) {
  Args args = bench_icp_args();
  if (wants_help(argv)) {
    out << kBenchIcpUsage << "options:\n" << args.describe();
    return 0;
  }
  args.parse(argv);
  if (!args.positional().empty())
    throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  const int reps = args.get_int("reps", 20);
  if (reps < 1) throw UsageError("--reps: expected >= 1, got " + args.get("reps", ""));
  const int every = args.get_int("peer-every", 10);
  if (every < 1) throw UsageError("--peer-every: expected >= 1, got " + args.get("peer-every", ""));
  bool use_ipm = true, use_ipopt = true;
  if (args.has("peers")) {
    use_ipm = use_ipopt = false;
    std::stringstream ss(args.get("peers", ""));
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (item == "ipm") {
        use_ipm = true;
      } else if (item == "ipopt") {
        use_ipopt = true;
      } else if (item != "none") {
        throw UsageError("--peers: expected ipm, ipopt or none, got '" + item + "'");
      }
    }
  }

  const fd::RobotDescription robot = fd::atlas_like();
  fd::GaitTiming gait;
  gait.swing_time = 0.7;
  gait.transfer_time = 0.25;
  gait.final_transfer_time = 0.25;
  const fd::FootstepPlan plan = fd::straight_walking(8, 0.3, 0.25, gait);
  const fd::IcpPlanner planner(plan, fd::IcpPlannerSettings::for_robot(robot));
  const wbc::PlanInversion inversion(plan, planner);
  const double dt = 0.004;  // 250 Hz, the dissertation's control rate on Atlas
  // Up to the last touchdown but one, so that two upcoming steps always exist.
  const std::vector<Tick> ticks =
      replay(planner, dt, planner.transfer_start(plan.steps.size() - 1));

  json results = json::array();
  out << "bench icp: " << ticks.size() << " ticks x " << reps
      << " repetitions per variant; peers every " << every << " ticks\n";
  out << std::left << std::setw(27) << "variant" << std::right << std::setw(9) << "qp_med"
      << std::setw(9) << "qp_p99" << std::setw(9) << "tick_med" << std::setw(9) << "tick_p99"
      << std::setw(8) << "solved" << std::setw(9) << "ipm_med" << std::setw(8) << "ratio"
      << std::setw(10) << "ipopt_med" << std::setw(8) << "ratio" << std::setw(10) << "max_dx"
      << "   (times in us)\n";
  for (const Variant& v : variants()) {
    TickRunner runner(v, plan, planner, inversion, robot);
    std::vector<double> qp_times, tick_times;
    qp_times.reserve(ticks.size() * static_cast<std::size_t>(reps));
    tick_times.reserve(ticks.size() * static_cast<std::size_t>(reps));
    int solved = 0, active = 0;
    long iterations = 0;
    double mean_speed_up = 0.0;
    for (int r = -1; r < reps; ++r) {  // r = -1: warm-up, not recorded
      runner.reset();
      for (const Tick& k : ticks) {
        double qp_s = 0.0;
        const auto t0 = Clock::now();
        const wbc::FeedbackOutput& o = runner.tick(k, qp_s);
        const double tick_s = seconds(t0, Clock::now());
        if (r < 0) continue;
        qp_times.push_back(qp_s);
        tick_times.push_back(tick_s);
        if (r == 0) {
          solved += o.status == miqp::Status::solved;
          iterations += o.iterations;
          active += runner.qp().raw_result().active_set.inequalities.empty() ? 0 : 1;
        }
      }
      if (r == 0) mean_speed_up = runner.mean_speed_up();
    }
    // Peers on the same QPs.
    PeerStats ipm, ipopt;
    if (use_ipm || use_ipopt) {
      runner.reset();
      miqp::Ipm solver;
      for (std::size_t k = 0; k < ticks.size(); ++k) {
        double qp_s = 0.0;
        const wbc::FeedbackOutput& o = runner.tick(ticks[k], qp_s);
        if (k % static_cast<std::size_t>(every) != 0 || o.status != miqp::Status::solved) continue;
        const miqp::Problem p = runner.qp().problem();
        const Eigen::VectorXd& x = runner.qp().raw_result().x;
        if (use_ipm) {
          const auto t0 = Clock::now();
          solver.setup(p);
          const miqp::Result& res = solver.solve();
          ipm.times.push_back(seconds(t0, Clock::now()));
          if (res.status == miqp::Status::solved) {
            ++ipm.solved;
            ipm.max_dx = std::max(ipm.max_dx, (res.x - x).cwiseAbs().maxCoeff());
          }
        }
        if (use_ipopt) {
          const auto t0 = Clock::now();
          const miqp::Result res = miqp::solve_ipopt(p);
          ipopt.times.push_back(seconds(t0, Clock::now()));
          if (res.status == miqp::Status::solved) {
            ++ipopt.solved;
            ipopt.max_dx = std::max(ipopt.max_dx, (res.x - x).cwiseAbs().maxCoeff());
          }
        }
      }
    }
    const double qp_med = percentile(qp_times, 0.5);
    const double tick_med = percentile(tick_times, 0.5);
    const double ipm_med = percentile(ipm.times, 0.5);
    const double ipopt_med = percentile(ipopt.times, 0.5);
    json j;
    j["variant"] = v.name;
    j["model"] = wbc::to_string(v.model);
    j["adjusted_steps"] = v.num_steps;
    j["slack"] = v.slack;
    j["angular_momentum"] = v.angular;
    j["speed_up"] = v.speed_up ? "dynamics" : (v.descent ? "descent" : "none");
    j["mean_swing_shortening_s"] = mean_speed_up;
    j["step_adjustment"] = v.step_adjustment;
    j["ticks"] = ticks.size();
    j["repetitions"] = reps;
    j["qp_median_s"] = qp_med;
    j["qp_p99_s"] = percentile(qp_times, 0.99);
    j["tick_median_s"] = tick_med;
    j["tick_p99_s"] = percentile(tick_times, 0.99);
    j["solved_ticks"] = solved;
    j["ticks_with_active_inequalities"] = active;
    j["mean_active_set_changes"] =
        static_cast<double>(iterations) / static_cast<double>(ticks.size());
    j["peer_ticks"] = std::max(ipm.times.size(), ipopt.times.size());
    j["ipm_median_s"] = json_number(ipm_med);
    j["ipm_ratio"] = json_number(ipm_med / qp_med);
    j["ipm_solved"] = ipm.solved;
    j["ipm_max_abs_dx"] = ipm.max_dx;
    j["ipopt_median_s"] = json_number(ipopt_med);
    j["ipopt_ratio"] = json_number(ipopt_med / qp_med);
    j["ipopt_solved"] = ipopt.solved;
    j["ipopt_max_abs_dx"] = ipopt.max_dx;
    results.push_back(j);
    const auto us = [](double s) {
      std::ostringstream o;
      if (std::isfinite(s)) {
        o << std::fixed << std::setprecision(s < 1e-4 ? 2 : 0) << 1e6 * s;
      } else {
        o << "-";
      }
      return o.str();
    };
    const auto ratio = [](double a, double b) {
      std::ostringstream o;
      if (std::isfinite(a / b)) {
        o << std::fixed << std::setprecision(0) << a / b << "x";
      } else {
        o << "-";
      }
      return o.str();
    };
    std::ostringstream dx;
    dx << std::scientific << std::setprecision(1) << std::max(ipm.max_dx, ipopt.max_dx);
    out << std::left << std::setw(27) << v.name << std::right << std::setw(9) << us(qp_med)
        << std::setw(9) << us(j["qp_p99_s"].get<double>()) << std::setw(9) << us(tick_med)
        << std::setw(9) << us(j["tick_p99_s"].get<double>()) << std::setw(8)
        << (std::to_string(solved * 100 / static_cast<int>(ticks.size())) + "%") << std::setw(9)
        << us(ipm_med) << std::setw(8) << ratio(ipm_med, qp_med) << std::setw(10) << us(ipopt_med)
        << std::setw(8) << ratio(ipopt_med, qp_med) << std::setw(10) << dx.str() << "\n";
  }
  if (args.has("json")) {
    json doc;
    doc["scenario"] = {{"robot", robot.name},
                       {"steps", plan.steps.size()},
                       {"step_length_m", 0.3},
                       {"swing_s", gait.swing_time},
                       {"transfer_s", gait.transfer_time},
                       {"control_dt_s", dt},
                       {"ticks", ticks.size()},
                       {"repetitions", reps},
                       {"peer_every", every}};
    doc["targets"] = {{"simple_qp_median_s", 3e-6}, {"simple_tick_median_s", 10e-6}};
    doc["results"] = results;
    std::ofstream f(args.get("json", ""));
    if (!f) {
      err << "fmpc bench icp: cannot write " << args.get("json", "") << "\n";
      return 2;
    }
    f << doc.dump(2) << "\n";
  }
  return 0;
}

}  // namespace fmpc::experiments
