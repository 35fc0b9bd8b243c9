#pragma once
// Spatial algebra on fixed-size types (Featherstone, "Rigid Body Dynamics Algorithms", ch. 2),
// with 6-vectors ordered [linear; angular] (the same order as the floating-base part of v).
//
//  - Motion m = (v, w): v the velocity of the point at the frame origin, w the angular velocity.
//  - Force  f = (f, n): n the moment about the frame origin.
//  - Transform aXb = {R, p}: a point x_b in frame b is x_a = R x_b + p in frame a.
//  - Inertia {m, h, I}: mass, first moment h = m c and rotational inertia about the frame origin
//    (not about the CoM), so that inertias expressed in one frame add term by term.

#include <Eigen/Core>
#include <Eigen/Geometry>

/// Forces inlining of the small spatial operations inside the traversals (GCC and Clang).
#define FMPC_SPATIAL_INLINE inline

namespace fmpc::dynamics {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// Skew-symmetric matrix [a]x with [a]x b = a x b.
inline Matrix3 skew(const Vector3& a) {
  Matrix3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

/// Rigid transform aXb (see the header comment for its meaning).
struct Transform {
  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();

  static Transform identity() { return {}; }
  /// aXb * bXc = aXc.
  FMPC_SPATIAL_INLINE Transform operator*(const Transform& b) const {
    return {R * b.R, R * b.p + p};
  }
  Transform inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
  /// Point in b coordinates to a coordinates.
  FMPC_SPATIAL_INLINE Vector3 apply(const Vector3& x) const { return R * x + p; }

  /// Motion in b coordinates to a coordinates.
  FMPC_SPATIAL_INLINE Vector6 act_motion(const Vector6& m) const {
    Vector6 out;
    out.tail<3>() = R * m.tail<3>();
    out.head<3>() = R * m.head<3>() + p.cross(out.tail<3>());
    return out;
  }
  /// Motion in a coordinates to b coordinates.
  FMPC_SPATIAL_INLINE Vector6 act_inv_motion(const Vector6& m) const {
    Vector6 out;
    out.tail<3>() = R.transpose() * m.tail<3>();
    out.head<3>() = R.transpose() * (m.head<3>() - p.cross(m.tail<3>()));
    return out;
  }
  /// Force in b coordinates to a coordinates.
  FMPC_SPATIAL_INLINE Vector6 act_force(const Vector6& f) const {
    Vector6 out;
    out.head<3>() = R * f.head<3>();
    out.tail<3>() = R * f.tail<3>() + p.cross(out.head<3>());
    return out;
  }
  /// Force in a coordinates to b coordinates.
  FMPC_SPATIAL_INLINE Vector6 act_inv_force(const Vector6& f) const {
    Vector6 out;
    out.head<3>() = R.transpose() * f.head<3>();
    out.tail<3>() = R.transpose() * (f.tail<3>() - p.cross(f.head<3>()));
    return out;
  }
  /// 6x6 matrix of act_motion.
  Matrix6 motion_matrix() const {
    Matrix6 X;
    X.topLeftCorner<3, 3>() = R;
    X.topRightCorner<3, 3>() = skew(p) * R;
    X.bottomLeftCorner<3, 3>().setZero();
    X.bottomRightCorner<3, 3>() = R;
    return X;
  }
};

/// Motion cross product m1 x m2.
FMPC_SPATIAL_INLINE Vector6 cross_motion(const Vector6& m1, const Vector6& m2) {
  Vector6 out;
  const Vector3 w = m1.tail<3>();
  out.head<3>() = w.cross(m2.head<3>()) + m1.head<3>().cross(m2.tail<3>());
  out.tail<3>() = w.cross(m2.tail<3>());
  return out;
}

/// Force cross product m x* f.
FMPC_SPATIAL_INLINE Vector6 cross_force(const Vector6& m, const Vector6& f) {
  Vector6 out;
  const Vector3 w = m.tail<3>();
  out.head<3>() = w.cross(f.head<3>());
  out.tail<3>() = w.cross(f.tail<3>()) + m.head<3>().cross(f.head<3>());
  return out;
}

/// Rigid-body inertia about a frame origin (mass, first moment, rotational inertia about the
/// origin). Additive in a common frame.
struct Inertia {
  double mass = 0.0;
  Vector3 h = Vector3::Zero();  ///< first moment m c
  Matrix3 I = Matrix3::Zero();  ///< rotational inertia about the origin (symmetric)

  /// From mass, CoM c and rotational inertia about the CoM.
  static Inertia from_com(double mass, const Vector3& c, const Matrix3& I_com) {
    Inertia out;
    out.mass = mass;
    out.h = mass * c;
    out.I = I_com + mass * (c.squaredNorm() * Matrix3::Identity() - c * c.transpose());
    return out;
  }
  Vector3 com() const { return mass > 0.0 ? Vector3(h / mass) : Vector3::Zero(); }
  FMPC_SPATIAL_INLINE Inertia& operator+=(const Inertia& o) {
    mass += o.mass;
    h += o.h;
    I += o.I;
    return *this;
  }
  /// Momentum (force-like) of the motion m: (m v + w x h, h x v + I w).
  FMPC_SPATIAL_INLINE Vector6 operator*(const Vector6& m) const {
    Vector6 out;
    const Vector3 v = m.head<3>();
    const Vector3 w = m.tail<3>();
    out.head<3>() = mass * v + w.cross(h);
    out.tail<3>() = h.cross(v) + I * w;
    return out;
  }
  /// The inertia expressed in frame a when *this is expressed in frame b (X = aXb).
  FMPC_SPATIAL_INLINE Inertia transformed(const Transform& X) const {
    Inertia out;
    out.mass = mass;
    const Vector3 hr = X.R * h;
    out.h = hr + mass * X.p;
    const Vector3& p = X.p;
    out.I = X.R * I * X.R.transpose();
    const double s = mass * p.squaredNorm() + 2.0 * p.dot(hr);
    out.I.diagonal().array() += s;
    out.I -= hr * p.transpose() + p * hr.transpose() + mass * p * p.transpose();
    return out;
  }
  /// The 6x6 matrix of operator*.
  FMPC_SPATIAL_INLINE Matrix6 matrix() const {
    Matrix6 M;
    const Matrix3 H = skew(h);
    M.topLeftCorner<3, 3>() = mass * Matrix3::Identity();
    M.topRightCorner<3, 3>() = -H;
    M.bottomLeftCorner<3, 3>() = H;
    M.bottomRightCorner<3, 3>() = I;
    return M;
  }
};

}  // namespace fmpc::dynamics
