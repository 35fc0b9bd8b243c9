#include "fmpc/wbc/whole_body.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace fmpc::wbc {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

bool all_finite(const Eigen::Ref<const Eigen::VectorXd>& x) { return x.allFinite(); }

// Every entry finite: x·0 is ±0 for finite x and NaN otherwise (two partial sums, no branch;
// Eigen's allFinite compares x − x entry by entry and is several times slower on H).
bool finite_entries(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  double a0 = 0.0, a1 = 0.0;
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    const double* p = m.data() + j * m.outerStride();
    Eigen::Index i = 0;
    for (; i + 1 < m.rows(); i += 2) {
      a0 += p[i] * 0.0;
      a1 += p[i + 1] * 0.0;
    }
    if (i < m.rows()) a0 += p[i] * 0.0;
  }
  return a0 == 0.0 && a1 == 0.0;
}

}  // namespace

const char* to_string(WbcStatus s) {
  switch (s) {
    case WbcStatus::solved:
      return "solved";
    case WbcStatus::solved_fallback:
      return "solved_fallback";
    case WbcStatus::held:
      return "held";
    case WbcStatus::damped:
      return "damped";
  }
  return "unknown";
}

WholeBodyQp::WholeBodyQp(const dynamics::Model& model, const WbcQpSettings& settings)
    : model_(model), data_(model), rnea_data_(model), settings_(settings) {
  const FrictionSettings& fr = settings.friction;
  if (!(settings.vdot_weight > 0.0)) {
    fail("WbcQpSettings.vdot_weight: expected > 0, got " + std::to_string(settings.vdot_weight));
  }
  if (!(settings.rho_weight > 0.0)) {
    fail("WbcQpSettings.rho_weight: expected > 0, got " + std::to_string(settings.rho_weight));
  }
  if (!(settings.privileged_weight >= 0.0)) {
    fail("WbcQpSettings.privileged_weight: expected >= 0, got " +
         std::to_string(settings.privileged_weight));
  }
  if (!(settings.limit_horizon > 0.0)) {
    fail("WbcQpSettings.limit_horizon: expected > 0, got " +
         std::to_string(settings.limit_horizon));
  }
  if (!(settings.max_joint_acceleration > 0.0)) {
    fail("WbcQpSettings.max_joint_acceleration: expected > 0, got " +
         std::to_string(settings.max_joint_acceleration));
  }
  if (!(settings.null_space_tol > 0.0 && settings.null_space_tol < 1.0)) {
    fail("WbcQpSettings.null_space_tol: expected in (0, 1), got " +
         std::to_string(settings.null_space_tol));
  }
  if (!(fr.rho_min >= 0.0) || !std::isfinite(fr.rho_min)) {
    fail("WbcQpSettings.friction.rho_min: expected >= 0, got " + std::to_string(fr.rho_min));
  }
  if (settings.max_hold_ticks < 0) {
    fail("WbcQpSettings.max_hold_ticks: expected >= 0, got " +
         std::to_string(settings.max_hold_ticks));
  }
  beta_ref_ = friction_pyramid(Eigen::Vector3d::UnitZ(), fr.mu, fr.edges);
  feet_[0] = foot_geometry(model, dynamics::Side::left);
  feet_[1] = foot_geometry(model, dynamics::Side::right);

  nv_ = model.nv;
  nj_ = model.njoints();
  nrho_ = 2 * kPointsPerFoot * fr.edges;
  n_ = nv_ + nrho_;
  m_in_ = 2 * nj_ + nrho_;

  for (int f = 0; f < 2; ++f) {
    Jsole_[static_cast<std::size_t>(f)] = Eigen::MatrixXd::Zero(6, nv_);
    sole_jdv_[static_cast<std::size_t>(f)].setZero();
    normal_[static_cast<std::size_t>(f)] = Eigen::Vector3d::UnitZ();
  }
  q_ = model.neutral();
  v_ = Eigen::VectorXd::Zero(nv_);
  for (MotionTask& t : tasks_) t.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, nv_);
  joint_acc_ = Eigen::VectorXd::Zero(nj_);
  joint_weight_ = Eigen::VectorXd::Zero(nj_);
  vdot_p_ = Eigen::VectorXd::Zero(nv_);

  Jt_ = Eigen::MatrixXd::Zero(kMaxTasks * 6 + nj_, nv_);
  At_ = Eigen::MatrixXd::Zero(nv_, kMaxTasks * 6);
  NF_ = Eigen::MatrixXd::Zero(nv_, nv_);
  free_cols_.assign(static_cast<std::size_t>(nv_), 0);
  Jw_ = Eigen::MatrixXd::Zero(kMaxTasks * 6, nv_);
  Q_ = Eigen::MatrixXd::Identity(nv_, nv_);
  N_ = Eigen::MatrixXd::Identity(nv_, nv_);
  qr_work_ = Eigen::VectorXd::Zero(nv_);
  scratch_ = Eigen::VectorXd::Zero(nv_);

  H_ = Eigen::MatrixXd::Zero(n_, n_);
  g_ = Eigen::VectorXd::Zero(n_);
  A_eq_ = Eigen::MatrixXd::Zero(6, n_);
  b_eq_ = Eigen::VectorXd::Zero(6);
  G_ = Eigen::MatrixXd::Zero(nv_, nrho_);
  // The inequality normals never change: upper and lower joint-acceleration bounds, then
  // -ρ ≤ -ρ_min; only their right-hand sides move from tick to tick.
  A_in_ = Eigen::MatrixXd::Zero(m_in_, n_);
  for (int j = 0; j < nj_; ++j) {
    A_in_(j, 6 + j) = 1.0;
    A_in_(nj_ + j, 6 + j) = -1.0;
  }
  for (int k = 0; k < nrho_; ++k) A_in_(2 * nj_ + k, nv_ + k) = -1.0;
  b_in_ = Eigen::VectorXd::Zero(m_in_);
  warm_.reserve(static_cast<std::size_t>(n_ + m_in_));
  warm_r_.reserve(static_cast<std::size_t>(n_ + m_in_));
  Hr_ = Eigen::MatrixXd::Zero(n_, n_);
  Aeqr_ = Eigen::MatrixXd::Zero(6, n_);
  Ainr_ = Eigen::MatrixXd::Zero(m_in_, n_);
  gr_ = Eigen::VectorXd::Zero(n_);
  binr_ = Eigen::VectorXd::Zero(m_in_);
  x_full_ = Eigen::VectorXd::Zero(n_);
  rho_cols_.assign(static_cast<std::size_t>(nrho_), 0);
  rho_pos_.assign(static_cast<std::size_t>(nrho_), -1);
  tau_full_ = Eigen::VectorXd::Zero(nv_);

  sol_.vdot = Eigen::VectorXd::Zero(nv_);
  sol_.rho = Eigen::VectorXd::Zero(nrho_);
  sol_.tau = Eigen::VectorXd::Zero(nj_);
  sol_.tau_unclamped = Eigen::VectorXd::Zero(nj_);
  for (std::size_t i = 0; i < sol_.force.size(); ++i) {
    sol_.force[i].setZero();
    sol_.point[i].setZero();
  }
  // A first setup allocates the active set's buffers once.
  assemble();
  qp_.setup(Eigen::MatrixXd::Identity(n_, n_), g_, A_eq_, b_eq_, A_in_,
            b_in_ + Eigen::VectorXd::Ones(m_in_), settings_.active_set);
}

void WholeBodyQp::reset() {
  has_warm_ = false;
  layout_valid_ = false;
}

void WholeBodyQp::update_state(const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& v) {
  if (q.size() != model_.nq) {
    fail("WholeBodyQp::update_state: q: expected size " + std::to_string(model_.nq) + ", got " +
         std::to_string(q.size()));
  }
  if (v.size() != nv_) {
    fail("WholeBodyQp::update_state: v: expected size " + std::to_string(nv_) + ", got " +
         std::to_string(v.size()));
  }
  q_ = q;
  v_ = v;
  ntasks_ = 0;
  has_privileged_ = false;
  joint_weight_.setZero();
  joint_acc_.setZero();
  mode_ = {ContactMode::none, ContactMode::none};
  if (!q_.allFinite() || !v_.allFinite()) return;  // solve() reports the failure
  // One kinematics pass shared by every quantity and task: centroidal() computes the
  // placements, the world-frame composite inertias (from which CRBA only projects M), the
  // twists and the velocity-product accelerations J̇v reads (data_.v, data_.a: the numbers
  // forward_kinematics(q, v) gives). The nonlinear effects run on their own Data.
  dynamics::centroidal(model_, data_, q_, v_);
  dynamics::crba_from_composites(model_, data_);
  dynamics::nonlinear_effects(model_, rnea_data_, q_, v_);
  for (int f = 0; f < 2; ++f) {
    const std::size_t fi = static_cast<std::size_t>(f);
    dynamics::frame_jacobian(model_, data_, feet_[fi].sole_frame,
                             dynamics::ReferenceFrame::local_world_aligned, Jsole_[fi]);
    sole_jdv_[fi] = dynamics::frame_classical_acceleration(
        model_, data_, feet_[fi].sole_frame, dynamics::ReferenceFrame::local_world_aligned);
  }
}

void WholeBodyQp::set_contact(dynamics::Side side, ContactMode mode,
                              const Eigen::Vector3d& normal) {
  if (!(std::abs(normal.norm() - 1.0) < 1e-9)) {
    fail("WholeBodyQp::set_contact: normal: expected a unit vector, got norm " +
         std::to_string(normal.norm()));
  }
  mode_[static_cast<std::size_t>(index(side))] = mode;
  normal_[static_cast<std::size_t>(index(side))] = normal;
}

MotionTask& WholeBodyQp::next_task() {
  if (ntasks_ >= kMaxTasks) {
    fail("WholeBodyQp: tasks: expected at most " + std::to_string(kMaxTasks) + " per tick, got " +
         std::to_string(ntasks_ + 1));
  }
  MotionTask& t = tasks_[static_cast<std::size_t>(ntasks_++)];
  t.rows = 0;
  t.in_task_jacobian = true;
  t.weight.setZero();
  t.p.setZero();
  return t;
}

void WholeBodyQp::add_linear_momentum_task(const Eigen::Vector3d& com_acceleration,
                                           const Eigen::Vector3d& weight) {
  MotionTask& t = next_task();
  const double m = model_.total_mass();
  for (int r = 0; r < 3; ++r) {
    if (!(weight[r] > 0.0)) continue;
    // 5.6 per unit mass: (A_lin,r v̇ + (Ȧv)_r) / m = c̈_d,r.
    t.J.row(t.rows) = data_.Ag.row(r) / m;
    t.p[t.rows] = com_acceleration[r] - data_.dAg_v[r] / m;
    t.weight[t.rows] = weight[r];
    ++t.rows;
  }
}

void WholeBodyQp::add_angular_momentum_task(const Eigen::Vector3d& rate_per_mass,
                                            const Eigen::Vector3d& weight) {
  MotionTask& t = next_task();
  t.in_task_jacobian = false;
  const double m = model_.total_mass();
  for (int r = 0; r < 3; ++r) {
    if (!(weight[r] > 0.0)) continue;
    t.J.row(t.rows) = data_.Ag.row(3 + r) / m;
    t.p[t.rows] = rate_per_mass[r] - data_.dAg_v[3 + r] / m;
    t.weight[t.rows] = weight[r];
    ++t.rows;
  }
}

void WholeBodyQp::add_frame_task(int frame, const Eigen::Ref<const Eigen::MatrixXd>& axes,
                                 const Eigen::Ref<const Eigen::VectorXd>& acceleration,
                                 const Eigen::Ref<const Eigen::VectorXd>& weight, double base_scale,
                                 bool in_task_jacobian) {
  const Eigen::Index k = axes.rows();
  if (axes.cols() != 6 || k > 6 || acceleration.size() != k || weight.size() != k) {
    fail(
        "WholeBodyQp::add_frame_task: expected axes k x 6 (k <= 6) with acceleration and weight "
        "of size k, got axes " +
        std::to_string(axes.rows()) + "x" + std::to_string(axes.cols()) + ", acceleration " +
        std::to_string(acceleration.size()) + ", weight " + std::to_string(weight.size()));
  }
  MotionTask& t = next_task();
  t.in_task_jacobian = in_task_jacobian;
  // The soles' Jacobians and J̇v are already those of update_state (the same function on the
  // same kinematics); other frames are computed here.
  const Eigen::MatrixXd* J = &data_.J6;
  Eigen::Matrix<double, 6, 1> jdv;
  int sole = -1;
  for (int f = 0; f < 2; ++f) {
    if (feet_[static_cast<std::size_t>(f)].sole_frame == frame) sole = f;
  }
  if (sole >= 0) {
    J = &Jsole_[static_cast<std::size_t>(sole)];
    jdv = sole_jdv_[static_cast<std::size_t>(sole)];
  } else {
    dynamics::frame_jacobian(model_, data_, frame, dynamics::ReferenceFrame::local_world_aligned,
                             data_.J6);
    jdv = dynamics::frame_classical_acceleration(model_, data_, frame,
                                                 dynamics::ReferenceFrame::local_world_aligned);
  }
  for (Eigen::Index r = 0; r < k; ++r) {
    if (!(weight[r] > 0.0)) continue;
    // An axis that is a unit row (every task but the toe-off's sole axes) selects a row of J.
    int unit = -1, nonzeros = 0;
    for (int c = 0; c < 6; ++c) {
      if (axes(r, c) != 0.0) {
        ++nonzeros;
        unit = axes(r, c) == 1.0 ? c : -1;
      }
    }
    if (nonzeros == 1 && unit >= 0) {
      t.J.row(t.rows) = J->row(unit);
      t.p[t.rows] = acceleration[r] - jdv[unit];
    } else {
      t.J.row(t.rows).noalias() = axes.row(r) * (*J);
      t.p[t.rows] = acceleration[r] - axes.row(r).dot(jdv);
    }
    // 5.13: the floating-base columns scaled by α (the lift-off preference for leg joints).
    t.J.row(t.rows).head<6>() *= base_scale;
    t.weight[t.rows] = weight[r];
    ++t.rows;
  }
}

void WholeBodyQp::add_frame_task(int frame, const Eigen::Matrix<double, 6, 1>& acceleration,
                                 const Eigen::Matrix<double, 6, 1>& weight, double base_scale) {
  // An lvalue, so that the Ref parameter binds without a temporary (no allocation).
  static const Eigen::Matrix<double, 6, 6> identity = Eigen::Matrix<double, 6, 6>::Identity();
  add_frame_task(frame, identity, acceleration, weight, base_scale);
}

void WholeBodyQp::set_joint_task(const Eigen::Ref<const Eigen::VectorXd>& acceleration,
                                 const Eigen::Ref<const Eigen::VectorXd>& weight) {
  if (acceleration.size() != nj_ || weight.size() != nj_) {
    fail("WholeBodyQp::set_joint_task: expected acceleration and weight of size " +
         std::to_string(nj_) + ", got " + std::to_string(acceleration.size()) + " and " +
         std::to_string(weight.size()));
  }
  joint_acc_ = acceleration;
  joint_weight_ = weight.cwiseMax(0.0);
}

void WholeBodyQp::set_privileged(const Eigen::Ref<const Eigen::VectorXd>& vdot_privileged) {
  if (vdot_privileged.size() != nv_) {
    fail("WholeBodyQp::set_privileged: expected size " + std::to_string(nv_) + ", got " +
         std::to_string(vdot_privileged.size()));
  }
  vdot_p_ = vdot_privileged;
  has_privileged_ = true;
}

void WholeBodyQp::build_contacts() {
  G_.setZero();
  const int E = settings_.friction.edges;
  std::array<Eigen::Vector2d, kPointsPerFoot> offsets;
  std::array<bool, kPointsPerFoot> active;
  for (int f = 0; f < 2; ++f) {
    const std::size_t fi = static_cast<std::size_t>(f);
    feet_[fi].points(mode_[fi], offsets, active);
    const dynamics::Transform X = dynamics::frame_placement(model_, data_, feet_[fi].sole_frame);
    const Eigen::Matrix3d Rn =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal_[fi])
            .toRotationMatrix();
    for (int i = 0; i < kPointsPerFoot; ++i) {
      const std::size_t pi = static_cast<std::size_t>(f * kPointsPerFoot + i);
      const Eigen::Vector3d r =
          X.R * Eigen::Vector3d(offsets[static_cast<std::size_t>(i)].x(),
                                offsets[static_cast<std::size_t>(i)].y(), 0.0);
      sol_.point[pi] = X.p + r;
      sol_.point_active[pi] = active[static_cast<std::size_t>(i)];
      if (!active[static_cast<std::size_t>(i)]) continue;
      for (int j = 0; j < E; ++j) {
        // A point force f at p = sole + r does the generalized work J_pᵀ f = J_soleᵀ [f; r × f].
        const Eigen::Vector3d beta = Rn * beta_ref_.col(j);
        Eigen::Matrix<double, 6, 1> w;
        w.head<3>() = beta;
        w.tail<3>() = r.cross(beta);
        G_.col((f * kPointsPerFoot + i) * E + j).noalias() = Jsole_[fi].transpose() * w;
      }
    }
  }
}

void WholeBodyQp::compute_null_space() {
  // J_task of 5.10 (kept whole for task_jacobian()): every motion row that is part of the task
  // Jacobian, then the posture rows.
  jt_rows_ = 0;
  for (int k = 0; k < ntasks_; ++k) {
    const MotionTask& t = tasks_[static_cast<std::size_t>(k)];
    if (!t.in_task_jacobian) continue;
    for (int r = 0; r < t.rows; ++r) Jt_.row(jt_rows_++) = t.J.row(r);
  }
  const int motion_rows = jt_rows_;
  // A posture row is the unit row of its joint. Ordering the columns as the other (free)
  // ones F and the posture joints P, J_task = [A B; 0 I], so J_task x = 0 forces x_P = 0 and
  // then A x_F = 0: the null space is that of the motion rows restricted to F, embedded with
  // zeros. The rank-revealing QR below factors that |F| x rows block (21 x 20 on the
  // Atlas-like robot, whose arms and neck are posture joints) instead of nv x (rows + |P|).
  nfree_ = 0;
  for (int c = 0; c < nv_; ++c) {
    if (c < 6 || !(joint_weight_[c - 6] > 0.0)) free_cols_[static_cast<std::size_t>(nfree_++)] = c;
  }
  for (int j = 0; j < nj_; ++j) {
    if (!(joint_weight_[j] > 0.0)) continue;
    Jt_.row(jt_rows_).setZero();
    Jt_(jt_rows_, 6 + j) = 1.0;
    ++jt_rows_;
  }
  if (jt_rows_ == 0) {
    jt_rank_ = 0;
    N_.setIdentity();
    return;
  }
  const int posture_rows = jt_rows_ - motion_rows;
  N_.setZero();
  auto NF = NF_.topLeftCorner(nfree_, nfree_);
  if (motion_rows == 0) {
    // Only posture rows: the null space is every free direction.
    jt_rank_ = posture_rows;
    NF.setIdentity();
  } else {
    // Aᵀ (|F| x rows): column r is motion row r on the free columns.
    auto At = At_.topLeftCorner(nfree_, motion_rows);
    for (int r = 0; r < motion_rows; ++r) {
      for (int i = 0; i < nfree_; ++i) At(i, r) = Jt_(r, free_cols_[static_cast<std::size_t>(i)]);
    }
    // Rank-revealing: column-pivoted Householder QR, Aᵀ P = Q R. The first rank columns of Q
    // span the row space of A, so A⁺A = Q_r Q_rᵀ without forming (AᵀA)⁻¹, which is singular
    // at straight knees.
    qr_.setThreshold(settings_.null_space_tol);
    qr_.compute(At);
    const int rank = static_cast<int>(qr_.rank());
    jt_rank_ = posture_rows + rank;
    // N_F = I − Q_r Q_rᵀ = Q_n Q_nᵀ with Q_n the last |F| − rank columns of Q: only those are
    // formed, by applying the reflectors to the matching columns of the identity (the null
    // space is a few dimensions, the row space most of the free columns).
    const int null_dim = nfree_ - rank;
    if (null_dim == 0) return;  // N = 0
    auto Qn = Q_.topLeftCorner(nfree_, null_dim);
    Qn.setZero();
    Qn.bottomRows(null_dim).setIdentity();
    qr_.householderQ().applyThisOnTheLeft(Qn, qr_work_);
    NF.noalias() = Qn * Qn.transpose();
  }
  for (int j = 0; j < nfree_; ++j) {
    const int cj = free_cols_[static_cast<std::size_t>(j)];
    for (int i = 0; i < nfree_; ++i) N_(free_cols_[static_cast<std::size_t>(i)], cj) = NF(i, j);
  }
}

void WholeBodyQp::build_hessian() {
  // Only the v̇ block accumulates; the v̇-ρ blocks and the ρ block's off-diagonal stay zero
  // from construction.
  H_.topLeftCorner(nv_, nv_).setZero();
  g_.setZero();
  auto Hvv = H_.topLeftCorner(nv_, nv_);
  auto gv = g_.head(nv_);
  // ½ w (J_r v̇ − p_r)² per row: H += w J_rᵀ J_r, g -= w p_r J_rᵀ. The rows scaled by √w are
  // stacked so that H gets one symmetric rank-k update (a blocked product) instead of one
  // rank-1 update per row.
  int rows = 0;
  for (int k = 0; k < ntasks_; ++k) {
    const MotionTask& t = tasks_[static_cast<std::size_t>(k)];
    for (int r = 0; r < t.rows; ++r) {
      if (!(t.weight[r] > 0.0)) continue;
      Jw_.row(rows++) = std::sqrt(t.weight[r]) * t.J.row(r);
      gv.noalias() -= (t.weight[r] * t.p[r]) * t.J.row(r).transpose();
    }
  }
  if (rows > 0) Hvv.selfadjointView<Eigen::Lower>().rankUpdate(Jw_.topRows(rows).transpose());
  for (int j = 0; j < nj_; ++j) {
    Hvv(6 + j, 6 + j) += joint_weight_[j];
    gv[6 + j] -= joint_weight_[j] * joint_acc_[j];
  }
  Hvv.diagonal().array() += settings_.vdot_weight;
  if (has_privileged_ && settings_.privileged_weight > 0.0) {
    // 5.10 read as ½ Q_p ‖N (v̇ − v̇_p)‖²: N is a symmetric projector, so NᵀN = N; its gradient
    // lies in the null space of J_task and leaves the higher tasks' rows alone.
    compute_null_space();
    Hvv.triangularView<Eigen::Lower>() += settings_.privileged_weight * N_;
    scratch_.noalias() = N_ * vdot_p_;
    gv -= settings_.privileged_weight * scratch_;
  }
  Hvv.triangularView<Eigen::StrictlyUpper>() = Hvv.transpose();
  H_.bottomRightCorner(nrho_, nrho_).diagonal().setConstant(settings_.rho_weight);
}

void WholeBodyQp::build_bounds() {
  const double T = settings_.limit_horizon;
  const double amax = settings_.max_joint_acceleration;
  for (int j = 0; j < nj_; ++j) {
    const double qj = q_[7 + j];
    const double vj = v_[6 + j];
    // The constant acceleration that brings the joint to rest... at the limit within T from
    // (q, v): q + vT + ½aT² = q_lim. Clamped to ±amax, order kept (lb ≤ ub).
    double ub = 2.0 * (model_.upper_limit[j] - qj - vj * T) / (T * T);
    double lb = 2.0 * (model_.lower_limit[j] - qj - vj * T) / (T * T);
    ub = std::clamp(ub, -amax, amax);
    lb = std::clamp(lb, -amax, amax);
    b_in_[j] = ub;
    b_in_[nj_ + j] = -lb;
  }
  const int E = settings_.friction.edges;
  for (int k = 0; k < nrho_; ++k) {
    const int point = k / E;
    const bool active = sol_.point_active[static_cast<std::size_t>(point)];
    b_in_[2 * nj_ + k] = active ? -settings_.friction.rho_min : 0.0;
  }
}

void WholeBodyQp::assemble() {
  build_contacts();
  build_hessian();
  build_bounds();
  // Floating-base rows of M v̇ + h = G ρ (τ has no base part): [M_b, −G_b] x = −h_b.
  A_eq_.leftCols(nv_) = data_.M.topRows(6);
  A_eq_.rightCols(nrho_) = -G_.topRows(6);
  b_eq_ = -rnea_data_.nle.head(6);
}

miqp::Problem WholeBodyQp::problem() const {
  miqp::DenseProblem d;
  d.P = H_;
  d.q = g_;
  d.A.resize(6 + m_in_, n_);
  d.A.topRows(6) = A_eq_;
  d.A.bottomRows(m_in_) = A_in_;
  d.b.resize(6 + m_in_);
  d.b.head(6) = b_eq_;
  d.b.tail(m_in_) = b_in_;
  d.cones = {{miqp::ConeType::zero, 6}, {miqp::ConeType::nonnegative, m_in_}};
  return d.to_sparse();
}

void WholeBodyQp::map_back(const Eigen::Ref<const Eigen::VectorXd>& x) {
  sol_.vdot = x.head(nv_);
  sol_.rho = x.tail(nrho_);
  // Inverse dynamics with the solved forces: τ = M v̇ + h − Jᵀf (RNEA), joint rows.
  tau_full_ = dynamics::rnea(model_, rnea_data_, q_, v_, sol_.vdot);
  tau_full_.noalias() -= G_ * sol_.rho;
  sol_.base_residual = tau_full_.head<6>().cwiseAbs().maxCoeff();
  sol_.tau_unclamped = tau_full_.tail(nj_);
  sol_.tau = sol_.tau_unclamped;
  sol_.clamped_joints = 0;
  if (settings_.clamp_torques) {
    for (int j = 0; j < nj_; ++j) {
      const double lim = model_.effort_limit[j];
      if (std::abs(sol_.tau[j]) > lim) {
        sol_.tau[j] = std::clamp(sol_.tau[j], -lim, lim);
        ++sol_.clamped_joints;
      }
    }
  }
  const int E = settings_.friction.edges;
  const Eigen::Matrix3d Rl =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal_[0]).toRotationMatrix();
  const Eigen::Matrix3d Rr =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal_[1]).toRotationMatrix();
  for (int p = 0; p < 2 * kPointsPerFoot; ++p) {
    const Eigen::Matrix3d& Rn = p < kPointsPerFoot ? Rl : Rr;
    sol_.force[static_cast<std::size_t>(p)] = Rn * (beta_ref_ * sol_.rho.segment(p * E, E));
  }
  sol_.failed_in_a_row = 0;
}

void WholeBodyQp::fail_tick() {
  ++sol_.failed_in_a_row;
  has_warm_ = false;
  if (sol_.failed_in_a_row <= settings_.max_hold_ticks) {
    sol_.status = WbcStatus::held;  // sol_.tau keeps the last good torques
    return;
  }
  sol_.status = WbcStatus::damped;
  for (int j = 0; j < nj_; ++j) {
    const double vj = std::isfinite(v_[6 + j]) ? v_[6 + j] : 0.0;
    const double lim = model_.effort_limit[j];
    sol_.tau[j] = std::clamp(-settings_.hold_damping * vj, -lim, lim);
  }
}

void WholeBodyQp::reduce() {
  const int E = settings_.friction.edges;
  int nra = 0;
  bool same_layout = layout_valid_;
  for (int k = 0; k < nrho_; ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    const int pos = sol_.point_active[static_cast<std::size_t>(k / E)] ? nra++ : -1;
    same_layout = same_layout && rho_pos_[ks] == pos;
    rho_pos_[ks] = pos;
    if (pos >= 0) rho_cols_[static_cast<std::size_t>(pos)] = k;
  }
  nr_ = nv_ + nra;
  mr_in_ = 2 * nj_ + nra;
  // The inequality normals depend only on which ρ are kept: rebuilt (and the active set set up
  // from scratch) when that changes, kept otherwise.
  layout_valid_ = same_layout;
  // H has no v̇-ρ coupling and a diagonal ρ block (build_hessian), so the reduced H is the v̇
  // block plus the kept ρ diagonal.
  auto H = Hr_.topLeftCorner(nr_, nr_);
  H.topLeftCorner(nv_, nv_) = H_.topLeftCorner(nv_, nv_);
  gr_.head(nv_) = g_.head(nv_);
  auto Aeq = Aeqr_.leftCols(nr_);
  Aeq.leftCols(nv_) = A_eq_.leftCols(nv_);
  binr_.head(2 * nj_) = b_in_.head(2 * nj_);
  if (!same_layout) {
    H.setZero();
    H.topLeftCorner(nv_, nv_) = H_.topLeftCorner(nv_, nv_);
    auto Ain = Ainr_.topLeftCorner(mr_in_, nr_);
    Ain.setZero();
    for (int j = 0; j < nj_; ++j) {
      Ain(j, 6 + j) = 1.0;
      Ain(nj_ + j, 6 + j) = -1.0;
    }
    for (int i = 0; i < nra; ++i) Ain(2 * nj_ + i, nv_ + i) = -1.0;
  }
  for (int i = 0; i < nra; ++i) {
    const int k = rho_cols_[static_cast<std::size_t>(i)];
    H(nv_ + i, nv_ + i) = H_(nv_ + k, nv_ + k);
    gr_[nv_ + i] = g_[nv_ + k];
    Aeq.col(nv_ + i) = A_eq_.col(nv_ + k);
    binr_[2 * nj_ + i] = b_in_[2 * nj_ + k];
  }
}

bool WholeBodyQp::solve_reduced() {
  if (hooks_.before) hooks_.before();
  reduce();
  if (layout_valid_) {
    qp_.update_data(Hr_.topLeftCorner(nr_, nr_), gr_.head(nr_), Aeqr_.leftCols(nr_), b_eq_,
                    binr_.head(mr_in_));
  } else {
    // Invalid until the setup has succeeded (a refused setup leaves the solver unusable).
    qp_.setup(Hr_.topLeftCorner(nr_, nr_), gr_.head(nr_), Aeqr_.leftCols(nr_), b_eq_,
              Ainr_.topLeftCorner(mr_in_, nr_), binr_.head(mr_in_), settings_.active_set);
    layout_valid_ = true;
  }
  // The previous working set in this tick's rows; bounds of ρ left out this tick are dropped.
  warm_r_.clear();
  if (has_warm_) {
    for (const int row : warm_) {
      if (row < 2 * nj_) {
        warm_r_.push_back(row);
        continue;
      }
      const int pos = rho_pos_[static_cast<std::size_t>(row - 2 * nj_)];
      if (pos >= 0) warm_r_.push_back(2 * nj_ + pos);
    }
  }
  sol_.hot_started = has_warm_;
  const miqp::ActiveSetResult& r =
      has_warm_ ? qp_.solve(std::span<const int>(warm_r_.data(), warm_r_.size())) : qp_.solve();
  if (hooks_.after) hooks_.after();
  sol_.qp_status = r.status;
  sol_.iterations = r.iterations;
  if (r.status != miqp::Status::solved || !all_finite(r.x)) return false;
  warm_.clear();
  for (const int row : r.active_set.inequalities) {
    warm_.push_back(row < 2 * nj_ ? row
                                  : 2 * nj_ + rho_cols_[static_cast<std::size_t>(row - 2 * nj_)]);
  }
  has_warm_ = true;
  x_full_.setZero();
  x_full_.head(nv_) = r.x.head(nv_);
  for (int i = 0; i < nr_ - nv_; ++i) {
    x_full_[nv_ + rho_cols_[static_cast<std::size_t>(i)]] = r.x[nv_ + i];
  }
  map_back(x_full_);
  sol_.status = WbcStatus::solved;
  return true;
}

const WbcSolution& WholeBodyQp::solve() {
  sol_.hot_started = false;
  sol_.iterations = 0;
  if (!q_.allFinite() || !v_.allFinite()) {
    sol_.qp_status = miqp::Status::numerical_error;
    fail_tick();
    return sol_;
  }
  assemble();
  // H's v̇ block is the only part that depends on the state (its ρ diagonal is the constant
  // weight, the rest zero).
  if (!finite_entries(H_.topLeftCorner(nv_, nv_)) || !g_.allFinite() || !A_eq_.allFinite() ||
      !b_eq_.allFinite() || !b_in_.allFinite()) {
    sol_.qp_status = miqp::Status::numerical_error;
    fail_tick();
    return sol_;
  }
  bool ok = false;
  try {
    ok = solve_reduced();
  } catch (const std::invalid_argument&) {
    // H not positive definite after round-off or a similar setup refusal: a failed tick. The
    // active set then needs a fresh setup.
    sol_.qp_status = miqp::Status::numerical_error;
    layout_valid_ = false;
  }
  if (!ok && settings_.ipm_fallback) {
    try {
      const miqp::Result r = miqp::solve_ipm(problem(), settings_.ipm);
      if ((r.status == miqp::Status::solved || r.status == miqp::Status::almost_solved) &&
          all_finite(r.x)) {
        has_warm_ = false;
        map_back(r.x);
        sol_.status = WbcStatus::solved_fallback;
        ok = true;
      }
    } catch (const std::invalid_argument&) {
    }
  }
  if (!ok) fail_tick();
  return sol_;
}

}  // namespace fmpc::wbc
