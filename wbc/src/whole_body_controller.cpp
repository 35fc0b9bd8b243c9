#include "fmpc/wbc/whole_body_controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include <Eigen/Geometry>

namespace fmpc::wbc {

namespace {
using dynamics::Side;
constexpr std::array<Side, 2> kSides{Side::left, Side::right};
int idx(Side s) { return s == Side::left ? 0 : 1; }

Eigen::Matrix3d yaw_rotation(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// World rotation vector e with exp([e]x) R = R_d (the orientation error, world axes).
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_d, const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R_d * R.transpose());
  return aa.angle() * aa.axis();
}

double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }
}  // namespace

WholeBodyController::WholeBodyController(const dynamics::Model& model,
                                         const Eigen::VectorXd& nominal_q,
                                         const WholeBodyControllerSettings& settings)
    : model_(model),
      settings_(settings),
      qp_(model, settings.qp),
      nominal_q_(nominal_q),
      legs_{LegStateMachine(settings.legs), LegStateMachine(settings.legs)},
      touchdown_{TouchdownDetector(settings.touchdown), TouchdownDetector(settings.touchdown)} {
  if (nominal_q.size() != model.nq) {
    throw std::invalid_argument("WholeBodyController: nominal_q: expected size " +
                                std::to_string(model.nq) + ", got " +
                                std::to_string(nominal_q.size()));
  }
  knee_ = {model.joint_index("l_leg_kny"), model.joint_index("r_leg_kny")};
  hip_pitch_ = {model.joint_index("l_leg_hpy"), model.joint_index("r_leg_hpy")};
  ankle_pitch_ = {model.joint_index("l_leg_aky"), model.joint_index("r_leg_aky")};
  toe_frame_ = {model.frame_id("l_toe"), model.frame_id("r_toe")};
  pelvis_frame_ = model.frame_id("pelvis");
  chest_frame_ = model.frame_id("torso");
  joint_acc_ = Eigen::VectorXd::Zero(model.njoints());
  joint_w_ = Eigen::VectorXd::Zero(model.njoints());
  vdot_p_ = Eigen::VectorXd::Zero(model.nv);
  reset(0.0);
}

void WholeBodyController::reset(double time) {
  for (LegStateMachine& l : legs_) l.reset(LegState::straight, time);
  swing_.reset();
  swing_index_ = static_cast<std::size_t>(-1);
  swing_landed_ = false;
  mode_ = {ContactMode::flat, ContactMode::flat};
  anchored_ = {false, false};
  qp_.reset();
}

void WholeBodyController::state_from_base(const dynamics::Model& model,
                                          const Eigen::Vector3d& position,
                                          const Eigen::Quaterniond& orientation,
                                          const Eigen::Vector3d& linear_velocity_world,
                                          const Eigen::Vector3d& angular_velocity_world,
                                          const Eigen::Ref<const Eigen::VectorXd>& joint_position,
                                          const Eigen::Ref<const Eigen::VectorXd>& joint_velocity,
                                          Eigen::VectorXd& q, Eigen::VectorXd& v) {
  q.resize(model.nq);
  v.resize(model.nv);
  const Eigen::Quaterniond o = orientation.normalized();
  q.head<3>() = position;
  q.segment<4>(3) = Eigen::Vector4d(o.w(), o.x(), o.y(), o.z());
  q.tail(model.njoints()) = joint_position;
  const Eigen::Matrix3d R = o.toRotationMatrix();
  // The model's base twist is in the base frame.
  v.head<3>() = R.transpose() * linear_velocity_world;
  v.segment<3>(3) = R.transpose() * angular_velocity_world;
  v.tail(model.njoints()) = joint_velocity;
}

void WholeBodyController::add_orientation_task(int frame, double yaw, const Gains& g,
                                               double weight) {
  const dynamics::Data& d = qp_.data();
  const dynamics::Transform X = dynamics::frame_placement(model_, d, frame);
  const Eigen::Vector3d w =
      dynamics::frame_velocity(model_, d, frame, dynamics::ReferenceFrame::local_world_aligned)
          .tail<3>();
  const Eigen::Vector3d acc = g.kp * rotation_error(yaw_rotation(yaw), X.R) - g.kd * w;
  Eigen::Matrix<double, 3, 6> axes = Eigen::Matrix<double, 3, 6>::Zero();
  axes.rightCols<3>().setIdentity();
  qp_.add_frame_task(frame, axes, acc, Eigen::Vector3d::Constant(weight));
}

void WholeBodyController::add_stance_task(Side side) {
  const dynamics::Data& d = qp_.data();
  const int f = idx(side);
  const int sole = qp_.foot(side).sole_frame;
  const double c = settings_.contact.kd;
  const double w = settings_.contact_weight;
  if (mode_[static_cast<std::size_t>(f)] == ContactMode::toe_off) {
    // 5.5.2: the toe line's point held in the world, the foot's roll and yaw (sole axes)
    // held, its pitch left to the QP.
    const int toe = toe_frame_[static_cast<std::size_t>(f)];
    const Eigen::Matrix<double, 6, 1> tw =
        dynamics::frame_velocity(model_, d, toe, dynamics::ReferenceFrame::local_world_aligned);
    Eigen::Matrix<double, 3, 6> lin = Eigen::Matrix<double, 3, 6>::Zero();
    lin.leftCols<3>().setIdentity();
    qp_.add_frame_task(toe, lin, -c * tw.head<3>(), Eigen::Vector3d::Constant(w));
    const Eigen::Matrix3d R = dynamics::frame_placement(model_, d, sole).R;
    Eigen::Matrix<double, 2, 6> ang = Eigen::Matrix<double, 2, 6>::Zero();
    ang.block<1, 3>(0, 3) = R.col(0).transpose();
    ang.block<1, 3>(1, 3) = R.col(2).transpose();
    const Eigen::Vector2d wv(R.col(0).dot(tw.tail<3>()), R.col(2).dot(tw.tail<3>()));
    qp_.add_frame_task(sole, ang, -c * wv, Eigen::Vector2d::Constant(w));
    return;
  }
  const Eigen::Matrix<double, 6, 1> tw =
      dynamics::frame_velocity(model_, d, sole, dynamics::ReferenceFrame::local_world_aligned);
  const dynamics::Transform X = dynamics::frame_placement(model_, d, sole);
  const std::size_t fi = static_cast<std::size_t>(f);
  if (!anchored_[fi]) {
    anchor_[fi] = X;
    anchored_[fi] = true;
  }
  Eigen::Matrix<double, 6, 1> acc = -c * tw;
  acc.head<3>() += settings_.contact.kp * (anchor_[fi].p - X.p);
  acc.tail<3>() += settings_.contact.kp * rotation_error(anchor_[fi].R, X.R);
  qp_.add_frame_task(sole, acc, Eigen::Matrix<double, 6, 1>::Constant(w));
}

void WholeBodyController::add_swing_task(Side side, const WbcSensed& s) {
  const dynamics::Data& d = qp_.data();
  const int sole = qp_.foot(side).sole_frame;
  const SwingSample r = swing_->sample(s.time);
  const dynamics::Transform X = dynamics::frame_placement(model_, d, sole);
  const Eigen::Matrix<double, 6, 1> tw =
      dynamics::frame_velocity(model_, d, sole, dynamics::ReferenceFrame::local_world_aligned);
  const Gains& gp = settings_.swing_position;
  const Gains& go = settings_.swing_orientation;
  Eigen::Matrix<double, 6, 1> acc;
  acc.head<3>() = r.acceleration + gp.kp * (r.position - X.p) + gp.kd * (r.velocity - tw.head<3>());
  const Eigen::Vector3d w_d(0.0, 0.0, r.yaw_rate);
  acc.tail<3>() = Eigen::Vector3d(0.0, 0.0, r.yaw_acceleration) +
                  go.kp * rotation_error(yaw_rotation(r.yaw), X.R) + go.kd * (w_d - tw.tail<3>());
  const double t_late = s.time - swing_->end_time();
  const double weight = settings_.swing_weight * late_swing_weight_factor(t_late, settings_.swing);
  // 5.13: α scales the floating-base columns early in the swing.
  const double alpha = lift_off_alpha(swing_->fraction(s.time), settings_.swing);
  qp_.add_frame_task(sole, acc, Eigen::Matrix<double, 6, 1>::Constant(weight), alpha);
}

void WholeBodyController::update_contacts(const WbcSensed& s, const WbcReference& ref) {
  info_.touchdown = false;
  const dynamics::Data& d = qp_.data();
  // Swing start: the commanded step's lift-off time has come and it is a new step.
  if (ref.step.active && !swing_ && s.time >= ref.step.lift_off_time &&
      ref.step.index != swing_index_) {
    const Side side = ref.step.side;
    const dynamics::Transform X = dynamics::frame_placement(model_, d, qp_.foot(side).sole_frame);
    dynamics::FootPose start;
    start.position = X.p;
    start.yaw = yaw_of(X.R);
    SwingSettings ss = settings_.swing;
    if (ref.swing_height >= 0.0) ss.height = ref.swing_height;
    // The height the foot leaves from: its toe line after a toe-off (the sole origin is then
    // lifted with the heel), else its sole.
    const std::size_t fs = static_cast<std::size_t>(idx(side));
    const double ground = mode_[fs] == ContactMode::toe_off
                              ? dynamics::frame_placement(model_, d, toe_frame_[fs]).p.z()
                              : start.position.z();
    const double rise = ref.step.target.position.z() - ground;
    if (rise > settings_.step_up_rise) {
      // The bump rides on the straight line between the ends, so its apex at mid-swing is
      // rise / 2 + height above the start.
      ss.height = std::max(ss.height, 0.5 * rise + settings_.step_up_clearance);
      ss.lift_fraction = std::max(ss.lift_fraction, settings_.step_up_lift_fraction);
    } else if (-rise > settings_.step_down_drop) {
      ss.drop_fraction = std::max(ss.drop_fraction, settings_.step_down_drop_fraction);
    }
    const double t1 = std::max(ref.step.touchdown_time, s.time + kMinSwingRemaining);
    swing_.emplace(start, ref.step.target, s.time, t1, ss);
    swing_touchdown_command_ = ref.step.touchdown_time;
    swing_index_ = ref.step.index;
    swing_side_ = side;
    touchdown_[static_cast<std::size_t>(idx(side))].arm(s.time);
    mode_[static_cast<std::size_t>(idx(side))] = ContactMode::none;
  }
  if (swing_) {
    if (ref.step.active && ref.step.index == swing_index_) {
      // A re-timed touchdown (the ICP feedback's swing speed-up, an MPC's re-planned timing)
      // moves the end of the swing in time; the re-scaled swing fraction then arms the
      // touchdown detector and drives α (5.13), and the 5.4.2 schedule counts from it.
      if (ref.step.touchdown_time != swing_touchdown_command_) {
        // At least kMinSwingRemaining from now, but that floor never delays the touchdown the
        // swing already has (a command inside it keeps the current one).
        const double cmd = ref.step.touchdown_time;
        const double floor = s.time + kMinSwingRemaining;
        const double t1 = cmd < swing_->end_time()
                              ? std::max(cmd, std::min(swing_->end_time(), floor))
                              : std::max(cmd, floor);
        if (t1 > s.time) swing_->retime(t1, s.time);
        swing_touchdown_command_ = cmd;
      }
      // A re-planned touchdown (step adjustment) moves the end of the swing.
      swing_->retarget(ref.step.target, s.time);
    }
    const int f = idx(swing_side_);
    // Touchdown from the sensed force, once the foot has had time to leave the ground.
    if (swing_->fraction(s.time) > 0.5 &&
        touchdown_[static_cast<std::size_t>(f)].update(
            s.time, s.foot_normal_force[static_cast<std::size_t>(f)])) {
      info_.touchdown = true;
      mode_[static_cast<std::size_t>(f)] = ContactMode::flat;
      swing_.reset();
    }
  }
  // Toe-off (5.5.1) of the trailing foot in the transfer before its swing.
  if (settings_.toe_off_enabled && !swing_ && ref.step.active && ref.step.index != swing_index_) {
    const Side trailing = ref.step.side;
    const int ft = idx(trailing);
    if (mode_[static_cast<std::size_t>(ft)] == ContactMode::flat) {
      ToeOffInput in;
      const dynamics::Transform Xt =
          dynamics::frame_placement(model_, d, qp_.foot(trailing).sole_frame);
      const dynamics::Transform Xl =
          dynamics::frame_placement(model_, d, qp_.foot(dynamics::opposite(trailing)).sole_frame);
      in.trailing.position = Xt.p;
      in.trailing.yaw = yaw_of(Xt.R);
      in.leading.position = Xl.p;
      in.leading.yaw = yaw_of(Xl.R);
      in.desired_icp = ref.desired_icp;
      in.icp = info_.icp;
      in.trailing_cop = s.foot_cop[static_cast<std::size_t>(ft)];
      in.desired_cmp = ref.cmp;
      in.trailing_knee = s.q[7 + knee_[static_cast<std::size_t>(ft)]];
      if (toe_off_check(in, qp_.foot(trailing), qp_.foot(dynamics::opposite(trailing)),
                        settings_.toe_off)
              .ok()) {
        mode_[static_cast<std::size_t>(ft)] = ContactMode::toe_off;
      }
    }
  }
}

const Eigen::VectorXd& WholeBodyController::tick(const WbcSensed& s, const WbcReference& ref) {
  qp_.update_state(s.q, s.v);
  if (!s.q.allFinite() || !s.v.allFinite()) return qp_.solve().tau;  // held / damped
  const dynamics::Data& d = qp_.data();
  info_.com = d.com;
  info_.com_velocity = d.vcom;
  info_.icp = d.com.head<2>() + d.vcom.head<2>() / ref.omega;

  update_contacts(s, ref);
  // Leg states (Figure 5.5).
  for (Side side : kSides) {
    const int f = idx(side);
    const bool mine = swing_ && swing_side_ == side;
    const bool other = swing_ && swing_side_ != side;
    const double frac = swing_ ? swing_->fraction(s.time) : 0.0;
    LegPhase p{s.time,
               mine,
               mine ? frac : 0.0,
               other,
               other ? frac : 0.0,
               info_.touchdown && side == swing_side_};  // the foot that just landed
    legs_[static_cast<std::size_t>(f)].update(p);
    info_.leg[static_cast<std::size_t>(f)] = legs_[static_cast<std::size_t>(f)].state();
    info_.contact[static_cast<std::size_t>(f)] = mode_[static_cast<std::size_t>(f)];
  }

  for (Side side : kSides) {
    const std::size_t f = static_cast<std::size_t>(idx(side));
    if (mode_[f] != ContactMode::flat) anchored_[f] = false;
    qp_.set_contact(side, mode_[f]);
  }
  // Momentum (5.6 with 5.7, or 5.8 for straight legs): the CoM acceleration of the ICP
  // dynamics with the desired CMP, c̈ = ω²(c − r_cmp).
  const double w2 = ref.omega * ref.omega;
  Eigen::Vector3d cdd;
  cdd.head<2>() = w2 * (d.com.head<2>() - ref.cmp);
  cdd.z() = settings_.height.kp * (ref.com_height - d.com.z()) - settings_.height.kd * d.vcom.z();
  const double wm = settings_.momentum_weight;
  qp_.add_linear_momentum_task(cdd, Eigen::Vector3d(wm, wm, settings_.straight_legs ? 0.0 : wm));
  if (settings_.angular_momentum_weight > 0.0) {
    const double m = model_.total_mass();
    qp_.add_angular_momentum_task(-settings_.angular_momentum_damping * d.hg.tail<3>() / m,
                                  Eigen::Vector3d::Constant(settings_.angular_momentum_weight));
  }
  for (Side side : kSides) {
    const ContactMode mode = mode_[static_cast<std::size_t>(idx(side))];
    if (mode == ContactMode::none && swing_) {
      add_swing_task(side, s);
    } else {
      add_stance_task(side);
    }
  }
  const double t_late = swing_ ? s.time - swing_->end_time() : 0.0;
  double pelvis_yaw = ref.pelvis_yaw;
  if (settings_.pelvis_yaw_from_feet) {
    // The mean heading (of unit vectors, so that it is right across ±π) of the two feet, the
    // swing foot's taken from its reference so that the pelvis turns with the swing.
    Eigen::Vector2d heading = Eigen::Vector2d::Zero();
    for (Side side : kSides) {
      const double yaw =
          swing_ && swing_side_ == side
              ? swing_->sample(s.time).yaw
              : yaw_of(dynamics::frame_placement(model_, d, qp_.foot(side).sole_frame).R);
      heading += Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
    }
    pelvis_yaw = std::atan2(heading.y(), heading.x());
  }
  add_orientation_task(
      pelvis_frame_, pelvis_yaw, settings_.pelvis,
      settings_.pelvis_weight * late_pelvis_weight_factor(t_late, settings_.swing));
  add_orientation_task(chest_frame_, pelvis_yaw, settings_.chest, settings_.chest_weight);
  // Posture of the arms and neck toward the nominal configuration.
  for (int j = 0; j < model_.njoints(); ++j) {
    const std::string& name = model_.joint_names[static_cast<std::size_t>(j + 1)];
    const bool posture =
        name.find("_arm_") != std::string::npos || name.find("neck") != std::string::npos;
    joint_w_[j] = posture ? settings_.posture_weight : 0.0;
    joint_acc_[j] =
        settings_.posture.kp * (nominal_q_[7 + j] - s.q[7 + j]) - settings_.posture.kd * s.v[6 + j];
  }
  qp_.set_joint_task(joint_acc_, joint_w_);
  if (settings_.straight_legs) {
    // 5.9 with the damping sign: v̇_p = k_p (q_p − q) − k_d v; q_p is the nominal posture with
    // the knees from the leg states.
    vdot_p_.setZero();
    for (int j = 0; j < model_.njoints(); ++j) {
      double qp = nominal_q_[7 + j];
      for (int f = 0; f < 2; ++f) {
        const double knee = legs_[static_cast<std::size_t>(f)].privileged_knee(s.time);
        // The hip and ankle pitch that keep the sole parallel to the thigh-shank bisector
        // (−knee/2 each), so the privileged posture is consistent rather than fighting the
        // knee target along the leg's height direction.
        if (j == knee_[static_cast<std::size_t>(f)]) qp = knee;
        if (j == hip_pitch_[static_cast<std::size_t>(f)] ||
            j == ankle_pitch_[static_cast<std::size_t>(f)]) {
          qp = -0.5 * knee;
        }
      }
      vdot_p_[6 + j] =
          settings_.privileged.kp * (qp - s.q[7 + j]) - settings_.privileged.kd * s.v[6 + j];
    }
    qp_.set_privileged(vdot_p_);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::VectorXd& tau = qp_.solve().tau;
  qp_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return tau;
}

}  // namespace fmpc::wbc
