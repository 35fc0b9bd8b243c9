// The rigid-body simulator on the Atlas-like URDF humanoid (dynamics/rigid_body.hpp): static
// standing under a PD posture hold carries exactly the weight, CVODE and the fixed-step mode
// agree on a drop, free flight conserves energy and momentum, torque limits hold, save/restore
// is bitwise, and the data/sims configs run.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/experiments/rigid_sim_run.hpp"
#include "fmpc/experiments/yaml_util.hpp"
#include "fmpc/sim/rigid_sim.hpp"
#include "fmpc/sim/rigid_sim_humanoid.hpp"

namespace {

using namespace fmpc;
using namespace fmpc::sim;

const std::string kAtlas = std::string(FMPC_SOURCE_DIR) + "/data/robots/atlas.urdf";

const dynamics::Model& atlas() {
  static const dynamics::Model model = dynamics::load_urdf(kAtlas);
  return model;
}

experiments::ClosedLoopConfig stand_config(RigidIntegrator integrator) {
  experiments::ClosedLoopConfig c = experiments::load_closed_loop_config(
      std::string(FMPC_SOURCE_DIR) + "/data/sims/stand_atlas.yaml");
  c.rigid_body->sim.integrator = integrator;
  c.rigid_body->sim.fixed_step =
      1e-4;  // at 0.2 ms the explicit contact chatters (docs/rigid_sim.md)
  return c;
}

TEST(RigidHumanoid, StaticStandingContactForcesSumToTheWeight) {
  for (RigidIntegrator mode : {RigidIntegrator::semi_implicit, RigidIntegrator::cvode}) {
    experiments::ClosedLoopConfig c = stand_config(mode);
    c.rigid_body->duration = mode == RigidIntegrator::cvode ? 0.6 : 1.5;
    const experiments::RigidSimRunResult r = experiments::run_rigid_sim(c, true);
    ASSERT_EQ(r.status, RigidSimStatus::running) << to_string(mode) << r.summary.dump();
    const double weight = r.summary["weight_n"].get<double>();
    EXPECT_NEAR(weight, 156.0 * 9.81, 1.0);
    // Newton on the whole robot: Σ f_z = m (g + z̈_com) at every tick (z̈ by second
    // differences of the CoM height), and at rest Σ f_z = m g.
    const auto& ts = r.timeseries;
    const std::size_t rows = ts.rows(), cols = ts.columns.size();
    auto col = [&](const std::string& name) {
      return static_cast<std::size_t>(std::find(ts.columns.begin(), ts.columns.end(), name) -
                                      ts.columns.begin());
    };
    auto at = [&](std::size_t row, const std::string& name) {
      return ts.values[row * cols + col(name)];
    };
    const double mass = r.summary["mass_kg"].get<double>(), dt = c.control_dt;
    double residual = 0.0;
    for (std::size_t i = rows - 200; i + 1 < rows; ++i) {
      const double acc =
          (at(i + 1, "com_z") - 2.0 * at(i, "com_z") + at(i - 1, "com_z")) / (dt * dt);
      residual = std::max(residual, std::abs(at(i, "total_fz") - mass * (9.81 + acc)));
    }
    // The PD-held body still sways laterally (lightly damped): allow for it.
    EXPECT_LT(residual, 3e-2 * weight) << to_string(mode);
    EXPECT_NEAR(r.summary["mean_normal_force_last_0.1s_n"].get<double>(), weight, 2e-2 * weight)
        << to_string(mode);
    const std::size_t last = rows - 1;
    const double fl = at(last, "left_fz"), fr = at(last, "right_fz");
    EXPECT_NEAR(fl + fr, weight, 2e-2 * weight);
    EXPECT_NEAR(fl, fr, 0.1 * weight);  // symmetric posture: similar shares
    // The CoP lies under the CoM (static balance) and the base barely moves.
    EXPECT_NEAR(at(last, "cop_x"), at(last, "com_x"), 4e-2);
    EXPECT_NEAR(at(last, "cop_y"), at(last, "com_y"), 4e-2);
    EXPECT_LT(std::abs(at(last, "base_vz")), 1e-2);
  }
}

TEST(RigidHumanoid, CvodeAndSemiImplicitAgreeOnADrop) {
  // Released 2 cm above the ground while holding the posture: impact, bounce, settle.
  double z_cv[400], z_si[400];
  for (RigidIntegrator mode : {RigidIntegrator::cvode, RigidIntegrator::semi_implicit}) {
    experiments::ClosedLoopConfig c = stand_config(mode);
    c.rigid_body->sole_clearance = 0.02;
    c.rigid_body->duration = 0.399;
    c.rigid_body->sim.fixed_step = 1e-4;
    c.rigid_body->sim.rel_tol = 1e-7;
    c.rigid_body->sim.abs_tol = 1e-8;
    const experiments::RigidSimRunResult r = experiments::run_rigid_sim(c, true);
    ASSERT_EQ(r.status, RigidSimStatus::running);
    const auto& ts = r.timeseries;
    const std::size_t zc = static_cast<std::size_t>(
        std::find(ts.columns.begin(), ts.columns.end(), "base_z") - ts.columns.begin());
    ASSERT_EQ(ts.rows(), 400u);
    for (std::size_t i = 0; i < 400; ++i)
      (mode == RigidIntegrator::cvode ? z_cv : z_si)[i] = ts.values[i * ts.columns.size() + zc];
  }
  double max_diff = 0.0, drop = 0.0;
  for (int i = 0; i < 400; ++i) {
    max_diff = std::max(max_diff, std::abs(z_cv[i] - z_si[i]));
    drop = std::max(drop, z_cv[0] - z_cv[i]);
  }
  EXPECT_GT(drop, 0.02);  // it fell onto the ground
  EXPECT_LT(max_diff, 1e-3);
  EXPECT_NEAR(z_cv[399], z_si[399], 2e-4);
}

// Free flight (no terrain), zero torques, random joint rates: energy and centroidal angular
// momentum are first integrals; linear momentum grows by m g t.
TEST(RigidHumanoid, FreeFlightConservesEnergyAndMomentum) {
  HumanoidSystem robot(atlas(), default_foot_contacts());
  for (RigidIntegrator mode : {RigidIntegrator::cvode, RigidIntegrator::semi_implicit}) {
    RigidSimSettings s;
    s.integrator = mode;
    s.rel_tol = 1e-10;
    s.abs_tol = 1e-11;
    s.fixed_step = 1e-4;
    RigidSim sim(robot, ContactTerrain{}, s);
    Eigen::VectorXd q = atlas().neutral();
    q[2] = 2.0;
    Eigen::VectorXd v = Eigen::VectorXd::Zero(atlas().nv);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = u(rng);
    sim.reset(q, v);
    robot.update(sim.q(), sim.v());
    const double e0 = robot.mechanical_energy();
    const Eigen::Vector3d l0 = robot.angular_momentum();
    const Eigen::Vector3d p0 = robot.total_mass() * robot.com_velocity();
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(atlas().njoints());
    double max_e = 0.0, max_l = 0.0, max_p = 0.0;
    for (int k = 0; k < 300; ++k) {
      sim.step(zero, 1e-3);
      robot.update(sim.q(), sim.v());
      max_e = std::max(max_e, std::abs(robot.mechanical_energy() - e0));
      max_l = std::max(max_l, (robot.angular_momentum() - l0).norm());
      const Eigen::Vector3d p =
          robot.total_mass() * (robot.com_velocity() + Eigen::Vector3d(0, 0, 9.81 * sim.time()));
      max_p = std::max(max_p, (p - p0).norm());
    }
    ASSERT_EQ(sim.status(), RigidSimStatus::running);
    const double ke = e0 - robot.total_mass() * 9.81 * 2.0;  // scale of the motion
    if (mode == RigidIntegrator::cvode) {
      EXPECT_LT(max_e, 1e-6 * e0) << "kinetic " << ke;
      EXPECT_LT(max_l, 1e-6 * std::max(1.0, l0.norm()));
      EXPECT_LT(max_p, 1e-6 * std::max(1.0, p0.norm()));
    } else {
      EXPECT_LT(max_e, 2e-2 * std::abs(ke));
      EXPECT_LT(max_l, 2e-2 * std::max(1.0, l0.norm()));
      EXPECT_LT(max_p, 2e-2 * std::max(1.0, p0.norm()));
    }
  }
}

TEST(RigidHumanoid, TorqueLimitsClampTheCommand) {
  HumanoidSystem robot(atlas(), default_foot_contacts());
  RigidSimSettings s;
  s.integrator = RigidIntegrator::semi_implicit;
  s.torque_limit = atlas().effort_limit;
  RigidSim sim(robot, ContactTerrain::flat(), s);
  Eigen::VectorXd q = atlas().neutral();
  q[2] = 1.5;
  sim.reset(q, Eigen::VectorXd::Zero(atlas().nv));
  Eigen::VectorXd tau = Eigen::VectorXd::Constant(atlas().njoints(), 1e4);
  tau[0] = -1e4;
  tau[1] = 1.0;  // inside its limit: untouched
  sim.step(tau, 1e-3);
  EXPECT_EQ(sim.applied_torque()[0], -atlas().effort_limit[0]);
  EXPECT_EQ(sim.applied_torque()[1], 1.0);
  for (int j = 2; j < atlas().njoints(); ++j)
    EXPECT_EQ(sim.applied_torque()[j], atlas().effort_limit[j]);
}

TEST(RigidHumanoid, SaveAndRestoreReproduceStandingBitwise) {
  for (RigidIntegrator mode : {RigidIntegrator::cvode, RigidIntegrator::semi_implicit}) {
    HumanoidSystem robot(atlas(), default_foot_contacts());
    RigidSimSettings s;
    s.integrator = mode;
    s.noise.joint_position = 1e-3;
    s.noise.force = 5.0;
    RigidSim sim(robot, ContactTerrain::flat(), s);
    Eigen::VectorXd q = atlas().neutral();
    q[2] = 0.95;  // the soles a little above the ground: a small drop
    robot.update(q, Eigen::VectorXd::Zero(atlas().nv));
    double lowest = 1e9;
    for (int i = 0; i < robot.num_contacts(); ++i)
      lowest = std::min(lowest, robot.contact_position(i).z());
    q[2] -= lowest - 0.005;
    sim.reset(q, Eigen::VectorXd::Zero(atlas().nv));
    sim.add_push(WrenchPush::force_push(0.03, 0.02, 200.0, Eigen::Vector3d(1, 0, 0)));
    const Eigen::VectorXd q_ref = q.tail(atlas().njoints());
    auto tick = [&]() {
      const SensorReading r = sim.sense();
      const Eigen::VectorXd tau = 500.0 * (q_ref - r.joint_position) - 5.0 * r.joint_velocity;
      sim.step(tau, 1e-3);
      return r;
    };
    for (int k = 0; k < 20; ++k) tick();
    const RigidSimState saved = sim.save();
    auto record = [&]() {
      std::vector<double> out;
      for (int k = 0; k < 40; ++k) {
        const SensorReading r = tick();
        out.insert(out.end(), sim.q().data(), sim.q().data() + sim.q().size());
        out.insert(out.end(), sim.v().data(), sim.v().data() + sim.v().size());
        out.push_back(r.group_wrench[0].force.z());
        out.push_back(r.joint_position[3]);
      }
      return out;
    };
    const std::vector<double> first = record();
    sim.restore(saved);
    const std::vector<double> second = record();
    ASSERT_EQ(first.size(), second.size());
    EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size() * sizeof(double)), 0)
        << to_string(mode);
  }
}

TEST(RigidHumanoid, PassiveDropCollapsesAndIsDetectedAsAFall) {
  experiments::ClosedLoopConfig c = experiments::load_closed_loop_config(
      std::string(FMPC_SOURCE_DIR) + "/data/sims/drop_atlas.yaml");
  c.rigid_body->sim.integrator = RigidIntegrator::semi_implicit;
  c.rigid_body->sim.fall_height = 0.6;
  const experiments::RigidSimRunResult r = experiments::run_rigid_sim(c, false);
  EXPECT_EQ(r.status, RigidSimStatus::fell);
  EXPECT_TRUE(r.summary["fell"].get<bool>());
}

TEST(RigidHumanoid, ConfigErrorsNameFileLineAndKey) {
  const std::string text =
      "robot: " + kAtlas + "\nduration: 1.0\nsimulator:\n  type: rigid_body\n  integrator: rk45\n";
  try {
    experiments::parse_closed_loop_config(text, "bad.yaml", ".");
    FAIL() << "accepted integrator rk45";
  } catch (const fmpc::experiments::ConfigError& e) {
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_EQ(e.line(), 5);
    EXPECT_EQ(e.key(), "simulator.integrator");
  }
  const std::string posture = "robot: " + kAtlas +
                              "\nduration: 1.0\nsimulator:\n  type: rigid_body\ninitial:\n"
                              "  posture:\n    l_leg_knee: 0.3\n";
  try {
    experiments::parse_closed_loop_config(posture, "bad.yaml", ".");
    FAIL() << "accepted an unknown joint";
  } catch (const fmpc::experiments::ConfigError& e) {
    EXPECT_EQ(e.key(), "initial.posture.l_leg_knee");
    EXPECT_EQ(e.line(), 7);
  }
}

}  // namespace
