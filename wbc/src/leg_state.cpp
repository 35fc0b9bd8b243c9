#include "fmpc/wbc/leg_state.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace fmpc::wbc {

const char* to_string(LegState s) {
  switch (s) {
    case LegState::straighten:
      return "straighten";
    case LegState::straight:
      return "straight";
    case LegState::collapsed:
      return "collapsed";
    case LegState::bent:
      return "bent";
    case LegState::extend:
      return "extend";
  }
  return "unknown";
}

namespace {
void check_fraction(const char* name, double x) {
  if (!(x >= 0.0 && x <= 1.0)) {
    throw std::invalid_argument(std::string("LegStateSettings.") + name +
                                ": expected in [0, 1], got " + std::to_string(x));
  }
}
}  // namespace

LegStateMachine::LegStateMachine(const LegStateSettings& settings) : settings_(settings) {
  if (!(settings.straighten_duration >= 0.0)) {
    throw std::invalid_argument("LegStateSettings.straighten_duration: expected >= 0, got " +
                                std::to_string(settings.straighten_duration));
  }
  check_fraction("collapse_fraction", settings.collapse_fraction);
  check_fraction("extend_fraction", settings.extend_fraction);
  entry_knee_ = settings.knee_straight;
}

void LegStateMachine::reset(LegState state, double time) {
  state_ = state;
  start_time_ = time;
  last_time_ = time;
  entry_knee_ = settings_.knee_straight;
}

void LegStateMachine::enter(LegState s, double time) {
  entry_knee_ = privileged_knee(time);
  state_ = s;
  start_time_ = time;
}

double LegStateMachine::privileged_knee(double time) const {
  switch (state_) {
    case LegState::straighten: {
      const double d = settings_.straighten_duration;
      const double s = d > 0.0 ? std::clamp((time - start_time_) / d, 0.0, 1.0) : 1.0;
      return entry_knee_ + s * (settings_.knee_straight - entry_knee_);
    }
    case LegState::straight:
      return settings_.knee_straight;
    case LegState::collapsed:
      return settings_.knee_collapsed;
    case LegState::bent:
      return settings_.knee_bent;
    case LegState::extend:
      return settings_.knee_extend;
  }
  return settings_.knee_straight;
}

bool LegStateMachine::update(const LegPhase& p) {
  const LegState before = state_;
  last_time_ = p.time;
  // Touchdown ends a swing whatever its state (Figure 5.5: Extend -> Straighten; an early
  // touchdown from Bent too).
  if (p.touchdown && (state_ == LegState::bent || state_ == LegState::extend)) {
    enter(LegState::straighten, p.time);
  } else if (p.swinging && state_ != LegState::bent && state_ != LegState::extend) {
    enter(LegState::bent, p.time);  // swing start
  }
  if (state_ == LegState::bent && p.swinging && p.swing_fraction >= settings_.extend_fraction) {
    enter(LegState::extend, p.time);
  }
  if (state_ == LegState::straighten && p.time - start_time_ >= settings_.straighten_duration) {
    enter(LegState::straight, p.time);
  }
  if (state_ == LegState::straight && p.other_swinging &&
      p.other_swing_fraction >= settings_.collapse_fraction) {
    enter(LegState::collapsed, p.time);
  }
  return state_ != before;
}

TouchdownDetector::TouchdownDetector(const TouchdownSettings& settings) : settings_(settings) {
  if (!(settings.threshold > 0.0) || !(settings.hold_time >= 0.0)) {
    throw std::invalid_argument(
        "TouchdownSettings: expected threshold > 0 and hold_time >= 0, got " +
        std::to_string(settings.threshold) + " and " + std::to_string(settings.hold_time));
  }
}

void TouchdownDetector::arm(double) {
  armed_ = true;
  above_ = false;
}

bool TouchdownDetector::update(double time, double normal_force) {
  if (!armed_) return false;
  if (!(normal_force > settings_.threshold)) {
    above_ = false;
    return false;
  }
  if (!above_) {
    above_ = true;
    since_ = time;
  }
  if (time - since_ >= settings_.hold_time) {
    armed_ = false;
    return true;
  }
  return false;
}

}  // namespace fmpc::wbc
