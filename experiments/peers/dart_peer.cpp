// DART peer: the same URDF loaded by DART 6.12's DartLoader with a floating root.
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "fmpc/experiments/dynamics_peers.hpp"

#ifdef FMPC_HAVE_DART
#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/DegreeOfFreedom.hpp>
#include <dart/dynamics/FreeJoint.hpp>
#include <dart/dynamics/Inertia.hpp>
#include <dart/dynamics/Joint.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <dart/utils/urdf/DartLoader.hpp>
#endif

namespace fmpc::experiments::peers {

#ifndef FMPC_HAVE_DART

bool have_dart() { return false; }
std::unique_ptr<DynamicsPeer> make_dart_peer(const std::string&, const dynamics::Model&) {
  throw std::runtime_error("DART: not found at configure time (install libdart-utils-urdf-dev)");
}

#else

bool have_dart() { return true; }

namespace {

namespace fd = fmpc::dynamics;

class DartPeer final : public DynamicsPeer {
 public:
  DartPeer(const std::string& urdf_path, const fd::Model& model) : nv_(model.nv) {
    {
      // DART warns on std::cerr about every massless frame link (sole points, torso frame);
      // they are welded to massive bodies, so the warnings say nothing here.
      std::ostringstream quiet;
      std::streambuf* old = std::cerr.rdbuf(quiet.rdbuf());
      dart::utils::DartLoader::Options options;
      options.mDefaultRootJointType = dart::utils::DartLoader::RootJointType::FLOATING;
      options.mDefaultInertia =
          dart::dynamics::Inertia(0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero());
      dart::utils::DartLoader loader(options);
      skel_ = loader.parseSkeleton(dart::common::Uri::createFromPath(urdf_path));
      std::cerr.rdbuf(old);
    }
    if (!skel_) throw std::runtime_error("DART: could not load " + urdf_path);
    if (static_cast<int>(skel_->getNumDofs()) != nv_)
      throw std::runtime_error("DART: dof count differs from the fmpc model");
    skel_->setGravity(model.gravity);
    // fmpc index -> DART index. Base: fmpc [lin, ang] <- DART [ang, lin].
    perm_.resize(nv_);
    for (int k = 0; k < 3; ++k) {
      perm_[k] = 3 + k;
      perm_[3 + k] = k;
    }
    for (int j = 0; j < model.njoints(); ++j) {
      const dart::dynamics::Joint* joint =
          skel_->getJoint(model.joint_names[static_cast<std::size_t>(j + 1)]);
      if (!joint) throw std::runtime_error("DART: joint missing");
      perm_[6 + j] = static_cast<int>(joint->getDof(0)->getIndexInSkeleton());
    }
    if (skel_->getRootJoint()->getType() != dart::dynamics::FreeJoint::getStaticType())
      throw std::runtime_error("DART: root joint is not a free joint");
  }
  std::string name() const override { return "dart"; }

  Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& q) override {
    set_q(q);
    const Eigen::MatrixXd& Md = skel_->getMassMatrix();
    Eigen::MatrixXd M(nv_, nv_);
    for (int i = 0; i < nv_; ++i)
      for (int j = 0; j < nv_; ++j) M(i, j) = Md(perm_[i], perm_[j]);
    return M;
  }
  Eigen::VectorXd bias(const Eigen::VectorXd& q, const Eigen::VectorXd& v) override {
    set_q(q);
    skel_->setVelocities(to_dart(v));
    return from_dart(skel_->getCoriolisAndGravityForces());
  }
  Eigen::VectorXd inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                   const Eigen::VectorXd& a) override {
    set_q(q);
    skel_->setVelocities(to_dart(v));
    skel_->setAccelerations(to_dart(a));
    skel_->computeInverseDynamics(false, false, false);
    return from_dart(skel_->getForces());
  }
  Eigen::VectorXd forward_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                   const Eigen::VectorXd& tau) override {
    set_q(q);
    skel_->setVelocities(to_dart(v));
    skel_->setForces(to_dart(tau));
    skel_->computeForwardDynamics();
    return from_dart(skel_->getAccelerations());
  }
  fd::Vector6 centroidal_momentum(const Eigen::VectorXd& q, const Eigen::VectorXd& v) override {
    set_q(q);
    skel_->setVelocities(to_dart(v));
    return momentum();
  }

  void prepare(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
               const Eigen::VectorXd& a_or_tau) override {
    qd_ = to_dart_q(q);
    vd_ = to_dart(v);
    ad_ = to_dart(a_or_tau);
  }
  void run(Kernel k) override {
    skel_->setPositions(qd_);
    switch (k) {
      case Kernel::crba:
        skel_->getMassMatrix();
        return;
      case Kernel::rnea:
        skel_->setVelocities(vd_);
        skel_->setAccelerations(ad_);
        skel_->computeInverseDynamics(false, false, false);
        return;
      case Kernel::aba:
        skel_->setVelocities(vd_);
        skel_->setForces(ad_);
        skel_->computeForwardDynamics();
        return;
      case Kernel::centroidal:
        skel_->setVelocities(vd_);
        sink_ += momentum()[0];
        return;
    }
  }
  std::string describe(Kernel k) const override {
    switch (k) {
      case Kernel::crba:
        return "setPositions + getMassMatrix";
      case Kernel::rnea:
        return "setPositions/Velocities/Accelerations + computeInverseDynamics";
      case Kernel::aba:
        return "setPositions/Velocities/Forces + computeForwardDynamics";
      case Kernel::centroidal:
        return "setPositions/Velocities + getCOM + sum of body momenta (momentum only, no matrix)";
    }
    return "";
  }

 private:
  Eigen::VectorXd to_dart_q(const Eigen::VectorXd& q) const {
    Eigen::Isometry3d tf = Eigen::Isometry3d::Identity();
    tf.linear() = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized().toRotationMatrix();
    tf.translation() = q.head<3>();
    Eigen::VectorXd qd(nv_);
    qd.head<6>() = dart::dynamics::FreeJoint::convertToPositions(tf);
    for (int j = 6; j < nv_; ++j) qd[perm_[j]] = q[j + 1];
    return qd;
  }
  void set_q(const Eigen::VectorXd& q) { skel_->setPositions(to_dart_q(q)); }
  Eigen::VectorXd to_dart(const Eigen::VectorXd& x) const {
    Eigen::VectorXd y(nv_);
    for (int i = 0; i < nv_; ++i) y[perm_[i]] = x[i];
    return y;
  }
  Eigen::VectorXd from_dart(const Eigen::VectorXd& y) const {
    Eigen::VectorXd x(nv_);
    for (int i = 0; i < nv_; ++i) x[i] = y[perm_[i]];
    return x;
  }
  // Sum over bodies of DART's body-frame momenta G V ([angular; linear] about the body
  // origin), moved to the world and then to the CoM.
  fd::Vector6 momentum() const {
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), k = Eigen::Vector3d::Zero();
    for (std::size_t b = 0; b < skel_->getNumBodyNodes(); ++b) {
      const dart::dynamics::BodyNode* body = skel_->getBodyNode(b);
      const Eigen::Vector6d h = body->getSpatialInertia() * body->getSpatialVelocity();
      const Eigen::Isometry3d& X = body->getWorldTransform();
      const Eigen::Vector3d f = X.linear() * h.tail<3>();
      p += f;
      k += X.linear() * h.head<3>() + X.translation().cross(f);
    }
    const Eigen::Vector3d c = skel_->getCOM();
    fd::Vector6 out;
    out.head<3>() = p;
    out.tail<3>() = k - c.cross(p);
    return out;
  }

  int nv_;
  dart::dynamics::SkeletonPtr skel_;
  std::vector<int> perm_;
  Eigen::VectorXd qd_, vd_, ad_;
  double sink_ = 0.0;
};

}  // namespace

std::unique_ptr<DynamicsPeer> make_dart_peer(const std::string& urdf_path,
                                             const dynamics::Model& model) {
  return std::make_unique<DartPeer>(urdf_path, model);
}

#endif

}  // namespace fmpc::experiments::peers
