#pragma once
/// @file whole_body_controller.hpp
/// One control tick of the chapter 5 whole-body controller: from the sensed state and the
/// balance layer's references (desired CMP, swing command, pelvis yaw) to joint torques through
/// WholeBodyQp. It owns the per-leg state machines (Figure 5.5), the touchdown detectors, the
/// swing trajectories (5.4), the toe-off decision (5.5) and the gains and weights of every
/// task; docs/wbc.md lists them.

#include <array>
#include <optional>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/dynamics/walking_control.hpp"
#include "fmpc/wbc/leg_state.hpp"
#include "fmpc/wbc/swing_trajectory.hpp"
#include "fmpc/wbc/toe_off.hpp"
#include "fmpc/wbc/whole_body.hpp"

namespace fmpc::wbc {

/// A PD gain pair.
struct Gains {
  double kp = 0.0;
  double kd = 0.0;
};

struct WholeBodyControllerSettings {
  WbcQpSettings qp;
  LegStateSettings legs;
  SwingSettings swing;
  TouchdownSettings touchdown;
  ToeOffSettings toe_off;
  bool toe_off_enabled = true;
  /// Straight legs (5.8 + the privileged configuration, vertical momentum free) or bent legs
  /// (5.7 with a CoM height PD and no privileged term).
  bool straight_legs = false;
  /// Pelvis and chest yaw from the feet (the mean heading of the stance foot and the swing
  /// foot's reference, or of both feet in double support) instead of WbcReference::pelvis_yaw.
  bool pelvis_yaw_from_feet = false;
  /// A swing whose target is more than step_up_rise above its start is a step up (a stair):
  /// the foot lifts for step_up_lift_fraction of the swing before it moves horizontally, and
  /// the apex is step_up_clearance above the target (swing height = rise / 2 + clearance).
  double step_up_rise = 0.05;
  double step_up_clearance = 0.08;
  double step_up_lift_fraction = 0.3;
  /// A swing whose target is more than step_down_drop below its start is a step down: its
  /// straight-line descent starts after step_down_drop_fraction of the swing, so that the heel
  /// clears the edge it leaves.
  double step_down_drop = 0.05;
  double step_down_drop_fraction = 0.5;

  double momentum_weight = 10.0;          ///< CoM acceleration rows (x, y; z when bent)
  double angular_momentum_weight = 0.05;  ///< k̇ damping (0 leaves it free as 5.7 does)
  double contact_weight = 100.0;          ///< stance feet held
  double swing_weight = 20.0;
  double pelvis_weight = 5.0;
  double chest_weight = 2.0;
  double posture_weight = 1.0;

  Gains height{60.0, 15.0};  ///< CoM height PD (bent legs)
  Gains swing_position{300.0, 35.0};
  Gains swing_orientation{200.0, 28.0};
  Gains pelvis{150.0, 25.0};
  Gains chest{150.0, 25.0};
  Gains posture{100.0, 20.0};
  Gains privileged{60.0, 12.0};  ///< 5.9 (k_d applied with the damping sign)
  /// Stance foot: desired acceleration k_p (pose at contact − pose) − k_d · twist, which holds
  /// the foot where it came down against the simulator's regularized (creeping) friction.
  Gains contact{50.0, 20.0};
  double angular_momentum_damping = 5.0;  ///< desired k̇/m = −d · k/m
};

/// The balance layer's references for one tick (world frame).
struct WbcReference {
  Eigen::Vector2d cmp = Eigen::Vector2d::Zero();  ///< desired CMP
  double omega = 3.2;                             ///< ω of the ICP dynamics 5.2
  double com_height = 0.0;                        ///< desired CoM height (bent legs)
  double pelvis_yaw = 0.0;
  dynamics::StepCommand step;  ///< the swing, if any
  double swing_height = -1.0;  ///< < 0: the settings' height
  /// For the toe-off criteria (5.5.1).
  Eigen::Vector2d desired_icp = Eigen::Vector2d::Zero();
};

/// What the controller reads: the robot's sensors only.
struct WbcSensed {
  double time = 0.0;
  Eigen::VectorXd q;  ///< nq, from the base pose and joint encoders
  Eigen::VectorXd v;  ///< nv, base twist in the base frame, joint rates
  std::array<double, 2> foot_normal_force{0.0, 0.0};  ///< left, right [N]
  std::array<Eigen::Vector2d, 2> foot_cop{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
};

/// Per-tick report.
struct WbcTickInfo {
  std::array<ContactMode, 2> contact{ContactMode::flat, ContactMode::flat};
  std::array<LegState, 2> leg{LegState::straight, LegState::straight};
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector2d icp = Eigen::Vector2d::Zero();
  bool touchdown = false;  ///< a touchdown was detected at this tick
};

class WholeBodyController {
 public:
  /// Shortest time a swing is given to reach its target, from its start or a re-time [s].
  static constexpr double kMinSwingRemaining = 0.05;
  /// The model is borrowed. `nominal_q` is the posture the arms, back and neck hold and the
  /// privileged configuration's non-knee part.
  WholeBodyController(const dynamics::Model& model, const Eigen::VectorXd& nominal_q,
                      const WholeBodyControllerSettings& settings = {});
  /// Both feet down, legs Straight, at time t.
  void reset(double time);
  /// One tick: returns the torques (nj), finite whatever the solve did.
  const Eigen::VectorXd& tick(const WbcSensed& sensed, const WbcReference& ref);

  const WbcSolution& solution() const { return qp_.solution(); }
  const WbcTickInfo& info() const { return info_; }
  /// Measured (steady_clock) wall time of the last tick's QP solve [s]; nothing depends on it.
  double last_qp_seconds() const { return qp_seconds_; }
  /// The swing foot's reference trajectory of the current swing (nullptr in double support).
  const SwingTrajectory* swing() const { return swing_ ? &*swing_ : nullptr; }
  WholeBodyQp& qp() { return qp_; }
  const WholeBodyControllerSettings& settings() const { return settings_; }
  /// Builds (q, v) in the model's conventions from world-frame base readings.
  static void state_from_base(const dynamics::Model& model, const Eigen::Vector3d& position,
                              const Eigen::Quaterniond& orientation,
                              const Eigen::Vector3d& linear_velocity_world,
                              const Eigen::Vector3d& angular_velocity_world,
                              const Eigen::Ref<const Eigen::VectorXd>& joint_position,
                              const Eigen::Ref<const Eigen::VectorXd>& joint_velocity,
                              Eigen::VectorXd& q, Eigen::VectorXd& v);

 private:
  void add_orientation_task(int frame, double yaw, const Gains& g, double weight);
  void update_contacts(const WbcSensed& s, const WbcReference& ref);
  void add_stance_task(dynamics::Side side);
  void add_swing_task(dynamics::Side side, const WbcSensed& s);

  const dynamics::Model& model_;
  WholeBodyControllerSettings settings_;
  WholeBodyQp qp_;
  Eigen::VectorXd nominal_q_;
  std::array<LegStateMachine, 2> legs_;
  std::array<TouchdownDetector, 2> touchdown_;
  std::optional<SwingTrajectory> swing_;
  std::size_t swing_index_ = static_cast<std::size_t>(-1);
  double swing_touchdown_command_ = 0.0;  ///< the reference's touchdown time the swing follows
  dynamics::Side swing_side_ = dynamics::Side::left;
  bool swing_landed_ = false;
  std::array<ContactMode, 2> mode_{ContactMode::flat, ContactMode::flat};
  std::array<bool, 2> anchored_{false, false};
  std::array<dynamics::Transform, 2> anchor_;  ///< sole pose when the foot became flat
  std::array<int, 2> knee_{0, 0}, hip_pitch_{0, 0}, ankle_pitch_{0, 0};
  std::array<int, 2> toe_frame_{0, 0};
  int pelvis_frame_ = 0, chest_frame_ = 0;
  Eigen::VectorXd joint_acc_, joint_w_, vdot_p_;
  WbcTickInfo info_;
  double qp_seconds_ = 0.0;
};

}  // namespace fmpc::wbc
