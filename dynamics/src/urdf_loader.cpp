// URDF -> Model through urdfdom: the root link is the floating base, revolute/continuous joints
// become bodies in depth-first order, fixed joints are folded into their parent body (inertia
// merged, the link kept as a frame).
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/miqp/refuse.hpp"

namespace fmpc::dynamics {
namespace {

using miqp::fail;

Transform to_transform(const urdf::Pose& pose) {
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  Transform t;
  t.R = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  t.p = Vector3(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

// Inertia of a link in its own frame (zero if the link has none).
Inertia link_inertia(const urdf::Link& link, const std::string& source) {
  if (!link.inertial) return {};
  const urdf::Inertial& in = *link.inertial;
  if (!(std::isfinite(in.mass) && in.mass >= 0.0))
    fail(source, "link '" + link.name + "' mass: expected >= 0, got " + std::to_string(in.mass));
  Matrix3 Ic;
  Ic << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (in.mass > 0.0) {
    Eigen::SelfAdjointEigenSolver<Matrix3> eig(Ic);
    if (eig.eigenvalues().minCoeff() <= 0.0)
      fail(source, "link '" + link.name +
                       "' inertia: expected a positive definite matrix, got smallest eigenvalue " +
                       std::to_string(eig.eigenvalues().minCoeff()));
  }
  const Transform origin = to_transform(in.origin);
  const Matrix3 I_link = origin.R * Ic * origin.R.transpose();
  return Inertia::from_com(in.mass, origin.p, I_link);
}

struct Builder {
  const std::string& source;
  Model model;

  // Adds `link` (already reached through `parent_body` with placement bodyXlink `X`) and its
  // descendants.
  void visit(const urdf::Link& link, int body, const Transform& bodyXlink) {
    model.frames.push_back(Frame{link.name, body, bodyXlink});
    model.inertia[static_cast<std::size_t>(body)] +=
        link_inertia(link, source).transformed(bodyXlink);
    for (const urdf::JointSharedPtr& joint : link.child_joints) {
      const urdf::LinkConstSharedPtr child = [&] {
        for (const urdf::LinkSharedPtr& l : link.child_links)
          if (l->name == joint->child_link_name) return urdf::LinkConstSharedPtr(l);
        return urdf::LinkConstSharedPtr();
      }();
      if (!child) fail(source, "joint '" + joint->name + "': child link not found");
      const Transform X = bodyXlink * to_transform(joint->parent_to_joint_origin_transform);
      if (joint->type == urdf::Joint::FIXED) {
        visit(*child, body, X);
        continue;
      }
      if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS)
        fail(source, "joint '" + joint->name +
                         "' type: expected revolute, continuous or fixed, got another type");
      const int id = model.nbodies++;
      model.parent.push_back(body);
      model.subtree_end.push_back(0);
      model.joint_placement.push_back(X);
      Vector3 axis(joint->axis.x, joint->axis.y, joint->axis.z);
      if (!(axis.norm() > 0.0)) fail(source, "joint '" + joint->name + "' axis: expected nonzero");
      axis.normalize();
      JointAxis type = JointAxis::general;
      double sign = 1.0;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(std::abs(axis[k]) - 1.0) < 1e-12) {
          type = static_cast<JointAxis>(k);
          sign = axis[k] > 0.0 ? 1.0 : -1.0;
          axis = Vector3::Zero();
          axis[k] = sign;
        }
      }
      model.axis.push_back(axis);
      model.axis_type.push_back(type);
      model.axis_sign.push_back(sign);
      model.placement_is_translation.push_back(X.R == Matrix3::Identity() ? 1 : 0);
      model.inertia.emplace_back();
      model.body_names.push_back(child->name);
      model.joint_names.push_back(joint->name);
      double lo = -INFINITY, hi = INFINITY, vel = INFINITY, eff = INFINITY;
      if (joint->type == urdf::Joint::REVOLUTE) {
        if (!joint->limits) fail(source, "joint '" + joint->name + "' limit: expected, got none");
        lo = joint->limits->lower;
        hi = joint->limits->upper;
        if (!(lo < hi))
          fail(source, "joint '" + joint->name + "' limit: expected lower < upper, got " +
                           std::to_string(lo) + " >= " + std::to_string(hi));
      }
      if (joint->limits) {
        if (joint->limits->velocity > 0.0) vel = joint->limits->velocity;
        if (joint->limits->effort > 0.0) eff = joint->limits->effort;
      }
      lower.push_back(lo);
      upper.push_back(hi);
      velocity.push_back(vel);
      effort.push_back(eff);
      visit(*child, id, Transform::identity());
      model.subtree_end[static_cast<std::size_t>(id)] = model.nbodies;
    }
  }

  std::vector<double> lower, upper, velocity, effort;
};

Model build(const urdf::ModelInterfaceSharedPtr& urdf_model, const std::string& source) {
  if (!urdf_model) fail(source, "expected a valid URDF document");
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (!root) fail(source, "expected a root link");
  Builder b{source, {}, {}, {}, {}, {}};
  Model& m = b.model;
  m.name = urdf_model->getName();
  m.nbodies = 1;
  m.parent = {-1};
  m.subtree_end = {0};
  m.joint_placement = {Transform::identity()};
  m.axis = {Vector3::Zero()};
  m.axis_type = {JointAxis::general};
  m.axis_sign = {1.0};
  m.placement_is_translation = {0};
  m.inertia = {Inertia{}};
  m.body_names = {root->name};
  m.joint_names = {"root"};
  b.visit(*root, 0, Transform::identity());
  m.subtree_end[0] = m.nbodies;
  const int nj = m.nbodies - 1;
  m.nq = 7 + nj;
  m.nv = 6 + nj;
  m.lower_limit = Eigen::Map<const Eigen::VectorXd>(b.lower.data(), nj);
  m.upper_limit = Eigen::Map<const Eigen::VectorXd>(b.upper.data(), nj);
  m.velocity_limit = Eigen::Map<const Eigen::VectorXd>(b.velocity.data(), nj);
  m.effort_limit = Eigen::Map<const Eigen::VectorXd>(b.effort.data(), nj);
  for (int i = 0; i < m.nbodies; ++i) {
    if (!(m.inertia[static_cast<std::size_t>(i)].mass > 0.0))
      fail(source, "body '" + m.body_names[static_cast<std::size_t>(i)] +
                       "' mass: expected > 0 (a moving body needs inertia), got 0");
  }
  return m;
}

}  // namespace

Model load_urdf_string(const std::string& xml, const std::string& source) {
  return build(urdf::parseURDF(xml), source);
}

Model load_urdf(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": expected a readable URDF file");
  std::ostringstream os;
  os << in.rdbuf();
  return build(urdf::parseURDF(os.str()), path);
}

}  // namespace fmpc::dynamics
