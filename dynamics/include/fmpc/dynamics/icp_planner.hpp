#pragma once
// ICP reference planner with heel and toe CMPs per foot (dissertation 3.2.1 and 4.2.1, after
// Englsberger et al. 2015): exponential ICP segments about constant CMPs computed backward from
// the final resting point, smoothed by cubic Hermite segments across each double support (3.5,
// 3.6) and across the heel-to-toe CMP switch in swing, plus the analytic CoM (4.5, 4.7).

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"

namespace fmpc::dynamics {

/// The four durations of one step (4.14): the transfer is T_iniDS + T_endDS (the CMP switches
/// from the previous foot's toe to the new stance heel T_iniDS into it), the swing is
/// T_iniSS + T_endSS (the CMP switches from heel to toe T_iniSS into it).
struct StepDurations {
  double initial_transfer = 0.1;  ///< T_iniDS
  double end_transfer = 0.1;      ///< T_endDS
  double initial_swing = 0.3;     ///< T_iniSS
  double end_swing = 0.3;         ///< T_endSS
  double transfer() const { return initial_transfer + end_transfer; }
  double swing() const { return initial_swing + end_swing; }
};

/// Settings of the ICP planner. CMP offsets are in the foot frame relative to the sole centre.
struct IcpPlannerSettings {
  double omega = 3.2;          ///< constant natural frequency sqrt(g / dz)
  double sole_center_x = 0.0;  ///< sole centre relative to the ankle, foot frame
  double sole_center_y = 0.0;
  double heel_cmp_x = -0.03;    ///< heel CMP ahead of the sole centre (negative: behind)
  double toe_cmp_x = 0.04;      ///< toe CMP ahead of the sole centre
  double cmp_inward = 0.01;     ///< both CMPs shifted this far toward the other foot
  double transfer_split = 0.5;  ///< alpha_iniDS: T_iniDS = alpha * transfer time
  double swing_split = 0.5;     ///< T_iniSS = alpha * swing time
  double heel_toe_blend = 0.1;  ///< cubic window [s] around the heel-to-toe switch (0: corner)

  /// Throws std::invalid_argument ("expected ..., got ...") naming the bad field.
  void validate() const;
  /// Settings for a robot: omega from its CoM height, sole centre from its sole extents.
  static IcpPlannerSettings for_robot(const RobotDescription& robot);
};

/// Kind of an ICP reference segment.
enum class IcpSegmentKind { exponential, cubic, hold };

/// "exponential", "cubic" or "hold".
std::string to_string(IcpSegmentKind kind);

/// One piece of the reference on [t_begin, t_end]. Exponential: xi = cmp + e^{omega tau}(xi_b -
/// cmp); cubic: xi = c0 + c1 tau + c2 tau^2 + c3 tau^3 (columns of `coefficients`); hold: xi =
/// cmp for t >= t_begin (the final rest). tau = t - t_begin.
struct IcpSegment {
  IcpSegmentKind kind = IcpSegmentKind::exponential;
  double t_begin = 0.0;
  double t_end = 0.0;
  PhaseKind phase = PhaseKind::transfer;
  std::size_t step_index = 0;
  Eigen::Vector2d cmp = Eigen::Vector2d::Zero();  ///< planned CMP (exponential and hold)
  Eigen::Vector2d dcm_begin = Eigen::Vector2d::Zero();
  Eigen::Vector2d dcm_velocity_begin = Eigen::Vector2d::Zero();
  Eigen::Vector2d dcm_end = Eigen::Vector2d::Zero();
  Eigen::Vector2d dcm_velocity_end = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 2, 4> coefficients = Eigen::Matrix<double, 2, 4>::Zero();
  Eigen::Vector2d com_begin = Eigen::Vector2d::Zero();
};

/// A CMP switch of the unsmoothed piecewise-exponential plan: the ICP "corner point".
struct IcpCorner {
  double time = 0.0;
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();
  Eigen::Vector2d cmp_before = Eigen::Vector2d::Zero();
  Eigen::Vector2d cmp_after = Eigen::Vector2d::Zero();
};

/// Reference at one time.
struct IcpSample {
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();
  Eigen::Vector2d dcm_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector2d cmp = Eigen::Vector2d::Zero();  ///< 3.3: xi - xi' / omega
  Eigen::Vector2d com = Eigen::Vector2d::Zero();  ///< analytic, 4.5 and 4.7
  Eigen::Vector2d com_velocity = Eigen::Vector2d::Zero();
};

/// ICP reference for a footstep plan. The robot starts at rest (CoM = ICP) and ends at rest at
/// the midpoint of the final feet.
class IcpPlanner {
 public:
  /// Plan with durations split from the plan's swing and transfer times by the settings.
  IcpPlanner(const FootstepPlan& plan, const IcpPlannerSettings& settings,
             std::optional<Eigen::Vector2d> initial_dcm = std::nullopt);

  /// Reference at time t (before 0: the initial state; after the end: the final rest).
  IcpSample sample(double t) const;

  /// Number of steps.
  std::size_t step_count() const { return durations_.size(); }
  /// Durations of step i.
  const StepDurations& step_durations(std::size_t i) const;
  /// Replace the durations of step i and replan (all must be >= 0, the swing > 0).
  void set_step_durations(std::size_t i, const StepDurations& durations);
  /// Final transfer split [T_iniDS, T_endDS].
  Eigen::Vector2d final_transfer_durations() const { return final_durations_; }
  void set_final_transfer_durations(const Eigen::Vector2d& durations);
  /// The timing vector of 4.14: [T_iniDS,0, T_endDS,0, T_iniSS,0, T_endSS,0, T_iniDS,1, ...].
  Eigen::VectorXd timing_vector() const;
  /// Set every step's four durations from a 4.14 timing vector and replan.
  void set_timing_vector(const Eigen::Ref<const Eigen::VectorXd>& timing);

  /// Heel and toe CMP of a foot pose.
  Eigen::Vector2d heel_cmp(const FootPose& foot, Side side) const;
  Eigen::Vector2d toe_cmp(const FootPose& foot, Side side) const;

  const std::vector<IcpSegment>& segments() const { return segments_; }
  const std::vector<IcpCorner>& corners() const { return corners_; }
  /// Final resting point (ICP, CMP and CoM at the end).
  const Eigen::Vector2d& final_dcm() const { return final_dcm_; }
  const Eigen::Vector2d& initial_dcm() const { return initial_dcm_; }
  double duration() const { return duration_; }
  /// Start time of step i's transfer and of its swing, and of the final transfer (i = n).
  double transfer_start(std::size_t i) const;
  double swing_start(std::size_t i) const;
  /// ICP at touchdown of step i (end of its swing).
  Eigen::Vector2d touchdown_dcm(std::size_t i) const;
  const IcpPlannerSettings& settings() const { return settings_; }

 private:
  void replan();
  const IcpSegment& segment_at(double t) const;

  FootstepPlan plan_;
  IcpPlannerSettings settings_;
  std::vector<StepDurations> durations_;
  Eigen::Vector2d final_durations_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d initial_dcm_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d final_dcm_ = Eigen::Vector2d::Zero();
  std::vector<IcpSegment> segments_;
  std::vector<IcpCorner> corners_;
  std::vector<double> transfer_start_;
  double duration_ = 0.0;
};

/// Coefficients (columns c0..c3, local time) of the cubic Hermite with the given end states over
/// a duration T > 0 (the matrices C_xi(t), C_xidot(t) of 3.6 applied to the boundary values).
Eigen::Matrix<double, 2, 4> cubic_hermite(const Eigen::Vector2d& p0, const Eigen::Vector2d& v0,
                                          const Eigen::Vector2d& p1, const Eigen::Vector2d& v1,
                                          double duration);

}  // namespace fmpc::dynamics
