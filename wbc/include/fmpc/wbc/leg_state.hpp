#pragma once
/// @file leg_state.hpp
/// The leg configuration state machine of dissertation Figure 5.5 (5.3.1), which sets each
/// leg's privileged knee angle for the null-space term (5.9-5.10), and a touchdown detector on
/// the sensed foot force (5.4.2: touchdown from the force, not from the clock).

#include <string>

namespace fmpc::wbc {

/// Figure 5.5's states.
enum class LegState {
  straighten,  ///< after touchdown: the privileged knee moves to straight over a set time
  straight,    ///< support leg, straight
  collapsed,   ///< support leg past part of the other leg's swing, and through the transfer
  bent,        ///< beginning of its own swing (lifts the foot, escapes the knee singularity)
  extend,      ///< later in its own swing: reaches out for touchdown
};
const char* to_string(LegState s);

/// Timings (settings, as Figure 5.5 leaves them to the implementation) and knee angles.
struct LegStateSettings {
  double straighten_duration = 0.2;  ///< Straighten -> Straight after this time [s]
  /// Straight -> Collapsed once the other leg's swing is past this fraction.
  double collapse_fraction = 0.6;
  double extend_fraction = 0.5;  ///< Bent -> Extend past this fraction of the own swing
  double knee_straight = 0.08;   ///< privileged knee angle when straight [rad]
  double knee_collapsed = 0.45;  ///< [rad]
  double knee_bent = 1.1;        ///< [rad]
  double knee_extend = 0.2;      ///< [rad]
};

/// What the state machine sees at one tick for one leg.
struct LegPhase {
  double time = 0.0;
  bool swinging = false;        ///< this leg's foot is in its swing phase
  double swing_fraction = 0.0;  ///< elapsed share of this leg's planned swing, [0, 1+]
  bool other_swinging = false;  ///< the other leg is in its swing
  double other_swing_fraction = 0.0;
  bool touchdown = false;  ///< this leg's touchdown was detected at this tick
};

/// One leg's state and privileged knee angle.
class LegStateMachine {
 public:
  explicit LegStateMachine(const LegStateSettings& settings = {});
  /// Sets the state (e.g. Straight when standing) at time t.
  void reset(LegState state, double time);
  /// Advances on the phase of this tick; returns true when the state changed.
  bool update(const LegPhase& phase);
  LegState state() const { return state_; }
  double state_start_time() const { return start_time_; }
  /// The privileged knee angle at time t: the state's angle, ramped linearly from the angle at
  /// entry to the straight angle during Straighten.
  double privileged_knee(double time) const;
  const LegStateSettings& settings() const { return settings_; }

 private:
  void enter(LegState s, double time);
  LegStateSettings settings_;
  LegState state_ = LegState::straight;
  double start_time_ = 0.0;
  double entry_knee_ = 0.0;
  double last_time_ = 0.0;
};

/// Touchdown from the sensed normal force: the force must exceed `threshold` for `hold_time`
/// without interruption.
struct TouchdownSettings {
  double threshold = 60.0;   ///< [N]
  double hold_time = 0.005;  ///< [s]
};

class TouchdownDetector {
 public:
  explicit TouchdownDetector(const TouchdownSettings& settings = {});
  /// Starts watching (at lift-off): nothing is in contact.
  void arm(double time);
  /// Feeds the sensed normal force; returns true once, at the tick contact is confirmed.
  bool update(double time, double normal_force);
  bool armed() const { return armed_; }

 private:
  TouchdownSettings settings_;
  bool armed_ = false;
  bool above_ = false;
  double since_ = 0.0;
};

}  // namespace fmpc::wbc
