#include <cmath>

#include <gtest/gtest.h>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/dynamics/lipm.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "rk4.hpp"

namespace fd = fmpc::dynamics;
using fmpc::dynamics::testing::rk4;

namespace {

fd::IcpPlannerSettings atlas_settings() {
  return fd::IcpPlannerSettings::for_robot(fd::atlas_like());
}

std::vector<fd::FootstepPlan> plans() {
  return {fd::straight_walking(4, 0.2, 0.25), fd::turning_walking(8, 0.2, 0.25, 0.2),
          fd::stepping_in_place(2, 0.25)};
}

// Largest jump of the ICP and of its velocity across the internal segment boundaries.
std::pair<double, double> boundary_jumps(const fd::IcpPlanner& p) {
  const double e = 1e-8;
  double jp = 0.0, jv = 0.0;
  const auto& segs = p.segments();
  for (std::size_t i = 0; i + 1 < segs.size(); ++i) {
    const double t = segs[i].t_end;
    const fd::IcpSample a = p.sample(t - e), b = p.sample(t + e);
    jp = std::max(jp, (a.dcm - b.dcm).norm());
    jv = std::max(jv, (a.dcm_velocity - b.dcm_velocity).norm());
  }
  return {jp, jv};
}

}  // namespace

TEST(IcpPlanner, ReferenceIsC1AtEverySegmentBoundary) {
  for (const fd::FootstepPlan& plan : plans()) {
    const fd::IcpPlanner p(plan, atlas_settings());
    const auto [jp, jv] = boundary_jumps(p);
    EXPECT_LT(jp, 1e-6);
    EXPECT_LT(jv, 1e-5);
    // The sampled velocity is the derivative of the sampled ICP (central differences).
    const double h = 1e-6;
    for (double t = 0.013; t < p.duration(); t += 0.047) {
      const Eigen::Vector2d fdv = (p.sample(t + h).dcm - p.sample(t - h).dcm) / (2 * h);
      EXPECT_NEAR((fdv - p.sample(t).dcm_velocity).norm(), 0.0, 1e-5) << "t = " << t;
    }
  }
}

TEST(IcpPlanner, WithoutTheHeelToeBlendTheSwingHasAVelocityCorner) {
  fd::IcpPlannerSettings s = atlas_settings();
  s.heel_toe_blend = 0.0;
  const fd::IcpPlanner p(fd::straight_walking(4, 0.2, 0.25), s);
  EXPECT_GT(boundary_jumps(p).second, 1e-2);  // the continuity check above can fail
}

TEST(IcpPlanner, CmpFromTheIcpEqualsThePlannedHeelAndToeCmps) {
  const fd::IcpPlannerSettings s = atlas_settings();
  for (const fd::FootstepPlan& plan : plans()) {
    const fd::IcpPlanner p(plan, s);
    int checked = 0;
    for (const fd::IcpSegment& seg : p.segments()) {
      if (seg.kind != fd::IcpSegmentKind::exponential) continue;
      const std::size_t i = seg.step_index;
      const fd::Side side = fd::opposite(plan.steps[i].side);
      const fd::FootPose foot = plan.foot_before(side, i);
      // Expected CMP from the foot pose, written out here: ankle + R(yaw) * offset.
      const bool heel = seg.t_end <= p.swing_start(i) + p.step_durations(i).initial_swing + 1e-12;
      const double ox = s.sole_center_x + (heel ? s.heel_cmp_x : s.toe_cmp_x);
      const double oy = (side == fd::Side::left ? 1.0 : -1.0) * (s.sole_center_y - s.cmp_inward);
      const Eigen::Vector2d expected =
          foot.position.head<2>() +
          Eigen::Vector2d(std::cos(foot.yaw) * ox - std::sin(foot.yaw) * oy,
                          std::sin(foot.yaw) * ox + std::cos(foot.yaw) * oy);
      for (double u : {0.2, 0.5, 0.8}) {
        const double t = seg.t_begin + u * (seg.t_end - seg.t_begin);
        const double h = 1e-6;
        const Eigen::Vector2d xi = p.sample(t).dcm;
        const Eigen::Vector2d xid = (p.sample(t + h).dcm - p.sample(t - h).dcm) / (2 * h);
        EXPECT_NEAR((fd::cmp_from_icp(xi, xid, s.omega) - expected).norm(), 0.0, 1e-6);
        ++checked;
      }
    }
    EXPECT_GE(checked, static_cast<int>(plan.steps.size()) * 6);
  }
}

TEST(IcpPlanner, StartsAndEndsAtRestBetweenTheFeet) {
  const fd::FootstepPlan plan = fd::turning_walking(8, 0.2, 0.25, 0.2);
  const fd::IcpPlanner p(plan, atlas_settings());
  const fd::IcpSample a = p.sample(0.0);
  const fd::IcpSample b = p.sample(p.duration());
  const fd::IcpSample c = p.sample(p.duration() + 5.0);
  const Eigen::Vector2d mid0 =
      0.5 * (plan.initial_left.position + plan.initial_right.position).head<2>();
  const std::size_t n = plan.steps.size();
  EXPECT_NEAR((a.dcm - mid0).norm(), 0.0, 0.05);  // sole centre is 4.25 cm ahead of the ankle
  EXPECT_NEAR(a.dcm_velocity.norm(), 0.0, 1e-12);
  EXPECT_NEAR((b.dcm - p.final_dcm()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(b.dcm_velocity.norm(), 0.0, 1e-12);
  const Eigen::Vector2d mid1 = 0.5 * (plan.foot_before(fd::Side::left, n).position +
                                      plan.foot_before(fd::Side::right, n).position)
                                         .head<2>();
  EXPECT_NEAR((p.final_dcm() - mid1).norm(), 0.0, 0.05);
  EXPECT_NEAR((c.com - p.final_dcm()).norm(), 0.0, 1e-5);  // the CoM settles on the rest point
}

TEST(IcpPlanner, AnalyticComMatchesIntegratingTheComDynamics) {
  for (const fd::FootstepPlan& plan : plans()) {
    const fd::IcpPlanner p(plan, atlas_settings());
    const double w = p.settings().omega;
    auto f = [&](double t, const Eigen::VectorXd& x) {
      Eigen::VectorXd d = w * (p.sample(t).dcm - x);  // eq. 2.6 driven by the reference ICP
      return d;
    };
    Eigen::VectorXd x = p.initial_dcm();
    double t = 0.0;
    for (const fd::IcpSegment& seg : p.segments()) {
      if (seg.kind == fd::IcpSegmentKind::hold) break;
      x = rk4(f, t, seg.t_end, x, 200);
      t = seg.t_end;
      EXPECT_NEAR((p.sample(t - 1e-12).com - x).norm(), 0.0, 1e-9) << "t = " << t;
    }
  }
}

TEST(IcpPlanner, CornerPointsFollowTheExponentialForward) {
  const fd::IcpPlanner p(fd::straight_walking(4, 0.2, 0.25), atlas_settings());
  const auto& c = p.corners();
  ASSERT_EQ(c.size(), 2 * 4 + 1u);
  for (std::size_t j = 0; j + 1 < c.size(); ++j) {
    const Eigen::Vector2d next =
        fd::dcm_evolve(c[j].dcm, c[j].cmp_after, p.settings().omega, c[j + 1].time - c[j].time);
    EXPECT_NEAR((next - c[j + 1].dcm).norm(), 0.0, 1e-12);
    EXPECT_NEAR((c[j].cmp_after - c[j + 1].cmp_before).norm(), 0.0, 1e-15);
  }
  EXPECT_NEAR((c.back().dcm - p.final_dcm()).norm(), 0.0, 1e-15);
}

TEST(IcpPlanner, DurationsAreSettableAndTheReferenceStaysSmooth) {
  fd::IcpPlanner p(fd::straight_walking(4, 0.2, 0.25), atlas_settings());
  const double before = p.duration();
  Eigen::VectorXd tv = p.timing_vector();
  ASSERT_EQ(tv.size(), 16);
  EXPECT_NEAR(tv[0] + tv[1], 0.2, 1e-12);
  tv[2] = 0.2;   // shorter heel phase of the first swing
  tv[7] = 0.35;  // longer end of the second swing
  tv[8] = 0.05;  // earlier CMP switch in the third transfer
  p.set_timing_vector(tv);
  EXPECT_NEAR(p.duration(), before - 0.1 + 0.05 - 0.05, 1e-12);
  EXPECT_NEAR((p.timing_vector() - tv).norm(), 0.0, 0.0);
  const auto [jp, jv] = boundary_jumps(p);
  EXPECT_LT(jp, 1e-6);
  EXPECT_LT(jv, 1e-5);
  fd::StepDurations d = p.step_durations(1);
  d.end_swing = -0.1;
  EXPECT_THROW(p.set_step_durations(1, d), std::invalid_argument);
  fd::StepDurations d0 = p.step_durations(0);
  d0.initial_transfer = d0.end_transfer = 0.0;
  EXPECT_THROW(p.set_step_durations(0, d0), std::invalid_argument);
  EXPECT_NEAR((p.timing_vector() - tv).norm(), 0.0, 0.0);  // the failed update left no trace
}
