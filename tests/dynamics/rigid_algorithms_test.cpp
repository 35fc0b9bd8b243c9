// Rigid-body algorithms checked against each other, closed forms and finite differences.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/dynamics/rigid_sincos.hpp"
#include "rigid_test_util.hpp"

namespace fd = fmpc::dynamics;
using fd::testing::rel_err;

namespace {

class RigidAlgorithms : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override { model = fd::load_urdf(fd::testing::robot_urdf(GetParam())); }
  fd::Model model;
};

Eigen::VectorXd q_at(const fd::Model& m, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                     double t) {
  Eigen::VectorXd out(m.nq);
  fd::integrate(m, q, v, t, out);
  return out;
}

}  // namespace

TEST_P(RigidAlgorithms, TreeHas36DofAndNamedFrames) {
  EXPECT_EQ(model.nq, 37);
  EXPECT_EQ(model.nv, 36);
  EXPECT_EQ(model.nbodies, 31);
  for (const char* f :
       {"pelvis", "torso", "l_sole", "r_sole", "l_toe", "r_toe", "l_sole_fl", "l_sole_fr",
        "l_sole_rl", "l_sole_rr", "r_sole_fl", "r_sole_fr", "r_sole_rl", "r_sole_rr"})
    EXPECT_TRUE(model.has_frame(f)) << f;
  for (int i = 1; i < model.nbodies; ++i) {
    EXPECT_LT(model.parent[i], i);
    EXPECT_LE(model.subtree_end[i], model.subtree_end[model.parent[i]]);
  }
}

TEST_P(RigidAlgorithms, RneaEqualsMassMatrixTimesAccelerationPlusNonlinearEffects) {
  fd::Data data(model);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = fd::testing::random_q(model, rng);
    const Eigen::VectorXd v = fd::testing::random_v(model, rng, 2.0);
    const Eigen::VectorXd a = fd::testing::random_v(model, rng, 5.0);
    const Eigen::VectorXd tau = fd::rnea(model, data, q, v, a);
    const Eigen::MatrixXd M = fd::crba(model, data, q);
    const Eigen::VectorXd b = fd::nonlinear_effects(model, data, q, v);
    EXPECT_LT(rel_err(M * a + b, tau), 1e-12);
    EXPECT_LT(rel_err(M, M.transpose()), 1e-14);
    // M is the Hessian of the kinetic energy: columns from RNEA without gravity and velocity.
    fd::Model no_gravity = model;
    no_gravity.gravity.setZero();
    fd::Data d2(no_gravity);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv);
    for (int k = 0; k < model.nv; k += 7) {
      const Eigen::VectorXd col =
          fd::rnea(no_gravity, d2, q, zero, Eigen::VectorXd::Unit(model.nv, k));
      EXPECT_LT(rel_err(M.col(k), col), 1e-12) << "column " << k;
    }
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff(), 0.0);
  }
}

// The inline joint sine/cosine against libm: within 2 units of 2^-52 |reference| (about one ulp),
// plus |x| 2^-100 for the three-piece pi/2 of the range reduction (it matters only next to the
// zeros of sin and cos at large |x|); libm beyond 1e5, for infinities and NaN.
TEST(RigidSincos, MatchesLibmToAboutOneUlp) {
  const auto check = [](double x) {
    double s = 0.0, c = 0.0;
    fd::joint_sincos(x, s, c);
    const double rs = std::sin(x), rc = std::cos(x);
    const double slack = std::fabs(x) * 0x1p-100 + 0x1p-1074;
    EXPECT_LE(std::fabs(s - rs), 2.0 * 0x1p-52 * std::fabs(rs) + slack) << "sin at " << x;
    EXPECT_LE(std::fabs(c - rc), 2.0 * 0x1p-52 * std::fabs(rc) + slack) << "cos at " << x;
  };
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> small(-10.0, 10.0), large(-1e5, 1e5);
  for (int k = 0; k < 100000; ++k) check(small(rng));
  for (int k = 0; k < 100000; ++k) check(large(rng));
  // Next to the multiples of pi/2 (the zeros and the quadrant boundaries) and pi/4.
  for (int k = -2000; k <= 2000; ++k) {
    const double x = k * (M_PI / 2.0) * (std::abs(k) > 1000 ? 31.0 : 1.0);
    for (double d : {0.0, 1e-12, -1e-9, 1e-5, M_PI / 4.0, -M_PI / 4.0}) check(x + d);
    check(std::nextafter(x, 1e300));
    check(std::nextafter(x, -1e300));
  }
  for (double x = 1e-300; x < 1.0; x *= 1.1) {
    check(x);
    check(-x);
  }
  for (double x : {0.0, -0.0, 1e5, -1e5, 1.5e5, -3e7, 1e300}) check(x);
  double s = 0.0, c = 0.0;
  fd::joint_sincos(std::numeric_limits<double>::infinity(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  fd::joint_sincos(std::numeric_limits<double>::quiet_NaN(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  // The batch form: same values as the scalar one, and all of libm when one angle is out of range.
  std::vector<double> x(9), bs(9), bc(9);
  for (double& xi : x) xi = small(rng);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) x[4] = 2e6;
    fd::joint_sincos(x.data(), 9, bs.data(), bc.data());
    for (int k = 0; k < 9; ++k) {
      fd::joint_sincos(x[k], s, c);
      EXPECT_EQ(bs[k], s) << k;
      EXPECT_EQ(bc[k], c) << k;
    }
  }
  EXPECT_EQ(bs[4], std::sin(2e6));
}

// Every joint of the humanoids is about a signed coordinate axis with a pure-translation
// placement, so RNEA takes its specialized path (component picks, elementary rotations). The same
// model with every joint flagged general goes through the generic (R, p) transforms instead.
TEST_P(RigidAlgorithms, RneaAlignedAxisPathEqualsGenericTransforms) {
  fd::Model generic = model;
  int aligned = 0;
  for (int i = 1; i < model.nbodies; ++i) {
    if (model.axis_type[i] != fd::JointAxis::general && model.placement_is_translation[i])
      ++aligned;
    generic.axis_type[i] = fd::JointAxis::general;
  }
  EXPECT_EQ(aligned, model.njoints());
  fd::Data d1(model), d2(generic);
  std::mt19937 rng(21);
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd q = fd::testing::random_q(model, rng);
    if (trial == 3) q.tail(model.njoints()).array() += 40.0;  // angles far outside [-pi, pi]
    const Eigen::VectorXd v = fd::testing::random_v(model, rng, 2.0);
    const Eigen::VectorXd a = fd::testing::random_v(model, rng, 5.0);
    EXPECT_LT(rel_err(fd::rnea(model, d1, q, v, a), fd::rnea(generic, d2, q, v, a)), 1e-13);
    for (int i = 0; i < model.nbodies; ++i) {
      EXPECT_LT(rel_err(d1.liMi[i].R, d2.liMi[i].R), 1e-14) << "body " << i;
      EXPECT_LT(rel_err(d1.liMi[i].p, d2.liMi[i].p), 1e-15) << "body " << i;
      EXPECT_LT(rel_err(d1.v[i], d2.v[i]), 1e-13) << "body " << i;
      EXPECT_LT(rel_err(d1.a[i], d2.a[i]), 1e-13) << "body " << i;
    }
    EXPECT_LT(
        rel_err(fd::nonlinear_effects(model, d1, q, v), fd::nonlinear_effects(generic, d2, q, v)),
        1e-13);
  }
}

TEST_P(RigidAlgorithms, AbaInvertsRnea) {
  fd::Data data(model);
  std::mt19937 rng(12);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = fd::testing::random_q(model, rng);
    const Eigen::VectorXd v = fd::testing::random_v(model, rng, 2.0);
    const Eigen::VectorXd a = fd::testing::random_v(model, rng, 5.0);
    const Eigen::VectorXd tau = fd::rnea(model, data, q, v, a);
    const Eigen::VectorXd a2 = fd::aba(model, data, q, v, tau);
    EXPECT_LT(rel_err(a2, a), 1e-10);
    // And against the dense solve M^-1 (tau - b).
    const Eigen::MatrixXd M = fd::crba(model, data, q);
    const Eigen::VectorXd b = fd::nonlinear_effects(model, data, q, v);
    const Eigen::VectorXd a3 = M.llt().solve(tau - b);
    EXPECT_LT(rel_err(a2, a3), 1e-10);
  }
}

TEST_P(RigidAlgorithms, AbaExternalWrenchesEqualJacobianTransposeForces) {
  fd::Data data(model);
  std::mt19937 rng(13);
  const Eigen::VectorXd q = fd::testing::random_q(model, rng);
  const Eigen::VectorXd v = fd::testing::random_v(model, rng, 1.0);
  const Eigen::VectorXd tau = fd::testing::random_v(model, rng, 20.0);
  const int frame = model.frame_id("l_sole_fl");
  fd::forward_kinematics(model, data, q);
  const fd::Transform oMf = fd::frame_placement(model, data, frame);
  const Eigen::Vector3d force(30.0, -20.0, 400.0);
  std::vector<fd::Vector6> fext(static_cast<std::size_t>(model.nbodies), fd::Vector6::Zero());
  const int body = model.frames[static_cast<std::size_t>(frame)].body;
  fext[static_cast<std::size_t>(body)] = fd::body_wrench_from_world_point(data, body, oMf.p, force);
  const Eigen::VectorXd a_ext = fd::aba(model, data, q, v, tau, fext);
  Eigen::MatrixXd J(6, model.nv);
  fd::forward_kinematics(model, data, q);
  fd::frame_jacobian(model, data, frame, fd::ReferenceFrame::local_world_aligned, J);
  const Eigen::VectorXd tau_eq = tau + J.topRows<3>().transpose() * force;
  const Eigen::VectorXd a_ref = fd::aba(model, data, q, v, tau_eq);
  EXPECT_LT(rel_err(a_ext, a_ref), 1e-10);
}

TEST_P(RigidAlgorithms, FrameJacobianMatchesFiniteDifferences) {
  fd::Data data(model);
  std::mt19937 rng(14);
  const Eigen::VectorXd q = fd::testing::random_q(model, rng);
  const Eigen::VectorXd v = fd::testing::random_v(model, rng, 1.0);
  const double h = 1e-6;
  for (const char* name : {"l_sole_fl", "r_toe", "torso", "pelvis", "l_arm_hand"}) {
    const int f = model.frame_id(name);
    fd::forward_kinematics(model, data, q, v);
    const fd::Vector6 twist_lwa =
        fd::frame_velocity(model, data, f, fd::ReferenceFrame::local_world_aligned);
    Eigen::MatrixXd J(6, model.nv);
    for (auto ref : {fd::ReferenceFrame::local, fd::ReferenceFrame::world,
                     fd::ReferenceFrame::local_world_aligned}) {
      fd::frame_jacobian(model, data, f, ref, J);
      EXPECT_LT(rel_err(J * v, fd::frame_velocity(model, data, f, ref)), 1e-12)
          << name << " " << fd::to_string(ref);
    }
    // Central differences of the placement along q(t) = q ⊕ v t.
    fd::forward_kinematics(model, data, q_at(model, q, v, h));
    const fd::Transform plus = fd::frame_placement(model, data, f);
    fd::forward_kinematics(model, data, q_at(model, q, v, -h));
    const fd::Transform minus = fd::frame_placement(model, data, f);
    fd::forward_kinematics(model, data, q);
    const fd::Transform now = fd::frame_placement(model, data, f);
    const Eigen::Vector3d pdot = (plus.p - minus.p) / (2 * h);
    const Eigen::Matrix3d W = (plus.R - minus.R) / (2 * h) * now.R.transpose();
    const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
    EXPECT_LT((pdot - twist_lwa.head<3>()).norm(), 1e-7 * (1 + pdot.norm())) << name;
    EXPECT_LT((w - twist_lwa.tail<3>()).norm(), 1e-7 * (1 + w.norm())) << name;
  }
}

TEST_P(RigidAlgorithms, JdotVMatchesFiniteDifferences) {
  fd::Data data(model);
  std::mt19937 rng(15);
  const Eigen::VectorXd q = fd::testing::random_q(model, rng);
  const Eigen::VectorXd v = fd::testing::random_v(model, rng, 1.5);
  const double h = 1e-6;
  Eigen::MatrixXd Jp(6, model.nv), Jm(6, model.nv);
  for (const char* name : {"l_sole_rr", "r_toe", "torso", "r_arm_hand"}) {
    const int f = model.frame_id(name);
    for (auto ref : {fd::ReferenceFrame::local, fd::ReferenceFrame::local_world_aligned}) {
      const fd::Vector6 jdv = fd::frame_jdot_v(model, data, q, v, f, ref);
      fd::forward_kinematics(model, data, q_at(model, q, v, h));
      fd::frame_jacobian(model, data, f, ref, Jp);
      fd::forward_kinematics(model, data, q_at(model, q, v, -h));
      fd::frame_jacobian(model, data, f, ref, Jm);
      fd::Vector6 fdiff = (Jp - Jm) * v / (2 * h);
      if (ref == fd::ReferenceFrame::local) {
        // d/dt of the local twist is the spatial acceleration; the classical one adds w x v.
        fd::forward_kinematics(model, data, q, v);
        const fd::Vector6 tw = fd::frame_velocity(model, data, f, ref);
        fdiff.head<3>() += tw.tail<3>().cross(tw.head<3>());
      }
      EXPECT_LT((jdv - fdiff).norm(), 1e-6 * (1 + fdiff.norm()))
          << name << " " << fd::to_string(ref);
    }
  }
}

TEST_P(RigidAlgorithms, CentroidalMomentumMatrixMatchesSumOfBodyMomenta) {
  fd::Data data(model), d2(model);
  std::mt19937 rng(16);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = fd::testing::random_q(model, rng);
    const Eigen::VectorXd v = fd::testing::random_v(model, rng, 2.0);
    fd::centroidal(model, data, q, v);
    // Independent sum over bodies in the world: p = Σ m_i ċ_i, k_G = Σ (c_i - c) x m_i ċ_i + R_i
    // I_i R_iᵀ w_i.
    fd::forward_kinematics(model, d2, q, v);
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), k = Eigen::Vector3d::Zero(),
                    mc = Eigen::Vector3d::Zero();
    double mass = 0.0;
    for (int i = 0; i < model.nbodies; ++i) {
      const fd::Inertia& I = model.inertia[static_cast<std::size_t>(i)];
      mc += I.mass * d2.oMi[i].apply(I.com());
      mass += I.mass;
    }
    const Eigen::Vector3d c = mc / mass;
    for (int i = 0; i < model.nbodies; ++i) {
      const fd::Inertia& I = model.inertia[static_cast<std::size_t>(i)];
      const fd::Transform& X = d2.oMi[i];
      const Eigen::Vector3d w = X.R * d2.v[i].tail<3>();
      const Eigen::Vector3d ci = X.apply(I.com());
      const Eigen::Vector3d vci = X.R * (d2.v[i].head<3>() + d2.v[i].tail<3>().cross(I.com()));
      const Eigen::Matrix3d Ic =
          I.I - I.mass * (I.com().squaredNorm() * Eigen::Matrix3d::Identity() -
                          I.com() * I.com().transpose());
      p += I.mass * vci;
      k += (ci - c).cross(I.mass * vci) + X.R * Ic * X.R.transpose() * w;
    }
    EXPECT_LT((data.com - c).norm(), 1e-12);
    EXPECT_LT((data.hg.head<3>() - p).norm(), 1e-10 * (1 + p.norm()));
    EXPECT_LT((data.hg.tail<3>() - k).norm(), 1e-10 * (1 + k.norm()));
    const fd::Vector6 h2 = fd::centroidal_momentum(model, d2, q, v);
    EXPECT_LT((h2 - data.hg).norm(), 1e-10 * (1 + h2.norm()));
    EXPECT_LT((data.Jcom * v - p / mass).norm(), 1e-12 * (1 + p.norm()));
  }
}

TEST_P(RigidAlgorithms, MassMatrixFromCentroidalPassEqualsCrbaAndItsVelocityPassEqualsKinematics) {
  // The whole-body QP takes M and J̇v from one centroidal() pass: the same numbers (bit for bit)
  // as crba(q) and forward_kinematics(q, v) on their own.
  fd::Data data(model), d2(model);
  std::mt19937 rng(18);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = fd::testing::random_q(model, rng);
    const Eigen::VectorXd v = fd::testing::random_v(model, rng, 2.0);
    fd::centroidal(model, data, q, v);
    const Eigen::MatrixXd M = fd::crba_from_composites(model, data);
    EXPECT_TRUE(M == fd::crba(model, d2, q));
    fd::forward_kinematics(model, d2, q, v);
    for (int i = 0; i < model.nbodies; ++i) {
      EXPECT_TRUE(data.v[i] == d2.v[i]) << "body " << i;
      EXPECT_TRUE(data.a[i] == d2.a[i]) << "body " << i;
      EXPECT_TRUE(data.oMi[i].R == d2.oMi[i].R && data.oMi[i].p == d2.oMi[i].p) << "body " << i;
    }
  }
}

TEST_P(RigidAlgorithms, CentroidalBiasMatchesFiniteDifferencesAndNewtonEuler) {
  fd::Data data(model), d2(model);
  std::mt19937 rng(17);
  const Eigen::VectorXd q = fd::testing::random_q(model, rng);
  const Eigen::VectorXd v = fd::testing::random_v(model, rng, 1.5);
  const double h = 1e-6;
  fd::centroidal(model, data, q, v);
  const fd::Vector6 bias = data.dAg_v;
  const Eigen::MatrixXd Ag = data.Ag;
  fd::centroidal_map(model, d2, q_at(model, q, v, h));
  const Eigen::VectorXd hp = d2.Ag * v;
  fd::centroidal_map(model, d2, q_at(model, q, v, -h));
  const Eigen::VectorXd hm = d2.Ag * v;
  const Eigen::VectorXd fdiff = (hp - hm) / (2 * h);
  EXPECT_LT((bias - fdiff).norm(), 1e-6 * (1 + fdiff.norm()));
  // Newton-Euler: ḣ_G = Ag a + Ȧg v is the applied wrench at the base plus gravity.
  const Eigen::VectorXd a = fd::testing::random_v(model, rng, 3.0);
  const Eigen::VectorXd tau = fd::rnea(model, d2, q, v, a);
  fd::forward_kinematics(model, d2, q);
  fd::Vector6 F = d2.oMi[0].act_force(tau.head<6>());
  const double mass = model.total_mass();
  fd::Vector6 hdot;
  hdot.head<3>() = F.head<3>() + mass * model.gravity;
  hdot.tail<3>() = F.tail<3>() - data.com.cross(F.head<3>());
  EXPECT_LT((Ag * a + bias - hdot).norm(), 1e-9 * (1 + hdot.norm()));
}

TEST_P(RigidAlgorithms, ComJacobianMatchesFiniteDifferences) {
  fd::Data data(model);
  std::mt19937 rng(18);
  const Eigen::VectorXd q = fd::testing::random_q(model, rng);
  const Eigen::VectorXd v = fd::testing::random_v(model, rng, 1.0);
  const double h = 1e-6;
  const Eigen::MatrixXd J = fd::com_jacobian(model, data, q);
  fd::forward_kinematics(model, data, q_at(model, q, v, h));
  const Eigen::Vector3d cp = fd::center_of_mass(model, data);
  fd::forward_kinematics(model, data, q_at(model, q, v, -h));
  const Eigen::Vector3d cm = fd::center_of_mass(model, data);
  EXPECT_LT((J * v - (cp - cm) / (2 * h)).norm(), 1e-8);
}

TEST_P(RigidAlgorithms, KineticEnergyIsHalfVMv) {
  fd::Data data(model);
  std::mt19937 rng(19);
  const Eigen::VectorXd q = fd::testing::random_q(model, rng);
  const Eigen::VectorXd v = fd::testing::random_v(model, rng, 2.0);
  const Eigen::MatrixXd M = fd::crba(model, data, q);
  fd::forward_kinematics(model, data, q, v);
  EXPECT_NEAR(fd::kinetic_energy(model, data), 0.5 * v.dot(M * v), 1e-10 * v.dot(M * v));
  // Potential energy gradient is the gravity part of RNEA: g(q) = ∂U/∂q along q ⊕ e_k t.
  const Eigen::VectorXd g = fd::nonlinear_effects(model, data, q, Eigen::VectorXd::Zero(model.nv));
  const double h = 1e-6;
  for (int k = 0; k < model.nv; k += 5) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(model.nv, k);
    fd::forward_kinematics(model, data, q_at(model, q, e, h));
    const double up = fd::potential_energy(model, data);
    fd::forward_kinematics(model, data, q_at(model, q, e, -h));
    const double um = fd::potential_energy(model, data);
    EXPECT_NEAR((up - um) / (2 * h), g[k], 1e-6 * (1 + std::abs(g[k]))) << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, RigidAlgorithms, ::testing::Values("atlas", "escher"));

TEST(RigidBody, SingleFloatingBodyMatchesNewtonEulerClosedForm) {
  // One free body: M = I (6x6 in the body frame), b = v x* I v - I (Rᵀ g, 0).
  const std::string xml = R"(<robot name="brick"><link name="b"><inertial>
      <origin xyz="0.1 -0.05 0.2" rpy="0.3 0.2 0.1"/><mass value="3.0"/>
      <inertia ixx="0.2" ixy="0.01" ixz="-0.02" iyy="0.3" iyz="0.015" izz="0.4"/>
      </inertial></link></robot>)";
  const fd::Model m = fd::load_urdf_string(xml, "brick");
  fd::Data data(m);
  Eigen::VectorXd q(7), v(6), a(6);
  q << 0.3, -0.2, 1.0, Eigen::Vector4d(0.9, 0.1, -0.3, 0.2).normalized();
  v << 0.5, -1.0, 0.2, 1.5, -0.7, 2.0;
  a << 1.0, 2.0, -3.0, 0.5, 0.1, -0.4;
  const fd::Matrix6 I = m.inertia[0].matrix();
  EXPECT_LT(rel_err(fd::crba(m, data, q), I), 1e-14);
  const Eigen::Matrix3d R = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).toRotationMatrix();
  fd::Vector6 ag = fd::Vector6::Zero();
  ag.head<3>() = R.transpose() * m.gravity;
  const fd::Vector6 b = fd::cross_force(v, I * v) - I * ag;
  EXPECT_LT(rel_err(fd::nonlinear_effects(m, data, q, v), b), 1e-14);
  EXPECT_LT(rel_err(fd::rnea(m, data, q, v, a), I * a + b), 1e-14);
}

TEST(RigidBody, GeneralAxisJointsAgreeAcrossAlgorithms) {
  const std::string xml = R"(<robot name="chain">
    <link name="base"><inertial><origin xyz="0 0 0"/><mass value="5"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.15"/></inertial></link>
    <link name="l1"><inertial><origin xyz="0.1 0.05 -0.2" rpy="0.2 0 0.1"/><mass value="2"/>
      <inertia ixx="0.05" ixy="0.001" ixz="0" iyy="0.04" iyz="0" izz="0.03"/></inertial></link>
    <link name="l2"><inertial><origin xyz="0 0.1 -0.1"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
    <link name="tip"/>
    <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
      <origin xyz="0.1 0.2 -0.1" rpy="0.3 -0.2 0.5"/><axis xyz="0.3 0.5 0.8"/>
      <limit lower="-2" upper="2" effort="10" velocity="5"/></joint>
    <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
      <origin xyz="0 0 -0.3" rpy="0 0.4 0"/><axis xyz="0 -1 0"/></joint>
    <joint name="tipj" type="fixed"><parent link="l2"/><child link="tip"/>
      <origin xyz="0 0.2 -0.1"/></joint></robot>)";
  const fd::Model m = fd::load_urdf_string(xml, "chain");
  ASSERT_EQ(m.nv, 8);
  EXPECT_EQ(m.axis_type[1], fd::JointAxis::general);
  EXPECT_EQ(m.axis_type[2], fd::JointAxis::y);
  fd::Data data(m);
  std::mt19937 rng(3);
  const Eigen::VectorXd q = fd::testing::random_q(m, rng);
  const Eigen::VectorXd v = fd::testing::random_v(m, rng, 2.0);
  const Eigen::VectorXd a = fd::testing::random_v(m, rng, 2.0);
  const Eigen::VectorXd tau = fd::rnea(m, data, q, v, a);
  const Eigen::MatrixXd M = fd::crba(m, data, q);
  const Eigen::VectorXd b = fd::nonlinear_effects(m, data, q, v);
  EXPECT_LT(rel_err(M * a + b, tau), 1e-12);
  EXPECT_LT(rel_err(fd::aba(m, data, q, v, tau), a), 1e-10);
  // Tip point velocity against finite differences of its position.
  const int tip = m.frame_id("tip");
  fd::forward_kinematics(m, data, q, v);
  const Eigen::Vector3d vel =
      fd::frame_velocity(m, data, tip, fd::ReferenceFrame::local_world_aligned).head<3>();
  const double h = 1e-6;
  Eigen::VectorXd qp(m.nq), qm(m.nq);
  fd::integrate(m, q, v, h, qp);
  fd::integrate(m, q, v, -h, qm);
  fd::forward_kinematics(m, data, qp);
  const Eigen::Vector3d pp = fd::frame_placement(m, data, tip).p;
  fd::forward_kinematics(m, data, qm);
  const Eigen::Vector3d pm = fd::frame_placement(m, data, tip).p;
  EXPECT_LT((vel - (pp - pm) / (2 * h)).norm(), 1e-8);
}

TEST(RigidBody, RefusesWrongSizesAndBadUrdf) {
  const fd::Model m = fd::load_urdf(fd::testing::robot_urdf("atlas"));
  fd::Data data(m);
  const Eigen::VectorXd q = m.neutral();
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv);
  try {
    fd::rnea(m, data, q, v, Eigen::VectorXd::Zero(5));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "a: expected size 36, got 5");
  }
  EXPECT_THROW(fd::aba(m, data, Eigen::VectorXd::Zero(36), v, v), std::invalid_argument);
  EXPECT_THROW(fd::load_urdf("/nonexistent.urdf"), std::invalid_argument);
  EXPECT_THROW(fd::load_urdf_string("<robot name='x'><link name='a'/></robot>"),
               std::invalid_argument);  // massless base
  EXPECT_THROW(m.frame_id("no_such_frame"), std::invalid_argument);
}
