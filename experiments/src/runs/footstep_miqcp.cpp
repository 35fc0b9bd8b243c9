/// @file footstep_miqcp.cpp
/// Footstep-shaped MIQCP instances (dissertation chapter 2: reach 2.28-2.29, piecewise sin/cos
/// 2.32-2.34) and their reference optima by enumeration of the segment choices.

#include "fmpc/experiments/footstep_miqcp.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <ostream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "fmpc/dynamics/robot.hpp"
#include "fmpc/miqp/cbf_writer.hpp"
#include "fmpc/miqp/fix_variables.hpp"
#include "fmpc/reachability/constraints.hpp"
#include "fmpc/reachability/piecewise_trig.hpp"
#include "fmpc/reachability/polygon.hpp"

namespace fmpc::experiments {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct StepVars {
  int px, py, theta, c = -1, s = -1, first_binary = -1;
};

// One weighted residual √(2w) (x_var − ref) of the cost Σ w (x_var − ref)².
struct Residual {
  int var;
  double scale;  // √(2w)
  double ref;
};

// The problem with its quadratic objective replaced by the epigraph of the residuals
// themselves: residual variables w_i = scale_i (x_i − ref_i) (zero-cone rows) and min τ over
// (x, w, τ) with ½‖w‖² ≤ τ, the second-order cone ‖(w, τ − ½)‖ ≤ τ + ½. No linear part or
// constant cancels against τ (the expanded epigraph of miqp::epigraph_form carries −2 w ref x
// and w ref², large where the targets are far from the origin), and a solver that turns the
// cone back into a quadratic objective gets ½‖w‖², which has none either. w follows x, τ last.
miqp::Problem residual_epigraph(const miqp::Problem& qp, const std::vector<Residual>& res) {
  const int n = qp.num_vars();
  const int m = qp.num_rows();
  const int d = static_cast<int>(res.size());
  const int tau = n + d;
  miqp::Problem e = qp;
  e.P.resize(n + d + 1, n + d + 1);
  e.P.setZero();
  e.q = Eigen::VectorXd::Zero(n + d + 1);
  e.q[tau] = 1.0;
  e.r = 0.0;
  if (e.lb.size() == n) {
    e.lb.conservativeResize(n + d + 1);
    e.ub.conservativeResize(n + d + 1);
    e.lb.tail(d + 1).setConstant(-kInf);
    e.ub.tail(d + 1).setConstant(kInf);
  }
  std::vector<miqp::Triplet> t;
  for (int col = 0; col < qp.A.outerSize(); ++col)
    for (miqp::SparseMatrix::InnerIterator it(qp.A, col); it; ++it)
      t.emplace_back(static_cast<int>(it.row()), col, it.value());
  e.b.conservativeResize(m + d + d + 2);
  // Zero rows w_i − scale_i x_i = −scale_i ref_i.
  for (int i = 0; i < d; ++i) {
    t.emplace_back(m + i, n + i, 1.0);
    t.emplace_back(m + i, res[i].var, -res[i].scale);
    e.b[m + i] = -res[i].scale * res[i].ref;
  }
  // Cone rows (t, u) = b − A x: t = τ + ½, u = (w, τ − ½).
  const int c0 = m + d;
  t.emplace_back(c0, tau, -1.0);
  e.b[c0] = 0.5;
  for (int i = 0; i < d; ++i) {
    t.emplace_back(c0 + 1 + i, n + i, -1.0);
    e.b[c0 + 1 + i] = 0.0;
  }
  t.emplace_back(c0 + 1 + d, tau, -1.0);
  e.b[c0 + 1 + d] = -0.5;
  e.A.resize(m + d + d + 2, n + d + 1);
  e.A.setFromTriplets(t.begin(), t.end());
  e.cones.push_back({miqp::ConeType::zero, d});
  e.cones.push_back({miqp::ConeType::second_order, d + 2});
  return e;
}

}  // namespace

void FootstepMiqcpSpec::validate() const {
  auto fail = [](const std::string& field, const std::string& expected, double got) {
    std::ostringstream os;
    os << "FootstepMiqcpSpec." << field << ": expected " << expected << ", got " << got;
    throw std::invalid_argument(os.str());
  };
  if (steps < 2 || steps > 5) fail("steps", "2..5", steps);
  if (segments < 1 || segments > 20) fail("segments", "1..20", segments);
  if (!(yaw_half_width > 0.0 && yaw_half_width < 1.5))
    fail("yaw_half_width", "a value in (0, 1.5) rad", yaw_half_width);
  limits.validate();
}

reachability::ReachLimits escher_reach_limits() {
  const dynamics::RobotDescription r = dynamics::escher_like();
  return {r.reach_x_min, r.reach_x_max, r.reach_y_min, r.reach_y_max};
}

FootstepMiqcp make_footstep_miqcp(const FootstepMiqcpSpec& spec, std::uint64_t seed,
                                  const std::string& name) {
  spec.validate();
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto uni = [&](double a, double b) { return a + (b - a) * U(gen); };
  const int N = spec.steps, L = spec.segments;

  // Layout: per step [px py θ (c s)], then the binaries of steps 1..N-1.
  std::vector<StepVars> v(N);
  int n = 0;
  for (int j = 0; j < N; ++j) {
    v[j].px = n++;
    v[j].py = n++;
    v[j].theta = n++;
    if (j + 1 < N) {
      v[j].c = n++;
      v[j].s = n++;
    }
  }
  for (int j = 0; j + 1 < N; ++j) {
    v[j].first_binary = n;
    n += 2 * L;
  }

  // Nominal walk from the right stance foot at the origin (yaw 0): step length, width and turn
  // rate drawn per instance; one step's target pushed beyond the forward reach.
  const double length = uni(0.15, 0.45);
  const double turn = uni(-0.25, 0.25);
  const double width = 0.5 * (spec.limits.y_min + spec.limits.y_max);
  // The pulled step is one whose reach depends on a variable rotation (j ≥ 1), its target
  // beyond the forward limit of the previous foot's frame.
  const int far_step = 1 + static_cast<int>(gen() % static_cast<std::uint64_t>(N - 1));
  const double push_forward = spec.limits.x_max + uni(0.05, 0.25) - length;
  const double push_lateral = uni(-0.1, 0.15);
  const double w_pos = uni(1.0, 5.0), w_yaw = uni(0.2, 1.0);
  std::vector<Eigen::Vector2d> target(N);
  std::vector<double> yaw(N);
  Eigen::Vector2d prev = Eigen::Vector2d::Zero();
  double prev_yaw = 0.0;
  for (int j = 0; j < N; ++j) {
    const double side = j % 2 == 0 ? 1.0 : -1.0;  // step 1 (j = 0) is a left step
    yaw[j] = prev_yaw + turn;
    Eigen::Vector2d d(length, side * width);
    if (j == far_step) d += Eigen::Vector2d(push_forward, side * push_lateral);
    target[j] = prev + reachability::rotation(prev_yaw) * d;
    prev = prev + reachability::rotation(prev_yaw) * Eigen::Vector2d(length, side * width);
    prev_yaw = yaw[j];
  }

  // Cost ½xᵀPx + qᵀx + r = Σ w_p ‖p_j − p̂_j‖² + w_θ (θ_j − θ̂_j)².
  std::vector<miqp::Triplet> pt;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  double r = 0.0;
  std::vector<Residual> residuals;
  auto track = [&](int var, double w, double ref) {
    pt.emplace_back(var, var, 2.0 * w);
    q[var] = -2.0 * w * ref;
    r += w * ref * ref;
    residuals.push_back({var, std::sqrt(2.0 * w), ref});
  };
  for (int j = 0; j < N; ++j) {
    track(v[j].px, w_pos, target[j].x());
    track(v[j].py, w_pos, target[j].y());
    track(v[j].theta, w_yaw, yaw[j]);
  }
  miqp::SparseMatrix P(n, n);
  P.setFromTriplets(pt.begin(), pt.end());

  miqp::ProblemBuilder b(n);
  b.set_objective(P, q, r);
  const reachability::TwoCircleReach left = reachability::two_circle_reach(spec.limits);
  const reachability::TwoCircleReach right = left.mirrored();
  Eigen::VectorXd lb = Eigen::VectorXd::Constant(n, -kInf);
  Eigen::VectorXd ub = Eigen::VectorXd::Constant(n, kInf);
  for (int j = 0; j < N; ++j) {
    const reachability::TwoCircleReach& reach = j % 2 == 0 ? left : right;
    const reachability::PositionRef next = reachability::PositionRef::variables(v[j].px, v[j].py);
    if (j == 0) {
      reachability::add_two_circle_reach(
          b, n, reach, reachability::PositionRef::constant(Eigen::Vector2d::Zero()),
          reachability::RotationRef::fixed(0.0), next);
    } else {
      reachability::add_two_circle_reach(
          b, n, reach, reachability::PositionRef::variables(v[j - 1].px, v[j - 1].py),
          reachability::RotationRef::variables(v[j - 1].c, v[j - 1].s), next);
    }
    lb[v[j].theta] = yaw[j] - spec.yaw_half_width;
    ub[v[j].theta] = yaw[j] + spec.yaw_half_width;
    if (j + 1 < N) {
      const auto pwl = reachability::PiecewiseSinCos::around(yaw[j], spec.yaw_half_width, L);
      reachability::VarIndex vi;
      vi.px = v[j].px;
      vi.py = v[j].py;
      vi.theta = v[j].theta;
      vi.c = v[j].c;
      vi.s = v[j].s;
      vi.first_binary = v[j].first_binary;
      reachability::add_piecewise_sin_cos(b, n, pwl, vi);  // separate S and C, marks integers
      reachability::set_binary_bounds(lb, ub, n, v[j].first_binary, 2 * L);
    }
  }
  b.set_bounds(lb, ub);

  FootstepMiqcp out;
  out.name = name;
  out.qp = b.build();
  out.qp.name = name;
  out.conic = residual_epigraph(out.qp, residuals);
  out.conic.name = name;
  out.steps = N;
  out.segments = L;
  for (int j = 0; j + 1 < N; ++j) out.first_binary.push_back(v[j].first_binary);
  return out;
}

bool solve_with_integers_fixed(const miqp::Problem& p, const Eigen::VectorXd& x_int,
                               const miqp::IpmSettings& settings, double& objective,
                               Eigen::VectorXd& x) {
  Eigen::VectorXd values(static_cast<Eigen::Index>(p.integer_vars.size()));
  for (std::size_t i = 0; i < p.integer_vars.size(); ++i)
    values[static_cast<Eigen::Index>(i)] = std::round(x_int[p.integer_vars[i]]);
  const miqp::FixedVariables fixed = miqp::fix_variables(p, p.integer_vars, values);
  x = fixed.fixed_x;
  if (!fixed.free_vars.empty()) {
    // Only a fully converged solve counts: an almost_solved point may violate a reach cone
    // whose multiplier is large (a step pulled out of reach) and so undercut the optimum.
    miqp::Result res = miqp::solve_ipm(fixed.problem, settings);
    if (res.status != miqp::Status::solved && res.status != miqp::Status::primal_infeasible) {
      miqp::IpmSettings again = settings;
      again.equilibrate = !settings.equilibrate;
      again.kkt = miqp::KktBackend::dense;
      again.max_iterations = 2 * settings.max_iterations;
      res = miqp::solve_ipm(fixed.problem, again);
    }
    if (res.status != miqp::Status::solved) return false;
    x = fixed.full_x(res.x);
  }
  if (p.constraint_violation(x).scaled > 1e-8) return false;
  objective = p.objective(x);
  return true;
}

EnumerationResult enumerate_segments(const FootstepMiqcp& inst, const miqp::Problem& problem) {
  EnumerationResult best;
  best.objective = kInf;
  const int k = static_cast<int>(inst.first_binary.size());
  const int L = inst.segments;
  long total = 1;
  for (int i = 0; i < k; ++i) total *= L;
  miqp::IpmSettings s;
  s.eps_abs = s.eps_rel = 1e-9;
  Eigen::VectorXd xint = Eigen::VectorXd::Zero(problem.num_vars()), x;
  for (long code = 0; code < total; ++code) {
    xint.setZero();
    long c = code;
    for (int i = 0; i < k; ++i) {
      const int l = static_cast<int>(c % L);
      c /= L;
      xint[inst.first_binary[i] + l] = 1.0;      // S_l
      xint[inst.first_binary[i] + L + l] = 1.0;  // C_l
    }
    ++best.assignments;
    double obj = 0.0;
    if (!solve_with_integers_fixed(problem, xint, s, obj, x)) continue;
    ++best.feasible;
    if (obj < best.objective) {
      best.objective = obj;
      best.x = x;
    }
  }
  return best;
}

std::vector<std::string> generate_footstep_suite(const FootstepGenOptions& o, std::ostream& log) {
  o.spec.validate();
  if (o.count < 1)
    throw std::invalid_argument("count: expected at least 1, got " + std::to_string(o.count));
  namespace fs = std::filesystem;
  fs::create_directories(o.out_dir);
  std::ostringstream csv;
  csv << "instance,variables,integers,constraints,sense,reference_objective,solvers_optimal,"
         "relative_spread,solvers,cblib_certified_objective,trusted,match_tolerance,steps,"
         "assignments,feasible_assignments\n";
  std::vector<std::string> names;
  std::seed_seq base{static_cast<std::uint32_t>(o.seed), static_cast<std::uint32_t>(o.seed >> 32),
                     static_cast<std::uint32_t>(o.spec.steps)};
  std::vector<std::uint32_t> seeds(static_cast<std::size_t>(o.count));
  base.generate(seeds.begin(), seeds.end());
  for (int i = 0; i < o.count; ++i) {
    std::ostringstream nm;
    nm << "footstep" << o.spec.steps << "_s" << o.seed << "_" << std::setw(3) << std::setfill('0')
       << i;
    const FootstepMiqcp inst =
        make_footstep_miqcp(o.spec, seeds[static_cast<std::size_t>(i)], nm.str());
    const std::string path = (fs::path(o.out_dir) / (inst.name + ".cbf")).string();
    miqp::write_cbf(inst.conic, path);
    // The reference is computed on the quadratic form (the file holds its epigraph form, the
    // same problem): its enumerated solves converge fully, where the epigraph's can stop at
    // almost_solved points that undercut the optimum (docs/miqp_bnb.md).
    const EnumerationResult ref = enumerate_segments(inst, inst.qp);
    std::ostringstream obj;
    if (std::isfinite(ref.objective)) obj << std::setprecision(12) << ref.objective;
    csv << inst.name << "," << inst.conic.num_vars() << "," << inst.conic.integer_vars.size() << ","
        << inst.conic.num_rows() << ",MIN," << obj.str() << ",1,0,enumeration_ipm,,"
        << (std::isfinite(ref.objective) ? "yes" : "no") << ",1e-05," << inst.steps << ","
        << ref.assignments << "," << ref.feasible << "\n";
    log << inst.name << ": " << inst.conic.num_vars() << " variables, "
        << inst.conic.integer_vars.size() << " binaries, optimum " << obj.str() << " ("
        << ref.feasible << "/" << ref.assignments << " segment choices feasible)\n";
    names.push_back(inst.name);
  }
  std::ofstream f(fs::path(o.out_dir) / "reference.csv");
  if (!f) throw std::runtime_error(o.out_dir + "/reference.csv: cannot write");
  f << csv.str();
  return names;
}

}  // namespace fmpc::experiments
