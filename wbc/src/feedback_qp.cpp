#include "fmpc/wbc/feedback_qp.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "fmpc/miqp/refuse.hpp"

namespace fmpc::wbc {

namespace {

using miqp::fail;

void require_positive(const char* field, const Eigen::Vector2d& v, bool allow_zero) {
  for (int k = 0; k < 2; ++k) {
    const bool ok = std::isfinite(v[k]) && (allow_zero ? v[k] >= 0.0 : v[k] > 0.0);
    if (!ok) {
      fail("FeedbackQpSettings", std::string("expected weights.") + field +
                                     (allow_zero ? " >= 0" : " > 0") + ", got " +
                                     std::to_string(v[k]));
    }
  }
}

}  // namespace

void FeedbackQpSettings::validate() const {
  if (num_steps < 0) {
    fail("FeedbackQpSettings", "expected num_steps >= 0, got " + std::to_string(num_steps));
  }
  if (max_support_edges < 0 || max_region_rows < 0) {
    fail("FeedbackQpSettings", "expected max_support_edges, max_region_rows >= 0, got " +
                                   std::to_string(max_support_edges) + ", " +
                                   std::to_string(max_region_rows));
  }
  require_positive("k_xi", weights.k_xi, false);
  require_positive("cop", weights.cop, false);
  require_positive("cop_reg", weights.cop_reg, true);
  require_positive("angular", weights.angular, false);
  require_positive("step", weights.step, false);
  require_positive("step_reg", weights.step_reg, true);
  require_positive("slack", weights.slack, false);
}

IcpFeedbackQp::IcpFeedbackQp(const FeedbackQpSettings& settings) : settings_(settings) {
  settings_.validate();
  N_ = settings_.num_steps;
  i_delta_ = 0;
  i_kappa_ = 2;
  i_steps_ = 4;
  i_eta_ = settings_.use_slack ? 4 + 2 * N_ : -1;
  n_ = 4 + 2 * N_ + (settings_.use_slack ? 2 : 0);
  m_eq_ = 2 + (settings_.angular_momentum ? 0 : 2) + (settings_.cop_feedback ? 0 : 2) +
          (settings_.step_adjustment ? 0 : 2 * N_);
  const int P = settings_.max_support_edges;
  const int R = settings_.max_region_rows;
  row_cop_ = 0;
  row_cmp_ = P;
  row_regions_ = 2 * P;
  m_in_ = 2 * P + N_ * R;

  H_.setZero(n_, n_);
  g_.setZero(n_);
  A_eq_.setZero(m_eq_, n_);
  b_eq_.setZero(m_eq_);
  A_in_.setZero(m_in_, n_);
  b_in_.setOnes(m_in_);  // padding rows 0ᵀx ≤ 1 are never active
  cop_A_.setZero(P, 2);
  cmp_A_.setZero(P, 2);
  cop_b_.setOnes(P);
  cmp_b_.setOnes(P);
  steps_prev_.setZero(N_, 2);
  out_.steps.setZero(N_, 2);
  warm_.inequalities.reserve(static_cast<std::size_t>(m_in_) + 1);

  // Fixed equality rows after the ICP dynamics rows (0, 1).
  int row = 2;
  if (!settings_.angular_momentum) {  // κ = 0
    A_eq_(row, i_kappa_) = 1.0;
    A_eq_(row + 1, i_kappa_ + 1) = 1.0;
    row += 2;
  }
  if (!settings_.cop_feedback) {  // δ = 0
    A_eq_(row, i_delta_) = 1.0;
    A_eq_(row + 1, i_delta_ + 1) = 1.0;
    row += 2;
  }
  if (!settings_.step_adjustment) {  // r_f,i = r_f,r,i (right-hand side set per tick)
    for (int k = 0; k < 2 * N_; ++k) A_eq_(row + k, i_steps_ + k) = 1.0;
  }
  // ICP dynamics rows (3.34): δ + κ + K Σ Γ_i r_f,i + K η = K (ξ − b); Γ set per tick.
  for (int k = 0; k < 2; ++k) {
    A_eq_(k, i_delta_ + k) = 1.0;
    A_eq_(k, i_kappa_ + k) = 1.0;
    if (i_eta_ >= 0) A_eq_(k, i_eta_ + k) = settings_.weights.k_xi[k];
  }
  build_hessian();
}

void IcpFeedbackQp::build_hessian() {
  // ½xᵀHx + gᵀx equals J of 3.35 up to a constant with H = 2·(weights).
  const FeedbackWeights& w = settings_.weights;
  for (int k = 0; k < 2; ++k) {
    H_(i_delta_ + k, i_delta_ + k) = 2.0 * (w.cop[k] + w.cop_reg[k]);
    H_(i_kappa_ + k, i_kappa_ + k) = 2.0 * w.angular[k];
    for (int i = 0; i < N_; ++i) {
      const int c = i_steps_ + 2 * i + k;
      H_(c, c) = 2.0 * (w.step[k] + w.step_reg[k]);
    }
    if (i_eta_ >= 0) H_(i_eta_ + k, i_eta_ + k) = 2.0 * w.slack[k];
  }
}

void IcpFeedbackQp::set_support(const Eigen::Ref<const Eigen::MatrixX2d>& cop_A,
                                const Eigen::Ref<const Eigen::VectorXd>& cop_b,
                                const Eigen::Ref<const Eigen::MatrixX2d>& cmp_A,
                                const Eigen::Ref<const Eigen::VectorXd>& cmp_b) {
  const int P = settings_.max_support_edges;
  if (cop_A.rows() > P || cop_A.rows() != cop_b.size() || cmp_A.rows() > P ||
      cmp_A.rows() != cmp_b.size()) {
    fail("IcpFeedbackQp::set_support",
         "expected at most " + std::to_string(P) + " rows with matching b, got cop " +
             std::to_string(cop_A.rows()) + "/" + std::to_string(cop_b.size()) + ", cmp " +
             std::to_string(cmp_A.rows()) + "/" + std::to_string(cmp_b.size()));
  }
  if (!cop_A.allFinite() || !cop_b.allFinite() || !cmp_A.allFinite() || !cmp_b.allFinite()) {
    fail("IcpFeedbackQp::set_support", "expected finite polygon rows, got NaN or Inf");
  }
  cop_A_.setZero();
  cop_b_.setOnes();
  cmp_A_.setZero();
  cmp_b_.setOnes();
  cop_A_.topRows(cop_A.rows()) = cop_A;
  cop_b_.head(cop_b.size()) = cop_b;
  cmp_A_.topRows(cmp_A.rows()) = cmp_A;
  cmp_b_.head(cmp_b.size()) = cmp_b;
  // 3.44: A⁻ δ ≤ b⁻ − A⁻ r_cmp,r;  3.45: A⁺ (δ + κ) ≤ b⁺ − A⁺ r_cmp,r (shift added per tick).
  A_in_.middleRows(row_cop_, P).middleCols(i_delta_, 2) = cop_A_;
  A_in_.middleRows(row_cmp_, P).middleCols(i_delta_, 2) = cmp_A_;
  A_in_.middleRows(row_cmp_, P).middleCols(i_kappa_, 2) = cmp_A_;
}

void IcpFeedbackQp::set_step_region(int i, const Eigen::Ref<const Eigen::MatrixX2d>& A,
                                    const Eigen::Ref<const Eigen::VectorXd>& b) {
  const int R = settings_.max_region_rows;
  if (i < 0 || i >= N_) {
    fail("IcpFeedbackQp::set_step_region",
         "expected step index in [0, " + std::to_string(N_) + "), got " + std::to_string(i));
  }
  if (A.rows() > R || A.rows() != b.size()) {
    fail("IcpFeedbackQp::set_step_region",
         "expected at most " + std::to_string(R) + " rows with matching b, got " +
             std::to_string(A.rows()) + "/" + std::to_string(b.size()));
  }
  if (!A.allFinite() || !b.allFinite()) {
    fail("IcpFeedbackQp::set_step_region", "expected finite region rows, got NaN or Inf");
  }
  const int r0 = row_regions_ + i * R;
  A_in_.middleRows(r0, R).setZero();
  b_in_.segment(r0, R).setOnes();
  A_in_.middleRows(r0, A.rows()).middleCols(i_steps_ + 2 * i, 2) = A;  // 3.46
  b_in_.segment(r0, b.size()) = b;
}

void IcpFeedbackQp::reset() {
  has_previous_ = false;
  warm_.inequalities.clear();
}

const FeedbackOutput& IcpFeedbackQp::solve(const FeedbackInput& in) {
  if (in.gamma.size() != N_ || in.nominal_steps.rows() != N_) {
    fail("IcpFeedbackQp::solve", "expected gamma and nominal_steps with " + std::to_string(N_) +
                                     " entries/rows, got " + std::to_string(in.gamma.size()) +
                                     " and " + std::to_string(in.nominal_steps.rows()));
  }
  if (!in.dcm.allFinite() || !in.cmp_ref.allFinite() || !in.gamma.allFinite() ||
      !in.b.allFinite() || !in.nominal_steps.allFinite()) {
    fail("IcpFeedbackQp::solve", "expected finite input, got NaN or Inf");
  }
  const FeedbackWeights& w = settings_.weights;
  if (!has_previous_) {
    delta_prev_.setZero();
    steps_prev_ = in.nominal_steps;
  }
  // Linear terms of 3.36, 3.40, 3.41.
  g_.setZero();
  for (int k = 0; k < 2; ++k) {
    g_[i_delta_ + k] = -2.0 * w.cop_reg[k] * delta_prev_[k];
    for (int i = 0; i < N_; ++i) {
      g_[i_steps_ + 2 * i + k] =
          -2.0 * (w.step[k] * in.nominal_steps(i, k) + w.step_reg[k] * steps_prev_(i, k));
    }
  }
  // ICP dynamics rows of 3.34 with this tick's Γ.
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < N_; ++i) A_eq_(k, i_steps_ + 2 * i + k) = w.k_xi[k] * in.gamma[i];
    b_eq_[k] = w.k_xi[k] * (in.dcm[k] - in.b[k]);
  }
  if (!settings_.step_adjustment) {
    const int row = m_eq_ - 2 * N_;
    for (int i = 0; i < N_; ++i) b_eq_.segment<2>(row + 2 * i) = in.nominal_steps.row(i);
  }
  const int P = settings_.max_support_edges;
  b_in_.segment(row_cop_, P).noalias() = cop_b_ - cop_A_ * in.cmp_ref;
  b_in_.segment(row_cmp_, P).noalias() = cmp_b_ - cmp_A_ * in.cmp_ref;

  qp_.setup(H_, g_, A_eq_, b_eq_, A_in_, b_in_, settings_.solver);
  const miqp::ActiveSetResult& r = has_previous_ ? qp_.solve(warm_) : qp_.solve();

  out_.status = r.status;
  out_.iterations = r.iterations;
  out_.objective = r.objective;
  if (r.status != miqp::Status::solved) return out_;
  out_.cop_feedback = r.x.segment<2>(i_delta_);
  out_.angular = r.x.segment<2>(i_kappa_);
  out_.slack = i_eta_ >= 0 ? Eigen::Vector2d(r.x.segment<2>(i_eta_)) : Eigen::Vector2d::Zero();
  out_.cop = in.cmp_ref + out_.cop_feedback;
  out_.cmp = out_.cop + out_.angular;
  for (int i = 0; i < N_; ++i) out_.steps.row(i) = r.x.segment<2>(i_steps_ + 2 * i).transpose();
  // Previous solution for the regularisation (3.40, 3.41) and the next warm start.
  delta_prev_ = out_.cop_feedback;
  steps_prev_ = out_.steps;
  warm_.inequalities.assign(r.active_set.inequalities.begin(), r.active_set.inequalities.end());
  has_previous_ = true;
  return out_;
}

miqp::Problem IcpFeedbackQp::problem() const {
  miqp::DenseProblem d;
  d.P = H_;
  d.q = g_;
  d.A.resize(m_eq_ + m_in_, n_);
  d.A << A_eq_, A_in_;
  d.b.resize(m_eq_ + m_in_);
  d.b << b_eq_, b_in_;
  if (m_eq_ > 0) d.cones.push_back({miqp::ConeType::zero, m_eq_});
  if (m_in_ > 0) d.cones.push_back({miqp::ConeType::nonnegative, m_in_});
  return d.to_sparse();
}

}  // namespace fmpc::wbc
