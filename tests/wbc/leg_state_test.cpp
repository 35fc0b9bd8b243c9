// The leg configuration state machine of Figure 5.5 on a scripted gait, and the touchdown
// detector on a sensed force trace.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fmpc/wbc/leg_state.hpp"

namespace {

namespace fw = fmpc::wbc;
using fw::LegState;

// A scripted walk of two steps: transfer 0.2 s, swing 0.6 s, the left leg swinging first.
// Returns the (time, state) sequence of each leg's transitions.
struct Transition {
  double time;
  LegState state;
};

TEST(LegStateMachine, ScriptedGaitFollowsFigure55) {
  fw::LegStateSettings s;
  s.straighten_duration = 0.1;
  s.collapse_fraction = 0.5;
  s.extend_fraction = 0.4;
  fw::LegStateMachine left(s), right(s);
  left.reset(LegState::straight, 0.0);
  right.reset(LegState::straight, 0.0);
  const double dt = 0.001, transfer = 0.2, swing = 0.6;
  // Phases: [0, 0.2) transfer, [0.2, 0.8) left swing, [0.8, 1.0) transfer, [1.0, 1.6) right
  // swing, [1.6, 2.0) transfer.
  std::vector<Transition> tl, tr;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * dt;
    const bool left_swing = t >= transfer - 1e-12 && t < transfer + swing - 1e-12;
    const bool right_swing =
        t >= 2 * transfer + swing - 1e-12 && t < 2 * (transfer + swing) - 1e-12;
    const double lf = (t - transfer) / swing;
    const double rf = (t - 2 * transfer - swing) / swing;
    fw::LegPhase pl{t, left_swing, lf, right_swing, rf, std::abs(t - (transfer + swing)) < 1e-9};
    fw::LegPhase pr{t,          right_swing, rf,
                    left_swing, lf,          std::abs(t - 2 * (transfer + swing)) < 1e-9};
    if (left.update(pl)) tl.push_back({t, left.state()});
    if (right.update(pr)) tr.push_back({t, right.state()});
  }
  // Left (swings first): Bent at lift-off, Extend at 40 % of the swing, Straighten at
  // touchdown, Straight 0.1 s later, Collapsed at 50 % of the right swing.
  const std::vector<Transition> want_l = {{0.2, LegState::bent},
                                          {0.2 + 0.4 * 0.6, LegState::extend},
                                          {0.8, LegState::straighten},
                                          {0.9, LegState::straight},
                                          {1.0 + 0.5 * 0.6, LegState::collapsed}};
  // Right (stance first): Collapsed at 50 % of the left swing, then its own swing.
  const std::vector<Transition> want_r = {{0.2 + 0.5 * 0.6, LegState::collapsed},
                                          {1.0, LegState::bent},
                                          {1.0 + 0.4 * 0.6, LegState::extend},
                                          {1.6, LegState::straighten},
                                          {1.7, LegState::straight}};
  ASSERT_EQ(tl.size(), want_l.size());
  ASSERT_EQ(tr.size(), want_r.size());
  for (std::size_t i = 0; i < want_l.size(); ++i) {
    EXPECT_NEAR(tl[i].time, want_l[i].time, 1.5 * dt) << "left " << i;
    EXPECT_EQ(tl[i].state, want_l[i].state) << "left " << i << ": " << fw::to_string(tl[i].state);
  }
  for (std::size_t i = 0; i < want_r.size(); ++i) {
    EXPECT_NEAR(tr[i].time, want_r[i].time, 1.5 * dt) << "right " << i;
    EXPECT_EQ(tr[i].state, want_r[i].state) << "right " << i << ": " << fw::to_string(tr[i].state);
  }
}

TEST(LegStateMachine, StraightenRampsThePrivilegedKneeFromItsEntryAngle) {
  fw::LegStateSettings s;
  s.straighten_duration = 0.2;
  fw::LegStateMachine leg(s);
  leg.reset(LegState::straight, 0.0);
  leg.update({0.0, true, 0.0, false, 0.0, false});  // swing starts
  ASSERT_EQ(leg.state(), LegState::bent);
  EXPECT_DOUBLE_EQ(leg.privileged_knee(0.0), s.knee_bent);
  leg.update({0.1, true, 0.1, false, 0.0, true});  // early touchdown from Bent
  ASSERT_EQ(leg.state(), LegState::straighten);
  EXPECT_DOUBLE_EQ(leg.privileged_knee(0.1), s.knee_bent);
  EXPECT_NEAR(leg.privileged_knee(0.2), 0.5 * (s.knee_bent + s.knee_straight), 1e-12);
  EXPECT_NEAR(leg.privileged_knee(0.3), s.knee_straight, 1e-12);
  leg.update({0.301, false, 0.0, false, 0.0, false});
  EXPECT_EQ(leg.state(), LegState::straight);
}

TEST(LegStateMachine, RefusesFractionsOutsideTheUnitInterval) {
  fw::LegStateSettings s;
  s.collapse_fraction = 1.5;
  EXPECT_THROW(fw::LegStateMachine{s}, std::invalid_argument);
}

TEST(TouchdownDetector, NeedsTheForceAboveThresholdForTheHoldTime) {
  fw::TouchdownSettings s;
  s.threshold = 50.0;
  s.hold_time = 0.003;
  fw::TouchdownDetector d(s);
  EXPECT_FALSE(d.update(0.0, 500.0));  // not armed
  d.arm(0.0);
  // A 2 ms spike is rejected; the force then rises for good at 10 ms.
  std::vector<double> force(30, 0.0);
  force[5] = force[6] = 200.0;
  for (int k = 10; k < 30; ++k) force[k] = 300.0;
  int fired = -1, count = 0;
  for (int k = 0; k < 30; ++k) {
    if (d.update(0.001 * k, force[static_cast<std::size_t>(k)])) {
      fired = k;
      ++count;
    }
  }
  EXPECT_EQ(fired, 13);
  EXPECT_EQ(count, 1);
  EXPECT_FALSE(d.armed());
}

}  // namespace
