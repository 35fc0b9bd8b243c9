// The chapter 4 feasibility region for feet at different heights (the arcs of 4.10, stairs up and
// down): the closed-form region against a brute-force search over hip positions, its edges on a
// line against a brute-force scan of that line, the flat case against the band of 4.9, and the
// timing optimization on stair plans checked by an independent geometric recomputation.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/wbc/step_timing.hpp"
#include "support/step_timing_checks.hpp"

namespace fmpc::wbc {
namespace {

using dynamics::FootPose;
using dynamics::IcpPlanner;
using dynamics::IcpPlannerSettings;
using fmpc_test::atlas_leg;
using fmpc_test::integrated_touchdown_com;

// The 3D problem of 4.8 searched directly: hips ±hw across y from the CoM at one common height H
// on a grid, each hip-to-ankle distance computed in 3D, the knee bend from the knee's interior
// angle. Returns the smallest largest knee bend over H with both legs at most `max_length` long
// and the hips above their ankles; +inf when no H on the grid works. `feasible` reports whether
// some H keeps both legs in [min_length, max_length].
struct BruteForce {
  double knee_bend = std::numeric_limits<double>::infinity();
  bool feasible = false;
};

BruteForce brute_force(const LegGeometry& leg, const Eigen::Vector2d& com,
                       const Eigen::Vector3d& left_ankle, const Eigen::Vector3d& right_ankle,
                       double min_length, double max_length, double dh = 5e-6) {
  const double a = leg.thigh, b = leg.shank;
  BruteForce out;
  const double z0 = std::max(left_ankle.z(), right_ankle.z());
  for (double H = z0; H <= z0 + max_length; H += dh) {
    const Eigen::Vector3d hip_l(com.x(), com.y() + leg.hip_half_width, H);
    const Eigen::Vector3d hip_r(com.x(), com.y() - leg.hip_half_width, H);
    const double Ll = (hip_l - left_ankle).norm(), Lr = (hip_r - right_ankle).norm();
    if (Ll > max_length || Lr > max_length) continue;
    double worst = 0.0;
    for (double L : {Ll, Lr}) {
      const double interior =
          std::acos(std::clamp((a * a + b * b - L * L) / (2 * a * b), -1.0, 1.0));
      worst = std::max(worst, std::numbers::pi - interior);
    }
    out.knee_bend = std::min(out.knee_bend, worst);
    if (std::min(Ll, Lr) >= min_length) out.feasible = true;
  }
  return out;
}

struct Stair {
  FootPose trail, lead;  // right foot trailing, left foot landing
};

Stair stair(double length, double rise) {
  Stair s;
  s.trail.position = {0.0, -0.125, 0.0};
  s.lead.position = {length, 0.125, rise};
  return s;
}

class StairRegion : public ::testing::TestWithParam<double> {};

TEST_P(StairRegion, MatchesBruteForceOverHipPositions) {
  const double rise = GetParam();
  const LegGeometry leg = atlas_leg();
  const KneeBounds bounds{0.9, 0.05};
  const Stair st = stair(0.35, rise);
  const FeasibilityRegion r =
      feasibility_region(leg, bounds, st.trail, dynamics::Side::right, st.lead);
  EXPECT_DOUBLE_EQ(r.lead_height - r.trail_height, rise);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-0.35, 0.7), uy(-0.15, 0.15);
  int inside = 0, outside = 0;
  for (int k = 0; k < 80; ++k) {
    const Eigen::Vector2d com(ux(rng), uy(rng));
    const BruteForce bf =
        brute_force(leg, com, st.lead.position, st.trail.position, r.min_length, r.max_length);
    const double closed = r.required_knee_bend(leg, com);
    if (std::isfinite(bf.knee_bend)) {
      ASSERT_TRUE(std::isfinite(closed)) << com.transpose();
      // Near a straight knee the bend is √(length error), so the grid's error grows there.
      EXPECT_NEAR(closed, bf.knee_bend, bf.knee_bend < 0.2 ? 1e-3 : 2e-4) << com.transpose();
    } else {
      EXPECT_FALSE(std::isfinite(closed)) << com.transpose();
    }
    // Away from the edge: inside the closed-form region ⇔ some hip height works.
    if (std::isfinite(bf.knee_bend) && std::abs(bf.knee_bend - bounds.max_bend) > 1e-3) {
      EXPECT_EQ(r.contains(com), bf.feasible) << com.transpose();
      (bf.feasible ? inside : outside)++;
    }
  }
  EXPECT_GT(inside, 3);
  EXPECT_GT(outside, 3);
}

TEST_P(StairRegion, EdgesOnALineMatchABruteForceScan) {
  const double rise = GetParam();
  const LegGeometry leg = atlas_leg();
  const KneeBounds bounds{0.4, 0.0};
  const Stair st = stair(0.45, rise);
  const FeasibilityRegion r =
      feasibility_region(leg, bounds, st.trail, dynamics::Side::right, st.lead);
  for (double v : {0.0, 0.05, -0.08}) {
    const std::vector<AxisInterval> iv = r.intervals(v);
    ASSERT_FALSE(iv.empty()) << "v " << v;
    // Scan the line with the brute-force search (coarser height grid, 1 mm along the line) and
    // compare each sample with the intervals, skipping samples within 2 mm of an edge.
    const double du = 4e-3;
    int checked = 0;
    for (double u = -0.9; u <= 0.9; u += du) {
      const Eigen::Vector2d com = r.midpoint() + u * r.axis + v * r.normal;
      bool in = false, near_edge = false;
      for (const AxisInterval& i : iv) {
        in = in || (u >= i.lower && u <= i.upper);
        near_edge = near_edge || std::abs(u - i.lower) < 2e-3 || std::abs(u - i.upper) < 2e-3;
      }
      if (near_edge) continue;
      const BruteForce bf = brute_force(leg, com, st.lead.position, st.trail.position, r.min_length,
                                        r.max_length, 5e-5);
      ASSERT_EQ(in, bf.feasible) << "u " << u << " v " << v;
      ++checked;
    }
    EXPECT_GT(checked, 100);
    // An edge is where the region begins or ends: just inside is in it, just outside not.
    for (const AxisInterval& i : iv) {
      const Eigen::Vector2d base = r.midpoint() + v * r.normal;
      EXPECT_TRUE(r.contains(base + (i.lower + 1e-9) * r.axis));
      EXPECT_FALSE(r.contains(base + (i.lower - 1e-7) * r.axis));
      EXPECT_TRUE(r.contains(base + (i.upper - 1e-9) * r.axis));
      EXPECT_FALSE(r.contains(base + (i.upper + 1e-7) * r.axis));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(UpFlatDown, StairRegion, ::testing::Values(0.19685, 0.0, -0.19685));

TEST(StepTimingStairs, FlatGroundReducesToTheBandOf49) {
  // Ankles at one height: the edges are the straight lines at ±(l_max² − l_min²)/(2D), cut by the
  // circles of radius l_max (the region of the band implementation).
  const LegGeometry leg = atlas_leg();
  const KneeBounds bounds{0.6, 0.0};
  for (double z : {0.0, 0.4}) {
    FootPose trail, lead;
    trail.position = {0.0, -0.125, z};
    lead.position = {0.6, 0.125, z};
    const FeasibilityRegion r = feasibility_region(leg, bounds, trail, dynamics::Side::right, lead);
    for (double v : {0.0, 0.03, -0.1}) {
      const std::vector<AxisInterval> iv = r.intervals(v);
      ASSERT_EQ(iv.size(), 1u);
      const double disk = std::sqrt(r.max_length * r.max_length - v * v) - 0.5 * r.distance;
      EXPECT_NEAR(iv[0].lower, std::max(-r.half_width, -disk), 1e-12);
      EXPECT_NEAR(iv[0].upper, std::min(r.half_width, disk), 1e-12);
    }
    // Δx∥ lands on the straight edge.
    const Eigen::Vector2d behind = r.midpoint() - (r.half_width + 0.07) * r.axis;
    EXPECT_NEAR(r.required_adjustment(behind), 0.07, 1e-12);
  }
}

TEST(StepTimingStairs, StairUpAndDownMoveTheRegion) {
  // Going up, the landing ankle is higher, so its leg is long enough only with the hip farther
  // from it: the region moves back (behind the trailing foot for a 0.2 m rise and a 0.4 rad
  // bound). Going down, the trailing leg is the one that must stay long: the region moves forward.
  const LegGeometry leg = atlas_leg();
  const KneeBounds bounds{0.4, 0.0};
  auto lower_edge = [&](double rise) {
    const Stair st = stair(0.45, rise);
    return feasibility_region(leg, bounds, st.trail, dynamics::Side::right, st.lead)
        .intervals(0.0)
        .front()
        .lower;
  };
  EXPECT_LT(lower_edge(0.19685), lower_edge(0.0) - 0.05);
  EXPECT_GT(lower_edge(-0.19685), lower_edge(0.0) + 0.05);
}

dynamics::FootstepPlan slow_stairs(double rise) {
  return dynamics::stairs(3, 0.3, 0.25, rise, fmpc_test::slow_gait());  // down: a negative rise
}

// (rise, knee bound): the slow 0.3 m x 0.15 m stairs need 1.10 rad (up) and 1.35 rad (down) at
// their touchdowns; the smallest the timing reaches is about 0.94 and 1.19 rad.
class StairTiming : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(StairTiming, AdjustedTimingMeetsTheBoundByIndependentCheck) {
  const double rise = GetParam().first;
  const auto plan = slow_stairs(rise);
  const LegGeometry leg = atlas_leg();
  IcpPlanner planner(plan, IcpPlannerSettings::for_robot(dynamics::atlas_like()));
  TimingSettings s;
  s.knee.max_bend = GetParam().second;
  const std::size_t step = 1;  // a touchdown with the trailing foot one stair below (or above)
  ASSERT_NEAR(plan.steps[1].position.z() - plan.foot_before(dynamics::Side::left, 1).position.z(),
              rise, 1e-12);
  const TimingResult res = optimize_step_timing(planner, plan, leg, step, s);
  ASSERT_EQ(res.status, TimingStatus::converged) << res.message;
  EXPECT_GT(res.initial_knee_bend, s.knee.max_bend + 0.09);
  // Recompute independently: RK4 CoM of the adjusted plan, brute-force hip height search.
  const Eigen::Vector2d com = integrated_touchdown_com(planner, step);
  const dynamics::Step& st = plan.steps[step];
  const FootPose trail = plan.foot_before(dynamics::opposite(st.side), step);
  const Eigen::Vector3d left = st.side == dynamics::Side::left ? st.position : trail.position;
  const Eigen::Vector3d right = st.side == dynamics::Side::left ? trail.position : st.position;
  const BruteForce bf =
      brute_force(leg, com, left, right, res.region.min_length, res.region.max_length);
  EXPECT_NEAR(bf.knee_bend, s.knee.max_bend, 2e-4);
  EXPECT_LE(bf.knee_bend, s.knee.max_bend + 2e-5);
  // NLopt on the same problem agrees.
  IcpPlanner np(plan, IcpPlannerSettings::for_robot(dynamics::atlas_like()));
  const TimingResult nl = solve_step_timing_nlopt(np, plan, leg, step, s);
  EXPECT_EQ(nl.status, TimingStatus::converged);
  EXPECT_LT((nl.timing - res.timing).cwiseAbs().maxCoeff(), 1e-2)
      << (nl.timing - res.timing).transpose();
  EXPECT_NEAR(nl.objective, res.objective, 1e-5 * std::max(1.0, res.objective));
}

INSTANTIATE_TEST_SUITE_P(UpDown, StairTiming,
                         ::testing::Values(std::pair{0.15, 1.0}, std::pair{-0.15, 1.25}));

TEST(StepTimingStairs, RefusesAnUnreachableHeightDifference) {
  dynamics::FootPose a, b;
  b.position = {0.3, 0.2, 1.0};
  EXPECT_THROW(feasibility_region(atlas_leg(), KneeBounds{}, a, dynamics::Side::right, b),
               std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::wbc
