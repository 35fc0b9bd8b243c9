// The rigid-body simulator on a free box (closed-form Newton-Euler dynamics): drops that settle
// with the contact forces carrying the weight, CVODE against the fixed-step mode, energy and
// momentum in free flight, conservation of the contact energy without dissipation, friction,
// pushes, events, save/restore.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "fmpc/sim/rigid_sim.hpp"
#include "fmpc/sim/rigid_sim_free_body.hpp"

namespace {

using namespace fmpc::sim;

constexpr double kMass = 10.0;
constexpr double kG = 9.81;
const Eigen::Vector3d kSize(0.4, 0.3, 0.2);

Eigen::VectorXd box_q(double z, const Eigen::Quaterniond& r = Eigen::Quaterniond::Identity()) {
  Eigen::VectorXd q(7);
  q << 0.0, 0.0, z, r.x(), r.y(), r.z(), r.w();
  return q;
}

RigidSimSettings settings(RigidIntegrator integrator) {
  RigidSimSettings s;
  s.integrator = integrator;
  s.fixed_step = 1e-4;
  s.rel_tol = 1e-8;
  s.abs_tol = 1e-9;
  return s;
}

void run(RigidSim& sim, double duration, double tick = 1e-3) {
  const Eigen::VectorXd none(0);
  const long n = std::lround(duration / tick);
  for (long k = 0; k < n && sim.status() == RigidSimStatus::running; ++k) sim.step(none, tick);
}

class RigidBoxBothModes : public ::testing::TestWithParam<RigidIntegrator> {};

TEST_P(RigidBoxBothModes, DropSettlesWithContactForcesSummingToTheWeight) {
  FreeBodySystem box = FreeBodySystem::box(kMass, kSize, true, kG);
  RigidSim sim(box, ContactTerrain::flat(), settings(GetParam()));
  sim.reset(box_q(0.15), Eigen::VectorXd::Zero(6));
  run(sim, 1.5);
  ASSERT_EQ(sim.status(), RigidSimStatus::running);
  const SensorReading r = sim.sense();
  EXPECT_NEAR(r.total_normal_force, kMass * kG, 1e-4 * kMass * kG);
  // Each corner carries a quarter: k δⁿ = m g / 4 gives the rest height in closed form.
  const ContactParameters& c = sim.settings().contact;
  const double depth = std::pow(kMass * kG / 4.0 / c.stiffness, 1.0 / c.exponent);
  EXPECT_NEAR(sim.q()[2], 0.5 * kSize.z() - depth, 1e-3 * depth);
  for (const Eigen::Vector3d& f : sim.contact_forces())
    EXPECT_NEAR(f.z(), kMass * kG / 4.0, 1e-3 * kMass * kG / 4.0);
  // Symmetric box on flat ground: the CoP is under the CoM.
  EXPECT_NEAR(r.cop.x(), sim.q()[0], 1e-6);
  EXPECT_NEAR(r.cop.y(), sim.q()[1], 1e-6);
}

TEST_P(RigidBoxBothModes, FreeFallFollowsTheClosedForm) {
  FreeBodySystem box = FreeBodySystem::box(kMass, kSize, false, kG);
  RigidSimSettings s = settings(GetParam());
  s.rel_tol = 1e-11;  // CVODE restarts at order 1 every tick: the global error follows rel_tol
  s.abs_tol = 1e-12;
  RigidSim sim(box, ContactTerrain::flat(), s);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(6);
  v[0] = 0.5;
  sim.reset(box_q(1.0), v);
  run(sim, 0.3);
  const double t = sim.time();
  const double tol = GetParam() == RigidIntegrator::cvode ? 1e-7 : 2e-4;  // Euler: g t h / 2
  EXPECT_NEAR(sim.q()[2], 1.0 - 0.5 * kG * t * t, tol);
  EXPECT_NEAR(sim.q()[0], 0.5 * t, 1e-9);
  EXPECT_NEAR(sim.v()[2], -kG * t, 1e-7);
}

TEST_P(RigidBoxBothModes, TumblingInFreeFlightConservesEnergyAndAngularMomentum) {
  // No gravity, no contact: torque-free rotation about a near-intermediate axis (unstable, so
  // the body really tumbles) while translating.
  FreeBodySystem box = FreeBodySystem::box(kMass, kSize, false, 0.0);
  RigidSim sim(box, ContactTerrain{}, settings(GetParam()));
  Eigen::VectorXd v(6);
  v << 0.3, -0.2, 0.1, 0.05, 6.0, 0.08;
  sim.reset(box_q(0.0), v);
  box.update(sim.q(), sim.v());
  const double e0 = box.mechanical_energy();
  const Eigen::Vector3d l0 = box.angular_momentum();
  const Eigen::Vector3d p0 = kMass * box.com_velocity();
  double max_e = 0.0, max_l = 0.0;
  for (int k = 0; k < 2000; ++k) {
    sim.step(Eigen::VectorXd(0), 1e-3);
    box.update(sim.q(), sim.v());
    max_e = std::max(max_e, std::abs(box.mechanical_energy() - e0) / e0);
    max_l = std::max(max_l, (box.angular_momentum() - l0).norm() / l0.norm());
    EXPECT_LT((kMass * box.com_velocity() - p0).norm(), 1e-12);
  }
  // The body did tumble: the body-frame rate moved away from its initial axis.
  EXPECT_GT((sim.v().tail<3>() - v.tail<3>()).norm(), 1.0);
  if (GetParam() == RigidIntegrator::cvode) {
    EXPECT_LT(max_e, 1e-5);  // 2000 restarts at rel_tol 1e-8
    EXPECT_LT(max_l, 1e-5);
  } else {
    EXPECT_LT(max_e, 2e-2);
    EXPECT_LT(max_l, 2e-2);
  }
}

TEST_P(RigidBoxBothModes, FrictionStopsASlidingBoxAtTheCoulombDistance) {
  FreeBodySystem box = FreeBodySystem::box(kMass, kSize, true, kG);
  RigidSimSettings s = settings(GetParam());
  s.contact.friction = 0.5;
  s.contact.slip_velocity = 1e-3;
  RigidSim sim(box, ContactTerrain::flat(), s);
  // Start resting (settled height) and sliding at 1 m/s: it stops after v0²/(2 μ g).
  const double depth = std::pow(kMass * kG / 4.0 / s.contact.stiffness, 1.0 / s.contact.exponent);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(6);
  v[0] = 1.0;
  sim.reset(box_q(0.5 * kSize.z() - depth), v);
  run(sim, 0.5);
  const double expected = 1.0 / (2.0 * 0.5 * kG);
  EXPECT_NEAR(sim.q()[0], expected, 0.01 * expected);
  EXPECT_LT(std::abs(sim.v()[0]), 1e-3);
}

TEST_P(RigidBoxBothModes, PushChangesMomentumByItsImpulse) {
  FreeBodySystem box = FreeBodySystem::box(kMass, kSize, false, 0.0);
  RigidSim sim(box, ContactTerrain{}, settings(GetParam()));
  sim.reset(box_q(0.0), Eigen::VectorXd::Zero(6));
  // 50 N along (1, 1, 0) from t = 0.0125 for 0.0333 s: starts and ends inside ticks.
  sim.add_push(WrenchPush::force_push(0.0125, 0.0333, 50.0, Eigen::Vector3d(1, 1, 0)));
  run(sim, 0.1);
  const double impulse = 50.0 * 0.0333;
  EXPECT_NEAR(kMass * sim.v()[0], impulse / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(kMass * sim.v()[1], impulse / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(sim.v().tail<3>().norm(), 0.0, 1e-12);
}

TEST_P(RigidBoxBothModes, SaveAndRestoreReproduceTheTrajectoryBitwise) {
  FreeBodySystem box = FreeBodySystem::box(kMass, kSize, true, kG);
  RigidSimSettings s = settings(GetParam());
  s.noise.base_position = 1e-3;
  s.noise.force = 2.0;
  s.seed = 42;
  RigidSim sim(box, ContactTerrain::flat(), s);
  sim.reset(box_q(0.12, Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))),
            Eigen::VectorXd::Zero(6));
  sim.add_push(WrenchPush::force_push(0.15, 0.05, 30.0, Eigen::Vector3d(0, 1, 0)));
  run(sim, 0.1);
  const RigidSimState saved = sim.save();
  auto record = [&]() {
    std::vector<double> out;
    for (int k = 0; k < 150; ++k) {
      sim.step(Eigen::VectorXd(0), 1e-3);
      const SensorReading r = sim.sense();
      out.insert(out.end(), sim.q().data(), sim.q().data() + 7);
      out.insert(out.end(), sim.v().data(), sim.v().data() + 6);
      out.push_back(r.base_position.x());
      out.push_back(r.group_wrench[0].force.z());
    }
    return out;
  };
  const std::vector<double> first = record();
  const long rhs_first = sim.counters().rhs_calls - saved.counters.rhs_calls;
  sim.restore(saved);
  const std::vector<double> second = record();
  ASSERT_EQ(first.size(), second.size());
  EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size() * sizeof(double)), 0);
  EXPECT_EQ(sim.counters().rhs_calls - saved.counters.rhs_calls, rhs_first);
  // The noise is real: the measured position differs from the true one.
  EXPECT_NE(first[13], first[0]);
}

INSTANTIATE_TEST_SUITE_P(Modes, RigidBoxBothModes,
                         ::testing::Values(RigidIntegrator::cvode, RigidIntegrator::semi_implicit),
                         [](const auto& info) { return to_string(info.param); });

TEST(RigidBox, CvodeAndSemiImplicitAgreeOnADrop) {
  // A tilted box dropped on its bottom corners: impacts, rocking, rest. Compare the height and
  // tilt every tick; the fixed-step mode at 0.1 ms is first order, so agree to a fraction of a mm.
  FreeBodySystem a = FreeBodySystem::box(kMass, kSize, true, kG);
  FreeBodySystem b = FreeBodySystem::box(kMass, kSize, true, kG);
  RigidSim cv(a, ContactTerrain::flat(), settings(RigidIntegrator::cvode));
  RigidSim si(b, ContactTerrain::flat(), settings(RigidIntegrator::semi_implicit));
  const Eigen::VectorXd q0 = box_q(
      0.2, Eigen::Quaterniond(Eigen::AngleAxisd(0.15, Eigen::Vector3d(1, 0.5, 0).normalized())));
  cv.reset(q0, Eigen::VectorXd::Zero(6));
  si.reset(q0, Eigen::VectorXd::Zero(6));
  double max_dz = 0.0, max_dangle = 0.0;
  for (int k = 0; k < 1000; ++k) {
    cv.step(Eigen::VectorXd(0), 1e-3);
    si.step(Eigen::VectorXd(0), 1e-3);
    max_dz = std::max(max_dz, std::abs(cv.q()[2] - si.q()[2]));
    const Eigen::Quaterniond qa(cv.q()[6], cv.q()[3], cv.q()[4], cv.q()[5]);
    const Eigen::Quaterniond qb(si.q()[6], si.q()[3], si.q()[4], si.q()[5]);
    max_dangle = std::max(max_dangle, qa.angularDistance(qb));
  }
  EXPECT_LT(max_dz, 1e-3);
  EXPECT_LT(max_dangle, 1e-2);
  EXPECT_NEAR(cv.q()[2], si.q()[2], 1e-5);  // both at rest at the same height
}

TEST(RigidBox, ContactEnergyIsConservedWithoutDissipation) {
  // No damping, no friction: kinetic + gravity + Σ k δⁿ⁺¹/(n+1) is a first integral.
  FreeBodySystem box = FreeBodySystem::box(kMass, kSize, false, kG);
  RigidSimSettings s = settings(RigidIntegrator::cvode);
  s.contact.dissipation = 0.0;
  s.contact.friction = 0.0;
  s.rel_tol = 1e-10;
  s.abs_tol = 1e-12;
  RigidSim sim(box, ContactTerrain::flat(), s);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(6);
  v << 0.2, 0.0, 0.0, 0.5, -0.3, 0.2;
  sim.reset(box_q(0.3, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()))), v);
  auto energy = [&]() {
    box.update(sim.q(), sim.v());
    return box.mechanical_energy() + sim.contact_potential_energy();
  };
  const double e0 = energy();
  double max_rel = 0.0, max_contact = 0.0;
  for (int k = 0; k < 800; ++k) {
    sim.step(Eigen::VectorXd(0), 1e-3);
    max_rel = std::max(max_rel, std::abs(energy() - e0) / std::abs(e0));
    max_contact = std::max(max_contact, sim.contact_potential_energy());
  }
  EXPECT_GT(max_contact, 0.01);  // it did bounce
  EXPECT_LT(max_rel, 1e-5);
}

TEST(RigidBox, RestsOnAStairTread) {
  FreeBodySystem box = FreeBodySystem::box(kMass, kSize, true, kG);
  fmpc::reachability::StairsSpec spec;
  spec.tread = 0.5;
  RigidSim sim(box, ContactTerrain::stairs(spec), settings(RigidIntegrator::semi_implicit));
  Eigen::VectorXd q = box_q(0.35);
  q[0] = spec.x_start + 0.25;  // over the first tread
  sim.reset(q, Eigen::VectorXd::Zero(6));
  run(sim, 1.0);
  const ContactParameters& c = sim.settings().contact;
  const double depth = std::pow(kMass * kG / 4.0 / c.stiffness, 1.0 / c.exponent);
  EXPECT_NEAR(sim.q()[2], spec.rise + 0.5 * kSize.z() - depth, 1e-5);
}

TEST(RigidBox, FallAndDivergenceAreDetected) {
  {
    FreeBodySystem box = FreeBodySystem::box(kMass, kSize, true, kG);
    RigidSimSettings s = settings(RigidIntegrator::semi_implicit);
    s.fall_height = 0.5;
    RigidSim sim(box, ContactTerrain::flat(), s);
    sim.reset(box_q(1.0), Eigen::VectorXd::Zero(6));
    run(sim, 1.0);
    EXPECT_EQ(sim.status(), RigidSimStatus::fell);
    // z = 1 − g t²/2 crosses 0.5 at t = sqrt(1/g); detected at the tick after.
    EXPECT_NEAR(sim.event_time(), std::sqrt(1.0 / kG), 1.001e-3);
    const double t = sim.time();
    sim.step(Eigen::VectorXd(0), 1e-3);  // final: nothing happens
    EXPECT_EQ(sim.time(), t);
  }
  {
    // A far too stiff contact for a 5 ms explicit step blows up: reported, not hidden.
    FreeBodySystem box = FreeBodySystem::box(kMass, kSize, true, kG);
    RigidSimSettings s = settings(RigidIntegrator::semi_implicit);
    s.fixed_step = 5e-3;
    s.contact.stiffness = 1e10;
    s.contact.exponent = 1.0;
    RigidSim sim(box, ContactTerrain::flat(), s);
    sim.reset(box_q(0.11), Eigen::VectorXd::Zero(6));
    run(sim, 2.0, 5e-3);
    EXPECT_EQ(sim.status(), RigidSimStatus::diverged);
  }
}

TEST(RigidBox, SuppliedJacobianNeedsFewerRhsCallsThanFiniteDifferences) {
  auto rhs_calls = [](bool supplied) {
    FreeBodySystem box = FreeBodySystem::box(kMass, kSize, true, kG);
    RigidSimSettings s = settings(RigidIntegrator::cvode);
    s.contact_jacobian = supplied;
    RigidSim sim(box, ContactTerrain::flat(), s);
    sim.reset(box_q(0.1), Eigen::VectorXd::Zero(6));
    run(sim, 0.5);
    EXPECT_EQ(sim.status(), RigidSimStatus::running);
    return sim.counters().rhs_calls;
  };
  EXPECT_LT(rhs_calls(true), rhs_calls(false));
}

TEST(RigidBox, BadSettingsAreRefused) {
  FreeBodySystem box = FreeBodySystem::box(kMass, kSize, true, kG);
  RigidSimSettings s;
  s.fixed_step = -1.0;
  EXPECT_THROW(RigidSim(box, ContactTerrain::flat(), s), std::invalid_argument);
  s = RigidSimSettings{};
  s.torque_limit = Eigen::VectorXd::Ones(3);  // the box has no joints
  EXPECT_THROW(RigidSim(box, ContactTerrain::flat(), s), std::invalid_argument);
  RigidSim sim(box, ContactTerrain::flat(), RigidSimSettings{});
  EXPECT_THROW(sim.reset(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)),
               std::invalid_argument);
}

}  // namespace
