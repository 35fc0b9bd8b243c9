#pragma once
/// @file feedback_qp.hpp
/// ICP feedback QP with CoP feedback δ, angular momentum κ and step adjustment (dissertation
/// 3.4.3-3.4.5, eqs. 3.30-3.46). Decision vector x = [δ (2), κ (2), r_f,1..N (2N), η (2, only
/// with the slack)]:
///
///   minimize   Σ‖r_f,i − r_f,r,i‖²_Q_f + Σ‖r_f,i − r_f,p,i‖²_Q_f,p + ‖δ‖²_R_δ
///              + ‖δ − δ_p‖²_R_δ,p + ‖κ‖²_R_κ + ‖η‖²_Q_η                          (3.35-3.41)
///   subject to δ + κ = K (ξ − Σ Γ_i r_f,i − b − η)                                 (3.34)
///              A⁻ (r_cmp,r + δ) ≤ b⁻          CoP in the shrunk support polygon     (3.44)
///              A⁺ (r_cmp,r + δ + κ) ≤ b⁺      CMP in the expanded support polygon   (3.45)
///              A_r,i r_f,i ≤ b_r,i            step i in its reach / convex region   (3.46)
///
/// Γ_i and b come from PlanInversion (3.19) or from the simple adjustment (γ, 3.28). Since Γ
/// changes every tick, the QP is set up again each tick with unchanged sizes (no heap
/// allocation) and warm-started from the previous tick's active set. Polygon and region rows
/// are stored in fixed-capacity blocks padded with inactive rows 0ᵀx ≤ 1.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "fmpc/miqp/active_set.hpp"
#include "fmpc/miqp/problem.hpp"
#include "fmpc/miqp/status.hpp"

namespace fmpc::wbc {

/// Gains and diagonal weights (x, y) of the feedback QP.
struct FeedbackWeights {
  Eigen::Vector2d k_xi{2.5, 2.5};        ///< K = diag(k_ξ) of 3.9 (k_ξ = k_p + 1)
  Eigen::Vector2d cop{1.0, 1.0};         ///< R_δ (3.37)
  Eigen::Vector2d cop_reg{1e-3, 1e-3};   ///< R_δ,p (3.41)
  Eigen::Vector2d angular{20.0, 20.0};   ///< R_κ (3.38)
  Eigen::Vector2d step{200.0, 200.0};    ///< Q_f (3.36), the same for every step
  Eigen::Vector2d step_reg{1e-3, 1e-3};  ///< Q_f,p (3.40)
  Eigen::Vector2d slack{1e6, 1e6};       ///< Q_η (3.39)
};

/// Structure of the feedback QP, fixed at construction.
struct FeedbackQpSettings {
  int num_steps = 1;             ///< N upcoming steps that may be adjusted (0: none)
  bool use_slack = true;         ///< η variant; false: the faster variant without η
  bool angular_momentum = true;  ///< false: κ = 0 (equality rows)
  bool cop_feedback = true;      ///< false: δ = 0 (only κ and steps act)
  bool step_adjustment = true;   ///< false: r_f,i = r_f,r,i (equality rows)
  int max_support_edges = 8;     ///< row capacity of each support polygon block
  int max_region_rows = 8;       ///< row capacity of each step's region block
  FeedbackWeights weights;
  miqp::ActiveSetSettings solver;
  /// Throws std::invalid_argument ("expected ..., got ...") naming the bad field.
  void validate() const;
};

/// Per-tick data of the feedback QP.
struct FeedbackInput {
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();      ///< measured ICP ξ
  Eigen::Vector2d cmp_ref = Eigen::Vector2d::Zero();  ///< reference CMP r_cmp,r
  Eigen::VectorXd gamma;                              ///< Γ_1..Γ_N (size N)
  Eigen::Vector2d b = Eigen::Vector2d::Zero();        ///< b of 3.19 / 3.28
  Eigen::MatrixX2d nominal_steps;                     ///< r_f,r,i, one row per step (N x 2)
};

/// Solution of one tick.
struct FeedbackOutput {
  miqp::Status status = miqp::Status::numerical_error;
  Eigen::Vector2d cop_feedback = Eigen::Vector2d::Zero();  ///< δ
  Eigen::Vector2d angular = Eigen::Vector2d::Zero();       ///< κ
  Eigen::Vector2d slack = Eigen::Vector2d::Zero();         ///< η
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();           ///< r_cop,d = r_cmp,r + δ
  Eigen::Vector2d cmp = Eigen::Vector2d::Zero();           ///< r_cmp,d = r_cmp,r + δ + κ
  Eigen::MatrixX2d steps;                                  ///< adjusted r_f,i (N x 2)
  int iterations = 0;
  double objective = 0.0;  ///< ½xᵀHx + gᵀx (without the constant)
};

/// The feedback QP of 3.34-3.46 solved by miqp::ActiveSetQp once per control tick.
class IcpFeedbackQp {
 public:
  /// Validates the settings and allocates every buffer; support and regions start unbounded.
  explicit IcpFeedbackQp(const FeedbackQpSettings& settings);

  /// Rows of the CoP polygon S⁻ (3.44) and the CMP polygon S⁺ (3.45), A p ≤ b (k x 2, k ≤
  /// max_support_edges; 0 rows: no constraint). No allocation.
  void set_support(const Eigen::Ref<const Eigen::MatrixX2d>& cop_A,
                   const Eigen::Ref<const Eigen::VectorXd>& cop_b,
                   const Eigen::Ref<const Eigen::MatrixX2d>& cmp_A,
                   const Eigen::Ref<const Eigen::VectorXd>& cmp_b);
  /// Region rows of step i (3.46): A r_f,i ≤ b. No allocation.
  void set_step_region(int i, const Eigen::Ref<const Eigen::MatrixX2d>& A,
                       const Eigen::Ref<const Eigen::VectorXd>& b);
  /// Forget the previous solution (δ_p = 0, r_f,p = nominal on the next tick, cold start).
  void reset();

  /// Builds and solves this tick's QP, warm-started from the previous active set. No heap
  /// allocation after the first call with the same N. Throws std::invalid_argument on sizes.
  const FeedbackOutput& solve(const FeedbackInput& input);

  /// The QP of the last solve: ½xᵀHx + gᵀx, A_eq x = b_eq, A_in x ≤ b_in.
  const Eigen::MatrixXd& hessian() const { return H_; }
  const Eigen::VectorXd& gradient() const { return g_; }
  const Eigen::MatrixXd& a_eq() const { return A_eq_; }
  const Eigen::VectorXd& b_eq() const { return b_eq_; }
  const Eigen::MatrixXd& a_in() const { return A_in_; }
  const Eigen::VectorXd& b_in() const { return b_in_; }
  /// The last QP as a miqp::Problem (zero and nonnegative cones), for peer solvers.
  miqp::Problem problem() const;
  /// Raw solver result of the last solve (x, multipliers, active set).
  const miqp::ActiveSetResult& raw_result() const { return qp_.result(); }
  const FeedbackQpSettings& settings() const { return settings_; }
  int num_vars() const { return n_; }

 private:
  void build_hessian();

  FeedbackQpSettings settings_;
  int N_ = 0, n_ = 0, m_eq_ = 0, m_in_ = 0;
  int i_delta_ = 0, i_kappa_ = 2, i_steps_ = 4, i_eta_ = -1;
  int row_cop_ = 0, row_cmp_ = 0, row_regions_ = 0;
  Eigen::MatrixXd H_, A_eq_, A_in_;
  Eigen::VectorXd g_, b_eq_, b_in_;
  Eigen::MatrixX2d cop_A_, cmp_A_;  // padded polygon rows
  Eigen::VectorXd cop_b_, cmp_b_;
  miqp::ActiveSetQp qp_;
  miqp::ActiveSet warm_;
  bool has_previous_ = false;
  Eigen::Vector2d delta_prev_ = Eigen::Vector2d::Zero();
  Eigen::MatrixX2d steps_prev_;
  FeedbackOutput out_;
};

}  // namespace fmpc::wbc
