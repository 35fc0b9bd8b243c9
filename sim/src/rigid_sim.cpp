#include "fmpc/sim/rigid_sim.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::sim {
namespace {

using miqp::refuse;

void check_positive(double value, const std::string& field) {
  if (!(value > 0.0) || !std::isfinite(value))
    refuse(field, "a finite value > 0", std::to_string(value));
}

}  // namespace

std::string to_string(RigidIntegrator integrator) {
  switch (integrator) {
    case RigidIntegrator::cvode:
      return "cvode";
    case RigidIntegrator::semi_implicit:
      return "semi_implicit";
  }
  return "unknown";
}

std::string to_string(RigidSimStatus status) {
  switch (status) {
    case RigidSimStatus::running:
      return "running";
    case RigidSimStatus::fell:
      return "fell";
    case RigidSimStatus::diverged:
      return "diverged";
    case RigidSimStatus::integrator_failure:
      return "integrator_failure";
  }
  return "unknown";
}

WrenchPush WrenchPush::force_push(double start, double duration, double magnitude,
                                  const Eigen::Vector3d& direction) {
  const double norm = direction.norm();
  if (!(norm > 0.0) || !std::isfinite(norm))
    refuse("push.direction", "a finite non-zero vector", std::to_string(norm));
  if (!std::isfinite(magnitude)) refuse("push.magnitude", "a finite value", "NaN or infinity");
  WrenchPush p;
  p.start = start;
  p.duration = duration;
  p.force = magnitude * direction / norm;
  return p;
}

void RigidSimSettings::validate() const {
  check_positive(fixed_step, "fixed_step");
  check_positive(rel_tol, "rel_tol");
  check_positive(abs_tol, "abs_tol");
  if (!(initial_step >= 0.0) || !std::isfinite(initial_step))
    refuse("initial_step", "a finite value >= 0", std::to_string(initial_step));
  if (max_steps <= 0) refuse("max_steps", "a count > 0", std::to_string(max_steps));
  contact.validate();
  for (Eigen::Index i = 0; i < torque_limit.size(); ++i)
    check_positive(torque_limit[i], "torque_limit[" + std::to_string(i) + "]");
  check_positive(max_speed, "max_speed");
  if (std::isnan(fall_height)) refuse("fall_height", "a number", "NaN");
  check_positive(fall_tilt, "fall_tilt");
  const double sigmas[] = {noise.joint_position,
                           noise.joint_velocity,
                           noise.base_position,
                           noise.base_orientation,
                           noise.base_linear_velocity,
                           noise.base_angular_velocity,
                           noise.force,
                           noise.torque};
  for (double s : sigmas)
    if (!(s >= 0.0) || !std::isfinite(s))
      refuse("noise", "standard deviations >= 0", std::to_string(s));
}

// ---------------------------------------------------------------------------------------------
// CVODE owner: one SUNContext, vector, dense matrix and linear solver per simulator.

struct RigidSim::Cvode {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix a = nullptr;
  SUNLinearSolver ls = nullptr;
  void* mem = nullptr;
  bool initialized = false;

  explicit Cvode(long n) {
    if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
    y = N_VNew_Serial(n, ctx);
    a = SUNDenseMatrix(n, n, ctx);
    ls = SUNLinSol_Dense(y, a, ctx);
    mem = CVodeCreate(CV_BDF, ctx);
    if (!y || !a || !ls || !mem) {
      release();
      throw std::runtime_error("CVODE: could not allocate the integrator");
    }
  }
  ~Cvode() { release(); }
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;
  void release() {
    if (mem) CVodeFree(&mem);
    if (ls) SUNLinSolFree(ls);
    if (a) SUNMatDestroy(a);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
    mem = nullptr;
    ls = nullptr;
    a = nullptr;
    y = nullptr;
  }

  static int rhs(realtype /*t*/, N_Vector y, N_Vector ydot, void* user) {
    auto* sim = static_cast<RigidSim*>(user);
    const long n = N_VGetLength_Serial(y);
    Eigen::Map<const Eigen::VectorXd> in(N_VGetArrayPointer_Serial(y), n);
    Eigen::Map<Eigen::VectorXd> out(N_VGetArrayPointer_Serial(ydot), n);
    sim->rhs(in, out);
    return out.allFinite() ? 0 : 1;  // recoverable: CVODE retries with a smaller step
  }

  static int jacobian(realtype /*t*/, N_Vector y, N_Vector /*fy*/, SUNMatrix jac, void* user,
                      N_Vector, N_Vector, N_Vector) {
    auto* sim = static_cast<RigidSim*>(user);
    const long n = N_VGetLength_Serial(y);
    Eigen::Map<const Eigen::VectorXd> in(N_VGetArrayPointer_Serial(y), n);
    Eigen::Map<Eigen::MatrixXd> out(SUNDenseMatrix_Data(jac), n, n);  // column-major, ldim n
    sim->approximate_jacobian(in, out);
    return out.allFinite() ? 0 : 1;
  }
};

// ---------------------------------------------------------------------------------------------

RigidSim::RigidSim(ContactSystem& system, ContactTerrain terrain, RigidSimSettings settings)
    : system_(system),
      terrain_(std::move(terrain)),
      settings_(std::move(settings)),
      nq_(system.nq()),
      nv_(system.nv()),
      na_(system.num_actuated()),
      rng_(settings_.seed) {
  settings_.validate();
  if (settings_.torque_limit.size() != 0 && settings_.torque_limit.size() != na_)
    refuse("torque_limit", std::to_string(na_) + " values (one per actuated joint) or none",
           std::to_string(settings_.torque_limit.size()));
  q_ = Eigen::VectorXd::Zero(nq_);
  v_ = Eigen::VectorXd::Zero(nv_);
  applied_ = Eigen::VectorXd::Zero(na_);
  tau_.resize(nv_);
  vdot_.resize(nv_);
  y_.resize(nq_ + nv_);
  ydot_.resize(nq_ + nv_);
  jc_.resize(3, nv_);
  map_.resize(nq_, nv_);
  mass_.resize(nv_, nv_);
  kq_.resize(nv_, nv_);
  kv_.resize(nv_, nv_);
  forces_.resize(static_cast<std::size_t>(system.num_contacts()));
  active_.assign(forces_.size(), 0);
  if (settings_.integrator == RigidIntegrator::cvode) cvode_ = std::make_unique<Cvode>(nq_ + nv_);
}

RigidSim::~RigidSim() = default;

void RigidSim::reset(const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& v, double t) {
  if (q.size() != nq_) refuse("q", std::to_string(nq_) + " values", std::to_string(q.size()));
  if (v.size() != nv_) refuse("v", std::to_string(nv_) + " values", std::to_string(v.size()));
  if (!q.allFinite() || !v.allFinite() || !std::isfinite(t))
    refuse("state", "finite values", "NaN or infinity");
  q_ = q;
  system_.normalize(q_);
  v_ = v;
  t_ = t;
  status_ = RigidSimStatus::running;
  event_time_ = -1.0;
  check_events();
}

void RigidSim::add_push(const WrenchPush& push) {
  if (!std::isfinite(push.start)) refuse("push.start", "a finite time", "NaN or infinity");
  check_positive(push.duration, "push.duration");
  if (!push.force.allFinite() || !push.torque.allFinite())
    refuse("push.force", "finite values", "NaN or infinity");
  pushes_.push_back(push);
}

void RigidSim::generalized_force(Eigen::Ref<Eigen::VectorXd> tau, bool with_derivatives) {
  tau.setZero();
  tau.tail(na_) = applied_;
  system_.clear_external_forces();
  if (!push_force_.isZero(0.0) || !push_torque_.isZero(0.0))
    system_.add_base_wrench(push_force_, push_torque_);
  TerrainContact tc;
  const int nc = system_.num_contacts();
  for (int i = 0; i < nc; ++i) {
    const auto k = static_cast<std::size_t>(i);
    active_[k] = 0;
    const Eigen::Vector3d p = system_.contact_position(i);
    if (!terrain_.query(p, tc)) {
      forces_[k] = ContactForce{};
      continue;
    }
    forces_[k] = contact_force(settings_.contact, tc.depth, tc.normal, system_.contact_velocity(i),
                               with_derivatives);
    if (forces_[k].normal_force > 0.0 || with_derivatives) {
      active_[k] = 1;
      system_.add_contact_force(i, forces_[k].force);
    }
  }
}

void RigidSim::rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> ydot) {
  ++counters_.rhs_calls;
  const auto q = y.head(nq_);
  const auto v = y.tail(nv_);
  system_.update(q, v);
  generalized_force(tau_, false);
  system_.forward_dynamics(tau_, vdot_);
  system_.velocity_map(q, map_);
  ydot.head(nq_).noalias() = map_ * v;
  ydot.tail(nv_) = vdot_;
}

void RigidSim::approximate_jacobian(const Eigen::Ref<const Eigen::VectorXd>& y,
                                    Eigen::Ref<Eigen::MatrixXd> jac) {
  ++counters_.jacobian_calls;
  const auto q = y.head(nq_);
  const auto v = y.tail(nv_);
  system_.update(q, v);
  generalized_force(tau_, true);
  system_.velocity_map(q, map_);
  jac.setZero();
  jac.block(0, nq_, nq_, nv_) = map_;  // ∂q̇/∂v = G(q); ∂q̇/∂q (quaternion rate) is left out
  // ∂v̇/∂y ≈ M⁻¹ Σ J_iᵀ [∂f_i/∂p J_i H, ∂f_i/∂v J_i] with H the left inverse of G (∂p = J H ∂q):
  // only the contact terms, the stiff part of the dynamics.
  kq_.setZero();
  kv_.setZero();
  bool any = false;
  for (int i = 0; i < system_.num_contacts(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!active_[k]) continue;
    any = true;
    system_.contact_jacobian(i, jc_);
    const Eigen::MatrixXd jt_kp = jc_.transpose() * forces_[k].d_position;
    const Eigen::MatrixXd jt_kv = jc_.transpose() * forces_[k].d_velocity;
    kq_.noalias() += jt_kp * jc_;
    kv_.noalias() += jt_kv * jc_;
  }
  if (!any) return;
  system_.mass_matrix(mass_);
  const Eigen::LLT<Eigen::MatrixXd> llt(mass_);
  const Eigen::MatrixXd h = (map_.transpose() * map_).ldlt().solve(map_.transpose());
  jac.block(nq_, 0, nv_, nq_).noalias() = llt.solve(kq_) * h;
  jac.block(nq_, nq_, nv_, nv_) = llt.solve(kv_);
}

void RigidSim::advance(double t_end) {
  const double span = t_end - t_;
  if (!(span > 0.0)) return;
  if (settings_.integrator == RigidIntegrator::semi_implicit) {
    // Symplectic Euler: v⁺ = v + h v̇(q, v), q⁺ = q ⊕ h v⁺.
    const long n = std::max(1L, static_cast<long>(std::ceil(span / settings_.fixed_step - 1e-9)));
    const double h = span / static_cast<double>(n);
    for (long k = 0; k < n; ++k) {
      ++counters_.rhs_calls;
      ++counters_.steps;
      system_.update(q_, v_);
      generalized_force(tau_, false);
      system_.forward_dynamics(tau_, vdot_);
      v_ += h * vdot_;
      system_.integrate(q_, v_, h, q_);
      if (!vdot_.allFinite()) break;
    }
    t_ = t_end;
    return;
  }
  Cvode& c = *cvode_;
  Eigen::Map<Eigen::VectorXd> y(N_VGetArrayPointer_Serial(c.y), nq_ + nv_);
  y.head(nq_) = q_;
  y.tail(nv_) = v_;
  int flag = 0;
  if (!c.initialized) {
    flag = CVodeInit(c.mem, &Cvode::rhs, t_, c.y);
    if (flag >= 0) flag = CVodeSetUserData(c.mem, this);
    if (flag >= 0) flag = CVodeSStolerances(c.mem, settings_.rel_tol, settings_.abs_tol);
    if (flag >= 0) flag = CVodeSetLinearSolver(c.mem, c.ls, c.a);
    if (flag >= 0 && settings_.contact_jacobian) flag = CVodeSetJacFn(c.mem, &Cvode::jacobian);
    if (flag >= 0) flag = CVodeSetMaxNumSteps(c.mem, settings_.max_steps);
    if (flag < 0) throw std::runtime_error("CVODE setup failed with flag " + std::to_string(flag));
    c.initialized = true;
  } else {
    flag = CVodeReInit(c.mem, t_, c.y);
  }
  if (flag >= 0) flag = CVodeSetStopTime(c.mem, t_end);
  if (flag >= 0 && settings_.initial_step > 0.0)
    flag = CVodeSetInitStep(c.mem, std::min(settings_.initial_step, span));
  ++counters_.restarts;
  realtype t_ret = t_;
  if (flag >= 0) flag = CVode(c.mem, t_end, c.y, &t_ret, CV_NORMAL);
  long nsteps = 0;
  CVodeGetNumSteps(c.mem, &nsteps);
  counters_.steps += nsteps;
  if (flag < 0) {
    status_ = RigidSimStatus::integrator_failure;
    event_time_ = t_ret;
    t_ = t_ret;
  } else {
    t_ = t_end;
  }
  q_ = y.head(nq_);
  v_ = y.tail(nv_);
  system_.normalize(q_);
}

void RigidSim::check_events() {
  if (status_ != RigidSimStatus::running) return;
  if (!q_.allFinite() || !v_.allFinite() ||
      (v_.size() > 0 && v_.cwiseAbs().maxCoeff() > settings_.max_speed)) {
    status_ = RigidSimStatus::diverged;
    event_time_ = t_;
    return;
  }
  system_.update(q_, v_);
  const Eigen::Vector3d z_axis = system_.base_orientation() * Eigen::Vector3d::UnitZ();
  const double tilt = std::acos(std::clamp(z_axis.z(), -1.0, 1.0));
  if (system_.base_position().z() < settings_.fall_height || tilt > settings_.fall_tilt) {
    status_ = RigidSimStatus::fell;
    event_time_ = t_;
  }
}

RigidSimStatus RigidSim::step(const Eigen::Ref<const Eigen::VectorXd>& joint_torque,
                              double duration) {
  if (joint_torque.size() != na_)
    refuse("joint_torque", std::to_string(na_) + " values", std::to_string(joint_torque.size()));
  check_positive(duration, "duration");
  if (status_ != RigidSimStatus::running) return status_;
  applied_ = joint_torque;
  if (settings_.torque_limit.size() == na_)
    applied_ = applied_.cwiseMax(-settings_.torque_limit).cwiseMin(settings_.torque_limit);
  if (!applied_.allFinite()) refuse("joint_torque", "finite values", "NaN or infinity");
  const double t_end = t_ + duration;
  // Restart at every push switch inside the tick: the wrench is piecewise constant.
  std::vector<double> cuts;
  for (const WrenchPush& p : pushes_)
    for (double b : {p.start, p.start + p.duration})
      if (b > t_ && b < t_end) cuts.push_back(b);
  std::sort(cuts.begin(), cuts.end());
  cuts.push_back(t_end);
  for (double cut : cuts) {
    if (!(cut > t_)) continue;
    const double mid = 0.5 * (t_ + cut);
    push_force_.setZero();
    push_torque_.setZero();
    for (const WrenchPush& p : pushes_) {
      if (mid >= p.start && mid < p.start + p.duration) {
        push_force_ += p.force;
        push_torque_ += p.torque;
      }
    }
    advance(cut);
    check_events();
    if (status_ != RigidSimStatus::running) break;
  }
  t_ = status_ == RigidSimStatus::running ? t_end : t_;
  ++counters_.ticks;
  return status_;
}

std::vector<Eigen::Vector3d> RigidSim::contact_forces() {
  system_.update(q_, v_);
  generalized_force(tau_, false);
  std::vector<Eigen::Vector3d> out(forces_.size());
  for (std::size_t k = 0; k < forces_.size(); ++k) out[k] = forces_[k].force;
  return out;
}

double RigidSim::contact_potential_energy() {
  system_.update(q_, v_);
  const ContactParameters& c = settings_.contact;
  double e = 0.0;
  TerrainContact tc;
  for (int i = 0; i < system_.num_contacts(); ++i)
    if (terrain_.query(system_.contact_position(i), tc))
      e += c.stiffness * std::pow(tc.depth, c.exponent + 1.0) / (c.exponent + 1.0);
  return e;
}

SensorReading RigidSim::sense() {
  SensorReading r;
  r.t = t_;
  const std::vector<Eigen::Vector3d> f = contact_forces();  // also updates the kinematics
  r.joint_position = q_.tail(na_);
  r.joint_velocity = v_.tail(na_);
  r.base_position = system_.base_position();
  r.base_orientation = system_.base_orientation();
  r.base_linear_velocity = system_.base_linear_velocity();
  r.base_angular_velocity = system_.base_angular_velocity();
  const int ng = system_.num_contact_groups();
  r.group_wrench.assign(static_cast<std::size_t>(ng), Wrench{});
  std::vector<int> count(static_cast<std::size_t>(ng), 0);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  const int nc = system_.num_contacts();
  for (int i = 0; i < nc; ++i) {
    const auto g = static_cast<std::size_t>(system_.contact_group(i));
    r.group_wrench[g].point += system_.contact_position(i);
    centroid += system_.contact_position(i);
    ++count[g];
  }
  if (nc > 0) centroid /= nc;
  for (int g = 0; g < ng; ++g)
    if (count[static_cast<std::size_t>(g)] > 0)
      r.group_wrench[static_cast<std::size_t>(g)].point /= count[static_cast<std::size_t>(g)];
  Wrench total;
  total.point = centroid;
  for (int i = 0; i < nc; ++i) {
    const auto k = static_cast<std::size_t>(i);
    Wrench& w = r.group_wrench[static_cast<std::size_t>(system_.contact_group(i))];
    const Eigen::Vector3d p = system_.contact_position(i);
    w.force += f[k];
    w.torque += (p - w.point).cross(f[k]);
    total.force += f[k];
    total.torque += (p - centroid).cross(f[k]);
  }
  r.total_normal_force = total.force.z();
  // CoP on the horizontal plane through the wrench point: where the horizontal torque vanishes.
  auto cop = [](const Wrench& w) -> Eigen::Vector2d {
    if (!(w.force.z() > 1e-9)) return Eigen::Vector2d::Constant(std::nan(""));
    return Eigen::Vector2d(w.point.x() - w.torque.y() / w.force.z(),
                           w.point.y() + w.torque.x() / w.force.z());
  };
  for (const Wrench& w : r.group_wrench) r.group_cop.push_back(cop(w));
  r.cop = cop(total);
  // Additive noise, drawn in a fixed order from the seeded generator.
  const SensorNoise& n = settings_.noise;
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto noisy = [&](auto& x, double sigma) {
    if (sigma <= 0.0) return;
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += sigma * gauss(rng_);
  };
  noisy(r.joint_position, n.joint_position);
  noisy(r.joint_velocity, n.joint_velocity);
  noisy(r.base_position, n.base_position);
  if (n.base_orientation > 0.0) {
    Eigen::Vector3d w;
    for (int i = 0; i < 3; ++i) w[i] = n.base_orientation * gauss(rng_);
    const double a = w.norm();
    if (a > 0.0)
      r.base_orientation = (Eigen::Quaterniond(Eigen::AngleAxisd(a, w / a)) * r.base_orientation);
  }
  noisy(r.base_linear_velocity, n.base_linear_velocity);
  noisy(r.base_angular_velocity, n.base_angular_velocity);
  for (Wrench& w : r.group_wrench) {
    noisy(w.force, n.force);
    noisy(w.torque, n.torque);
  }
  return r;
}

RigidSimState RigidSim::save() const {
  RigidSimState s;
  s.t = t_;
  s.q = q_;
  s.v = v_;
  s.status = status_;
  s.event_time = event_time_;
  s.rng = rng_;
  s.counters = counters_;
  return s;
}

void RigidSim::restore(const RigidSimState& s) {
  if (s.q.size() != nq_ || s.v.size() != nv_)
    refuse("state", std::to_string(nq_) + " + " + std::to_string(nv_) + " values",
           std::to_string(s.q.size()) + " + " + std::to_string(s.v.size()));
  t_ = s.t;
  q_ = s.q;
  v_ = s.v;
  status_ = s.status;
  event_time_ = s.event_time;
  rng_ = s.rng;
  counters_ = s.counters;
}

}  // namespace fmpc::sim
