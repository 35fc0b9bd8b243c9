#pragma once
/// @file whole_body.hpp
/// The momentum-based whole-body QP of dissertation 5.5-5.10, layered the TSID way:
///
///   tasks        MotionTask / JointTask: weighted least-squares objectives ‖W(J v̇ − p)‖²
///                (momentum rate with the selection of 5.7 / 5.8, frame accelerations, posture)
///   constraints  the six floating-base rows of M v̇ + h = Jᵀf + Sᵀτ (the centroidal equation
///                of 5.5 in joint-space form), ρ ≥ ρ_min, joint-acceleration bounds from the
///                position limits
///   formulation  WholeBodyQp: stacks the tasks over x = [v̇; ρ], adds the privileged
///                configuration projected into the task null space (5.9-5.10) and the v̇, ρ
///                regularization
///   solver       miqp::ActiveSetQp started from the previous tick's active set, miqp::Ipm
///                as the fallback
///   map back     τ = RNEA(q, v, v̇) − Jᵀf (joint rows), clamped to the URDF effort limits
///
/// See docs/wbc.md (section "Whole-body QP") for the formulation and its departures from
/// chapter 5.

#include <array>
#include <functional>
#include <vector>

#include <Eigen/Dense>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/miqp/active_set.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/problem.hpp"
#include "fmpc/wbc/contact.hpp"

namespace fmpc::wbc {

/// Settings of the QP formulation and its solvers.
struct WbcQpSettings {
  FrictionSettings friction;
  double vdot_weight = 1e-3;       ///< J_v̇ of 5.5: ‖v̇‖² weight (keeps H positive definite)
  double rho_weight = 1e-5;        ///< J_ρ of 5.5: ‖ρ‖² weight
  double privileged_weight = 1.0;  ///< Q_p of 5.10 (per joint, scalar)
  /// Rank tolerance of the task Jacobian's column-pivoted QR, relative to its largest pivot.
  double null_space_tol = 1e-6;
  /// Joint-acceleration bounds: the acceleration that stops at the position limit within this
  /// horizon, v̇ ≤ 2(q_max − q − v T)/T² (and the mirror for the lower limit) [s].
  double limit_horizon = 0.05;
  double max_joint_acceleration = 400.0;  ///< |v̇_j| cap of those bounds [rad/s²]
  bool ipm_fallback = true;               ///< solve with miqp::Ipm when the active set fails
  int max_hold_ticks = 5;     ///< failed ticks that keep the previous torques before damping
  double hold_damping = 5.0;  ///< τ = −d v of the joints once the hold has run out [N m s/rad]
  bool clamp_torques = true;  ///< clamp τ to the URDF effort limits
  miqp::ActiveSetSettings active_set;
  miqp::IpmSettings ipm;
};

/// A motion objective of up to six rows: ½ Σ_r w_r (J_r v̇ − p_r)² (so the QP's ½xᵀHx + gᵀx is
/// half of 5.5's objective). J_r and p_r are filled by the WholeBodyQp::add_* helpers.
struct MotionTask {
  int rows = 0;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;  ///< 6 x nv, first `rows` used
  Eigen::Matrix<double, 6, 1> p = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> weight = Eigen::Matrix<double, 6, 1>::Zero();
  /// Part of J_task of 5.10 (the privileged term is projected into its null space).
  bool in_task_jacobian = true;
};

/// Outcome of a tick.
enum class WbcStatus {
  solved,           ///< the active set solved the QP
  solved_fallback,  ///< the active set failed, the interior point solved it
  held,             ///< both failed: the previous torques are kept (counted)
  damped,           ///< failed for longer than max_hold_ticks: joint damping torques
};
const char* to_string(WbcStatus s);

/// Result of WholeBodyQp::solve(). Vectors are sized at construction.
struct WbcSolution {
  WbcStatus status = WbcStatus::held;
  miqp::Status qp_status = miqp::Status::numerical_error;  ///< of the active set
  Eigen::VectorXd vdot;                                    ///< nv
  Eigen::VectorXd rho;                                     ///< 2 · kPointsPerFoot · edges
  Eigen::VectorXd tau;                                     ///< nj joint torques (clamped)
  Eigen::VectorXd tau_unclamped;                           ///< nj, before clamping
  /// World force and position of every contact point (left foot's four, then the right's).
  std::array<Eigen::Vector3d, 2 * kPointsPerFoot> force;
  std::array<Eigen::Vector3d, 2 * kPointsPerFoot> point;
  std::array<bool, 2 * kPointsPerFoot> point_active{};
  int clamped_joints = 0;      ///< joints whose torque hit its limit this tick
  int iterations = 0;          ///< active-set working-set changes
  int failed_in_a_row = 0;     ///< consecutive failed ticks (0 after a success)
  bool hot_started = false;    ///< started from the previous tick's active set
  double base_residual = 0.0;  ///< ‖τ_base‖∞ of RNEA − Jᵀf (the floating-base rows' error)
};

/// Callbacks around the QP stage of WholeBodyQp::solve() (the reduced QP's assembly, the active
/// set's setup or update and its warm-started solve; not the inverse dynamics), for a
/// benchmark's timer. Empty by default.
struct WbcQpHooks {
  std::function<void()> before;
  std::function<void()> after;
};

/// The QP of one control tick. Construction allocates; update_state, the add_* helpers and
/// solve() reuse that storage (see docs/wbc.md for what still allocates).
class WholeBodyQp {
 public:
  /// Maximum number of MotionTasks per tick.
  static constexpr int kMaxTasks = 16;

  /// The model is borrowed and must outlive this object. Throws std::invalid_argument for
  /// invalid settings or a model without the foot frames (l_sole, l_sole_fl, ..., l_toe).
  explicit WholeBodyQp(const dynamics::Model& model, const WbcQpSettings& settings = {});

  // ---- stage 1 of a tick: the state
  /// Kinematics and dynamics at (q, v): placements, J̇v, M (CRBA), h (nonlinear effects), the
  /// centroidal map and its bias, the sole Jacobians. Clears the tasks and the privileged term
  /// and sets both feet to ContactMode::none. Throws std::invalid_argument on wrong sizes.
  void update_state(const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Ref<const Eigen::VectorXd>& v);

  // ---- stage 2: contacts and tasks
  /// Contact mode of a foot and the ground normal at it (world, unit).
  void set_contact(dynamics::Side side, ContactMode mode,
                   const Eigen::Vector3d& normal = Eigen::Vector3d::UnitZ());
  /// Linear momentum rate objective, per unit mass (the CoM acceleration c̈ = (A_lin v̇ + Ȧv)/m):
  /// rows with weight > 0 are kept, so weight (w, w, 0) is the selection of 5.8 and (w, w, w)
  /// that of 5.7. `com_acceleration` is the desired c̈.
  void add_linear_momentum_task(const Eigen::Vector3d& com_acceleration,
                                const Eigen::Vector3d& weight);
  /// Angular momentum rate about the CoM, per unit mass (5.5's k̇; 5.7 leaves it free, so this
  /// is off unless a weight is given). Not part of J_task.
  void add_angular_momentum_task(const Eigen::Vector3d& rate_per_mass,
                                 const Eigen::Vector3d& weight);
  /// Frame acceleration objective: rows `axes` (k x 6, world-aligned [linear; angular]
  /// directions at the frame origin) of the classical acceleration of the frame equal
  /// `acceleration` (k). `base_scale` multiplies the six floating-base columns of J (5.13's α).
  void add_frame_task(int frame, const Eigen::Ref<const Eigen::MatrixXd>& axes,
                      const Eigen::Ref<const Eigen::VectorXd>& acceleration,
                      const Eigen::Ref<const Eigen::VectorXd>& weight, double base_scale = 1.0,
                      bool in_task_jacobian = true);
  /// Full six-row frame acceleration [linear; angular] (world-aligned).
  void add_frame_task(int frame, const Eigen::Matrix<double, 6, 1>& acceleration,
                      const Eigen::Matrix<double, 6, 1>& weight, double base_scale = 1.0);
  /// Joint acceleration objectives (posture): per joint j a desired v̇_{6+j} with weight
  /// weight[j] (0: no objective). Rows with weight > 0 enter J_task.
  void set_joint_task(const Eigen::Ref<const Eigen::VectorXd>& acceleration,
                      const Eigen::Ref<const Eigen::VectorXd>& weight);
  /// The privileged accelerations v̇_p (nv, 5.9) projected into the null space of J_task
  /// (5.10). Off until set in a tick.
  void set_privileged(const Eigen::Ref<const Eigen::VectorXd>& vdot_privileged);

  // ---- stage 3: solve and map back
  /// Builds and solves the QP and computes the torques. Never throws for a failed solve: the
  /// status says what happened and the torques are finite.
  const WbcSolution& solve();

  /// The current tick's QP as a miqp::Problem (x = [v̇; ρ], the equality rows as a zero cone,
  /// the inequalities as a nonnegative cone), for the peers and the fallback. Valid after
  /// solve() (which assembles it) or assemble().
  miqp::Problem problem() const;
  /// Assembles H, g and the constraints of the current tick without solving.
  void assemble();
  /// Drops the hot-start state (the next solve starts cold).
  void reset();
  /// Installs (or, with empty functions, removes) the timing callbacks of the QP stage.
  void set_qp_hooks(WbcQpHooks hooks) { hooks_ = std::move(hooks); }

  // ---- inspection
  const dynamics::Model& model() const { return model_; }
  const dynamics::Data& data() const { return data_; }
  const WbcQpSettings& settings() const { return settings_; }
  int num_vars() const { return n_; }
  int num_rho() const { return nrho_; }
  const FootGeometry& foot(dynamics::Side side) const { return feet_[index(side)]; }
  /// The task Jacobian J_task of 5.10 of the current tick (rows used) and its null-space
  /// projector N = I − J⁺J (valid after assemble / solve with a privileged term).
  Eigen::MatrixXd task_jacobian() const { return Jt_.topRows(jt_rows_); }
  const Eigen::MatrixXd& null_space_projector() const { return N_; }
  /// Computes N = I − J⁺J for J_task from a column-pivoted (rank-revealing) QR: of the motion
  /// rows' transpose on the columns without a posture row (a posture row is a unit row, so the
  /// null space has no component on its joint).
  void compute_null_space();
  int task_jacobian_rank() const { return jt_rank_; }
  const Eigen::MatrixXd& hessian() const { return H_; }
  const Eigen::VectorXd& gradient() const { return g_; }
  const Eigen::MatrixXd& A_eq() const { return A_eq_; }
  const Eigen::VectorXd& b_eq() const { return b_eq_; }
  const Eigen::MatrixXd& A_in() const { return A_in_; }
  const Eigen::VectorXd& b_in() const { return b_in_; }
  /// Generalized contact force map G (nv x nρ): Jᵀf = G ρ.
  const Eigen::MatrixXd& contact_map() const { return G_; }
  const WbcSolution& solution() const { return sol_; }
  /// Sole Jacobian (6 x nv, world-aligned at the sole origin) after update_state.
  const Eigen::MatrixXd& sole_jacobian(dynamics::Side side) const { return Jsole_[index(side)]; }

 private:
  static int index(dynamics::Side s) { return s == dynamics::Side::left ? 0 : 1; }
  MotionTask& next_task();
  void build_contacts();
  void build_hessian();
  void build_bounds();
  void map_back(const Eigen::Ref<const Eigen::VectorXd>& x);
  void fail_tick();
  void reduce();
  bool solve_reduced();

  const dynamics::Model& model_;
  dynamics::Data data_;
  dynamics::Data rnea_data_;
  WbcQpSettings settings_;
  int nv_ = 0, nj_ = 0, nrho_ = 0, n_ = 0, m_in_ = 0;
  Eigen::Matrix3Xd beta_ref_;  // pyramid edges about +z

  std::array<FootGeometry, 2> feet_;
  std::array<ContactMode, 2> mode_{ContactMode::none, ContactMode::none};
  std::array<Eigen::Vector3d, 2> normal_;
  std::array<Eigen::MatrixXd, 2> Jsole_;
  std::array<Eigen::Matrix<double, 6, 1>, 2> sole_jdv_;

  Eigen::VectorXd q_, v_;
  std::array<MotionTask, kMaxTasks> tasks_;
  int ntasks_ = 0;
  Eigen::VectorXd joint_acc_, joint_weight_;
  bool has_privileged_ = false;
  Eigen::VectorXd vdot_p_;

  // Null space (5.10).
  Eigen::MatrixXd Jt_;  // rows: every task row in J_task, padded with zeros
  int jt_rows_ = 0;
  int jt_rank_ = 0;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr_;
  Eigen::MatrixXd Q_, N_;
  // The null space is computed on the columns without a posture row (compute_null_space):
  // their indices, the transposed motion rows on them and the projector there.
  std::vector<int> free_cols_;
  int nfree_ = 0;
  Eigen::MatrixXd At_, NF_;
  Eigen::VectorXd qr_work_, scratch_;

  // QP data. Jw_: the motion rows scaled by √w, stacked for one rank-k update of H.
  Eigen::MatrixXd Jw_;
  Eigen::MatrixXd H_, A_eq_, A_in_, G_;
  Eigen::VectorXd g_, b_eq_, b_in_;
  miqp::ActiveSetQp qp_;
  std::vector<int> warm_;  // previous working set, rows of the full A_in_
  bool has_warm_ = false;

  // The QP the active set solves: v̇ and the ρ of the points in contact only. The ρ of a point
  // without contact has no equality column, no gradient and a diagonal Hessian entry, so it is
  // zero at the full QP's optimum; leaving it out (16 of the 68 variables in single support)
  // gives the same optimum from a smaller factorization. Storage sized for the full QP.
  int nr_ = 0, mr_in_ = 0;
  Eigen::MatrixXd Hr_, Aeqr_, Ainr_;
  Eigen::VectorXd gr_, binr_, x_full_;
  std::vector<int> rho_cols_;  // full ρ index of each reduced ρ variable
  std::vector<int> rho_pos_;   // reduced position of each full ρ (-1: left out)
  std::vector<int> warm_r_;    // warm set in the reduced rows
  // The active set holds the inequality normals of the current layout (the kept ρ): the next
  // tick with the same layout only replaces H, g, the equalities and the right-hand sides.
  bool layout_valid_ = false;
  Eigen::VectorXd tau_full_;
  WbcQpHooks hooks_;

  WbcSolution sol_;
};

}  // namespace fmpc::wbc
