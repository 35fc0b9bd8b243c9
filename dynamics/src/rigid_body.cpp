// Rigid-body algorithms over the floating-base tree (conventions in rigid_body.hpp). Equation
// and table numbers refer to Featherstone, "Rigid Body Dynamics Algorithms" (2008).
#include "fmpc/dynamics/rigid_body.hpp"

#include "fmpc/dynamics/rigid_sincos.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fmpc::dynamics {
namespace {

void check_size(const char* name, Eigen::Index got, int expected) {
  if (got == expected) return;
  std::ostringstream os;
  os << name << ": expected size " << expected << ", got " << got;
  throw std::invalid_argument(os.str());
}

// parentXbody of a revolute joint at angle q (sine sq, cosine cq): joint_placement * Rot(axis,
// q). The rotation only changes two columns of R, so the aligned cases cost 12 multiplications.
FMPC_SPATIAL_INLINE void joint_transform(const Model& m, int i, double q, double sq, double cq,
                                         Transform& out) {
  const Transform& J = m.joint_placement[i];
  out.p = J.p;
  switch (m.axis_type[i]) {
    case JointAxis::x: {
      const double c = cq, s = sq * m.axis_sign[i];
      out.R.col(0) = J.R.col(0);
      out.R.col(1) = c * J.R.col(1) + s * J.R.col(2);
      out.R.col(2) = c * J.R.col(2) - s * J.R.col(1);
      break;
    }
    case JointAxis::y: {
      const double c = cq, s = sq * m.axis_sign[i];
      out.R.col(1) = J.R.col(1);
      out.R.col(2) = c * J.R.col(2) + s * J.R.col(0);
      out.R.col(0) = c * J.R.col(0) - s * J.R.col(2);
      break;
    }
    case JointAxis::z: {
      const double c = cq, s = sq * m.axis_sign[i];
      out.R.col(2) = J.R.col(2);
      out.R.col(0) = c * J.R.col(0) + s * J.R.col(1);
      out.R.col(1) = c * J.R.col(1) - s * J.R.col(0);
      break;
    }
    case JointAxis::general:
      out.R = J.R * Eigen::AngleAxisd(q, m.axis[i]).toRotationMatrix();
      break;
  }
}

// data.sin_q, data.cos_q of every joint angle, before a traversal: independent of it, so they
// pipeline (and vectorize) instead of sitting on each body's dependency chain.
void joint_sincos_pass(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  joint_sincos(q.data() + 7, model.njoints(), data.sin_q.data(), data.cos_q.data());
}

// parentXbody of body i >= 1 after joint_sincos_pass.
FMPC_SPATIAL_INLINE void joint_transform(const Model& m, const Data& d, int i,
                                         const Eigen::Ref<const Eigen::VectorXd>& q,
                                         Transform& out) {
  joint_transform(m, i, q[6 + i], d.sin_q[i - 1], d.cos_q[i - 1], out);
}

FMPC_SPATIAL_INLINE void base_transform(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        Transform& out) {
  Eigen::Quaterniond quat(q[3], q[4], q[5], q[6]);
  quat.normalize();
  out.R = quat.toRotationMatrix();
  out.p = q.head<3>();
}

// Motion (0, axis * s) crossed from the left by v: v x S s.
FMPC_SPATIAL_INLINE Vector6 cross_axis(const Vector6& v, const Vector3& axis_rate) {
  Vector6 out;
  out.head<3>() = v.head<3>().cross(axis_rate);
  out.tail<3>() = v.tail<3>().cross(axis_rate);
  return out;
}

// Shift a world momentum (about the world origin) to be about the point c.
inline Vector6 shift_force_to(const Vector6& f, const Vector3& c) {
  Vector6 out = f;
  out.tail<3>() -= c.cross(f.head<3>());
  return out;
}

// ------------------------------------------------------------------------------------- RNEA
//
// The RNEA kernel works on raw 6-vectors ([linear; angular], spatial.hpp) so that every
// per-body step is inlined into the traversal and its temporaries stay in registers. Joints
// whose axis is a signed coordinate axis e_K and whose zero-angle placement is a pure
// translation p (every joint of the two humanoids) take a specialized path: parentXbody =
// (Rot(e_K, theta), p), so the rotation only mixes the two coordinates K1 = K+1, K2 = K+2 (mod 3)
// with the cosine and sine of the signed angle, and products with the motion subspace S = e_K
// are component picks. Other joints go through the generic (R, p) transforms.

#define FMPC_RNEA_INLINE [[gnu::always_inline]] inline

// y = Rot(e_K)^T x (parent coordinates to body coordinates).
template <int K>
FMPC_RNEA_INLINE void rot_t_k(double c, double s, const double* x, double* y) {
  constexpr int K1 = (K + 1) % 3, K2 = (K + 2) % 3;
  y[K] = x[K];
  y[K1] = c * x[K1] + s * x[K2];
  y[K2] = c * x[K2] - s * x[K1];
}

// y = Rot(e_K) x (body coordinates to parent coordinates).
template <int K>
FMPC_RNEA_INLINE void rot_k(double c, double s, const double* x, double* y) {
  constexpr int K1 = (K + 1) % 3, K2 = (K + 2) % 3;
  y[K] = x[K];
  y[K1] = c * x[K1] - s * x[K2];
  y[K2] = s * x[K1] + c * x[K2];
}

// y = x - p x w (a motion's linear part moved from the parent origin to the joint origin).
FMPC_RNEA_INLINE void shift_linear(const double* x, const double* p, const double* w, double* y) {
  y[0] = x[0] - (p[1] * w[2] - p[2] * w[1]);
  y[1] = x[1] - (p[2] * w[0] - p[0] * w[2]);
  y[2] = x[2] - (p[0] * w[1] - p[1] * w[0]);
}

// f = I a + v x* (I v) with I = {m, h, Ic} (spatial.hpp): I v = (m v_l + w x h, h x v_l + Ic w).
FMPC_RNEA_INLINE void body_force(const Inertia& I, const double* v, const double* a, double* f) {
  const double m = I.mass;
  const double* h = I.h.data();
  const double* J = I.I.data();  // column-major, symmetric
  // Momentum of v.
  const double p0 = m * v[0] + (v[4] * h[2] - v[5] * h[1]);
  const double p1 = m * v[1] + (v[5] * h[0] - v[3] * h[2]);
  const double p2 = m * v[2] + (v[3] * h[1] - v[4] * h[0]);
  const double l0 = (h[1] * v[2] - h[2] * v[1]) + J[0] * v[3] + J[3] * v[4] + J[6] * v[5];
  const double l1 = (h[2] * v[0] - h[0] * v[2]) + J[1] * v[3] + J[4] * v[4] + J[7] * v[5];
  const double l2 = (h[0] * v[1] - h[1] * v[0]) + J[2] * v[3] + J[5] * v[4] + J[8] * v[5];
  // I a.
  const double g0 = m * a[0] + (a[4] * h[2] - a[5] * h[1]);
  const double g1 = m * a[1] + (a[5] * h[0] - a[3] * h[2]);
  const double g2 = m * a[2] + (a[3] * h[1] - a[4] * h[0]);
  const double n0 = (h[1] * a[2] - h[2] * a[1]) + J[0] * a[3] + J[3] * a[4] + J[6] * a[5];
  const double n1 = (h[2] * a[0] - h[0] * a[2]) + J[1] * a[3] + J[4] * a[4] + J[7] * a[5];
  const double n2 = (h[0] * a[1] - h[1] * a[0]) + J[2] * a[3] + J[5] * a[4] + J[8] * a[5];
  // v x* (p, l) = (w x p, w x l + v_l x p).
  f[0] = g0 + (v[4] * p2 - v[5] * p1);
  f[1] = g1 + (v[5] * p0 - v[3] * p2);
  f[2] = g2 + (v[3] * p1 - v[4] * p0);
  f[3] = n0 + (v[4] * l2 - v[5] * l1) + (v[1] * p2 - v[2] * p1);
  f[4] = n1 + (v[5] * l0 - v[3] * l2) + (v[2] * p0 - v[0] * p2);
  f[5] = n2 + (v[3] * l1 - v[4] * l0) + (v[0] * p1 - v[1] * p0);
}

// Forward step of a joint about the signed axis e_K (the sign folded into s, qd and qdd) with a
// pure-translation placement p: the body twist and acceleration from the parent's (table 5.1),
// parentXbody into X.
template <int K>
FMPC_RNEA_INLINE void rnea_forward_aligned(const double* p, double c, double s, double qd,
                                           double qdd, const double* vp, const double* ap,
                                           double* vi, double* ai, Transform& X) {
  constexpr int K1 = (K + 1) % 3, K2 = (K + 2) % 3;
  double t[3];
  shift_linear(vp, p, vp + 3, t);
  rot_t_k<K>(c, s, t, vi);
  rot_t_k<K>(c, s, vp + 3, vi + 3);
  vi[3 + K] += qd;
  shift_linear(ap, p, ap + 3, t);
  rot_t_k<K>(c, s, t, ai);
  rot_t_k<K>(c, s, ap + 3, ai + 3);
  // + v x (S qd): with S qd = qd e_K on the angular part, (x x e_K) = (0 at K, x_K2, -x_K1).
  ai[K1] += vi[K2] * qd;
  ai[K2] -= vi[K1] * qd;
  ai[3 + K1] += vi[3 + K2] * qd;
  ai[3 + K2] -= vi[3 + K1] * qd;
  ai[3 + K] += qdd;
  // parentXbody = (Rot(e_K, theta), p), stored for the backward pass and the caller.
  double* R = X.R.data();  // column-major
  R[3 * K + K] = 1.0;
  R[3 * K + K1] = 0.0;
  R[3 * K + K2] = 0.0;
  R[3 * K1 + K] = 0.0;
  R[3 * K1 + K1] = c;
  R[3 * K1 + K2] = s;
  R[3 * K2 + K] = 0.0;
  R[3 * K2 + K1] = -s;
  R[3 * K2 + K2] = c;
  X.p = Eigen::Map<const Vector3>(p);
}

// Backward step of an aligned joint: f_parent += parentXbody f (force transform, (R, p)).
template <int K>
FMPC_RNEA_INLINE void rnea_backward_aligned(const Transform& X, const double* f, double* fp) {
  constexpr int K1 = (K + 1) % 3, K2 = (K + 2) % 3;
  const double* R = X.R.data();
  const double c = R[3 * K1 + K1], s = R[3 * K1 + K2];
  const double* p = X.p.data();
  double fl[3], fn[3];
  rot_k<K>(c, s, f, fl);
  rot_k<K>(c, s, f + 3, fn);
  fp[0] += fl[0];
  fp[1] += fl[1];
  fp[2] += fl[2];
  fp[3] += fn[0] + (p[1] * fl[2] - p[2] * fl[1]);
  fp[4] += fn[1] + (p[2] * fl[0] - p[0] * fl[2]);
  fp[5] += fn[2] + (p[0] * fl[1] - p[1] * fl[0]);
}

// The inertia in frame a when `in` is expressed in frame b (X = aXb): Inertia::transformed with
// the symmetry of R I R^T and of the parallel-axis terms used (6 unique entries each).
FMPC_RNEA_INLINE void transform_inertia(const Inertia& in, const Transform& X, Inertia& out) {
  const Matrix3& R = X.R;
  const double* p = X.p.data();
  const double m = in.mass;
  const Vector3 hr = R * in.h;
  const Matrix3 A = R * in.I;
  double B[6];  // (0,0) (1,1) (2,2) (0,1) (0,2) (1,2) of A R^T
  B[0] = A(0, 0) * R(0, 0) + A(0, 1) * R(0, 1) + A(0, 2) * R(0, 2);
  B[1] = A(1, 0) * R(1, 0) + A(1, 1) * R(1, 1) + A(1, 2) * R(1, 2);
  B[2] = A(2, 0) * R(2, 0) + A(2, 1) * R(2, 1) + A(2, 2) * R(2, 2);
  B[3] = A(0, 0) * R(1, 0) + A(0, 1) * R(1, 1) + A(0, 2) * R(1, 2);
  B[4] = A(0, 0) * R(2, 0) + A(0, 1) * R(2, 1) + A(0, 2) * R(2, 2);
  B[5] = A(1, 0) * R(2, 0) + A(1, 1) * R(2, 1) + A(1, 2) * R(2, 2);
  // I_a = R I R^T + s 1 - (hr p^T + p hr^T + m p p^T), s = m |p|^2 + 2 p.hr.
  const double mp0 = m * p[0], mp1 = m * p[1], mp2 = m * p[2];
  const double s =
      mp0 * p[0] + mp1 * p[1] + mp2 * p[2] + 2.0 * (p[0] * hr[0] + p[1] * hr[1] + p[2] * hr[2]);
  const double q0 = 2.0 * hr[0] + mp0, q1 = 2.0 * hr[1] + mp1, q2 = 2.0 * hr[2] + mp2;
  out.mass = m;
  out.h = hr + m * X.p;
  Matrix3& I = out.I;
  I(0, 0) = B[0] + s - q0 * p[0];
  I(1, 1) = B[1] + s - q1 * p[1];
  I(2, 2) = B[2] + s - q2 * p[2];
  I(0, 1) = I(1, 0) = B[3] - (hr[0] * p[1] + p[0] * hr[1] + mp0 * p[1]);
  I(0, 2) = I(2, 0) = B[4] - (hr[0] * p[2] + p[0] * hr[2] + mp0 * p[2]);
  I(1, 2) = I(2, 1) = B[5] - (hr[1] * p[2] + p[1] * hr[2] + mp1 * p[2]);
}

// Which forward/backward step a body takes: 0, 1, 2 aligned with x, y, z and a pure-translation
// placement; 3 generic.
FMPC_RNEA_INLINE int rnea_kind(const Model& model, int i) {
  const JointAxis t = model.axis_type[i];
  if (t == JointAxis::general || !model.placement_is_translation[i]) return 3;
  return t == JointAxis::x ? 0 : (t == JointAxis::y ? 1 : 2);
}

// RNEA (table 5.1) in body frames, shared by rnea / nonlinear_effects: accelerations include the
// fictitious acceleration -g of the world (so gravity needs no per-body term), forces are
// f = I a + v x* I v, and the backward pass moves each body's force to its parent.
template <bool kWithAcceleration>
void rnea_passes(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                 const Eigen::Ref<const Eigen::VectorXd>& v, const double* a,
                 Eigen::VectorXd& tau) {
  const int n = model.nbodies;
  const double* vj = v.data() + 5;  // vj[i] = its rate
  const double* aj = kWithAcceleration ? a + 5 : nullptr;
  base_transform(q, data.liMi[0]);
  data.v[0] = v.head<6>();
  Vector6& a0 = data.a[0];
  a0.head<3>() = -(data.liMi[0].R.transpose() * model.gravity);
  a0.tail<3>().setZero();
  if constexpr (kWithAcceleration) {
    for (int k = 0; k < 6; ++k) a0[k] += a[k];
  }
  body_force(model.inertia[0], data.v[0].data(), a0.data(), data.f[0].data());
  joint_sincos_pass(model, data, q);
  for (int i = 1; i < n; ++i) {
    const int p = model.parent[i];
    Transform& X = data.liMi[i];
    double* vi = data.v[i].data();
    double* ai = data.a[i].data();
    const double qdd = kWithAcceleration ? aj[i] : 0.0;
    const int kind = rnea_kind(model, i);
    if (kind < 3) {
      const double s = data.sin_q[i - 1], c = data.cos_q[i - 1];
      const double sg = model.axis_sign[i];
      const double* pp = model.joint_placement[i].p.data();
      const double* vp = data.v[p].data();
      const double* ap = data.a[p].data();
      switch (kind) {
        case 0:
          rnea_forward_aligned<0>(pp, c, sg * s, sg * vj[i], sg * qdd, vp, ap, vi, ai, X);
          break;
        case 1:
          rnea_forward_aligned<1>(pp, c, sg * s, sg * vj[i], sg * qdd, vp, ap, vi, ai, X);
          break;
        default:
          rnea_forward_aligned<2>(pp, c, sg * s, sg * vj[i], sg * qdd, vp, ap, vi, ai, X);
          break;
      }
    } else {
      joint_transform(model, data, i, q, X);
      const Vector3 wq = model.axis[i] * vj[i];
      Vector6& vv = data.v[i];
      Vector6& aa = data.a[i];
      vv = X.act_inv_motion(data.v[p]);
      vv.tail<3>() += wq;
      aa = X.act_inv_motion(data.a[p]) + cross_axis(vv, wq);
      if constexpr (kWithAcceleration) aa.tail<3>() += model.axis[i] * qdd;
    }
    body_force(model.inertia[i], vi, ai, data.f[i].data());
  }
  for (int i = n - 1; i >= 1; --i) {
    const Vector6& fi = data.f[i];
    double* fp = data.f[model.parent[i]].data();
    const Transform& X = data.liMi[i];
    switch (rnea_kind(model, i)) {
      case 0:
        tau[5 + i] = model.axis_sign[i] * fi[3];
        rnea_backward_aligned<0>(X, fi.data(), fp);
        break;
      case 1:
        tau[5 + i] = model.axis_sign[i] * fi[4];
        rnea_backward_aligned<1>(X, fi.data(), fp);
        break;
      case 2:
        tau[5 + i] = model.axis_sign[i] * fi[5];
        rnea_backward_aligned<2>(X, fi.data(), fp);
        break;
      default:
        tau[5 + i] = model.axis[i].dot(fi.tail<3>());
        Eigen::Map<Vector6>(fp) += X.act_force(fi);
        break;
    }
  }
  tau.head<6>() = data.f[0];
}

void check_qv(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
              const Eigen::Ref<const Eigen::VectorXd>& v) {
  check_size("q", q.size(), model.nq);
  check_size("v", v.size(), model.nv);
}

}  // namespace

const char* to_string(ReferenceFrame r) {
  switch (r) {
    case ReferenceFrame::local:
      return "local";
    case ReferenceFrame::world:
      return "world";
    case ReferenceFrame::local_world_aligned:
      return "local_world_aligned";
  }
  return "unknown";
}

double Model::total_mass() const {
  double m = 0.0;
  for (const Inertia& I : inertia) m += I.mass;
  return m;
}

bool Model::has_frame(std::string_view n) const {
  for (const Frame& f : frames)
    if (f.name == n) return true;
  return false;
}

int Model::frame_id(std::string_view n) const {
  for (std::size_t k = 0; k < frames.size(); ++k)
    if (frames[k].name == n) return static_cast<int>(k);
  throw std::invalid_argument("frame: expected a frame of model '" + name + "', got '" +
                              std::string(n) + "'");
}

int Model::body_id(std::string_view n) const {
  for (std::size_t k = 0; k < body_names.size(); ++k)
    if (body_names[k] == n) return static_cast<int>(k);
  throw std::invalid_argument("body: expected a body of model '" + name + "', got '" +
                              std::string(n) + "'");
}

int Model::joint_index(std::string_view n) const {
  for (std::size_t k = 1; k < joint_names.size(); ++k)
    if (joint_names[k] == n) return static_cast<int>(k) - 1;
  throw std::invalid_argument("joint: expected an actuated joint of model '" + name + "', got '" +
                              std::string(n) + "'");
}

Eigen::VectorXd Model::neutral() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
  q[3] = 1.0;
  return q;
}

Data::Data(const Model& model)
    : liMi(model.nbodies),
      oMi(model.nbodies),
      v(model.nbodies, Vector6::Zero()),
      a(model.nbodies, Vector6::Zero()),
      f(model.nbodies, Vector6::Zero()),
      ov(model.nbodies, Vector6::Zero()),
      oa(model.nbodies, Vector6::Zero()),
      oMf(model.frames.size()),
      tau(Eigen::VectorXd::Zero(model.nv)),
      nle(Eigen::VectorXd::Zero(model.nv)),
      M(Eigen::MatrixXd::Zero(model.nv, model.nv)),
      ddq(Eigen::VectorXd::Zero(model.nv)),
      Jcom(Eigen::MatrixXd::Zero(3, model.nv)),
      Ag(Eigen::MatrixXd::Zero(6, model.nv)),
      Ycrb(model.nbodies),
      S_world(model.nbodies, Vector6::Zero()),
      IA(model.nbodies, Matrix6::Zero()),
      pA(model.nbodies, Vector6::Zero()),
      U(model.nbodies, Vector6::Zero()),
      c(model.nbodies, Vector6::Zero()),
      D(model.nbodies, 0.0),
      u(model.nbodies, 0.0),
      sin_q(static_cast<std::size_t>(model.njoints()), 0.0),
      cos_q(static_cast<std::size_t>(model.njoints()), 0.0),
      J6(Eigen::MatrixXd::Zero(6, model.nv)) {}

// ------------------------------------------------------------------------------ configuration

void integrate(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
               const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
               Eigen::Ref<Eigen::VectorXd> q_out) {
  check_qv(model, q, v);
  check_size("q_out", q_out.size(), model.nq);
  Eigen::Quaterniond quat(q[3], q[4], q[5], q[6]);
  quat.normalize();
  const Vector3 dp = quat.toRotationMatrix() * v.head<3>() * dt;
  const Vector3 w = v.segment<3>(3) * dt;
  const double angle = w.norm();
  Eigen::Quaterniond dq = Eigen::Quaterniond::Identity();
  if (angle > 0.0) dq = Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle));
  const Eigen::Quaterniond qn = (quat * dq).normalized();
  q_out.head<3>() = q.head<3>() + dp;
  q_out[3] = qn.w();
  q_out[4] = qn.x();
  q_out[5] = qn.y();
  q_out[6] = qn.z();
  q_out.tail(model.nq - 7) = q.tail(model.nq - 7) + dt * v.tail(model.nv - 6);
}

void normalize(const Model& model, Eigen::Ref<Eigen::VectorXd> q) {
  check_size("q", q.size(), model.nq);
  q.segment<4>(3).normalize();
}

// ------------------------------------------------------------------------------- kinematics

void forward_kinematics(const Model& model, Data& data,
                        const Eigen::Ref<const Eigen::VectorXd>& q) {
  check_size("q", q.size(), model.nq);
  joint_sincos_pass(model, data, q);
  base_transform(q, data.liMi[0]);
  data.oMi[0] = data.liMi[0];
  for (int i = 1; i < model.nbodies; ++i) {
    joint_transform(model, data, i, q, data.liMi[i]);
    data.oMi[i] = data.oMi[model.parent[i]] * data.liMi[i];
  }
}

void forward_kinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& v) {
  check_qv(model, q, v);
  joint_sincos_pass(model, data, q);
  base_transform(q, data.liMi[0]);
  data.oMi[0] = data.liMi[0];
  data.v[0] = v.head<6>();
  data.a[0].setZero();
  for (int i = 1; i < model.nbodies; ++i) {
    const int p = model.parent[i];
    joint_transform(model, data, i, q, data.liMi[i]);
    data.oMi[i] = data.oMi[p] * data.liMi[i];
    const Vector3 wq = model.axis[i] * v[5 + i];
    data.v[i] = data.liMi[i].act_inv_motion(data.v[p]);
    data.v[i].tail<3>() += wq;
    data.a[i] = data.liMi[i].act_inv_motion(data.a[p]) + cross_axis(data.v[i], wq);
  }
}

void forward_kinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& v,
                        const Eigen::Ref<const Eigen::VectorXd>& a) {
  check_qv(model, q, v);
  check_size("a", a.size(), model.nv);
  joint_sincos_pass(model, data, q);
  base_transform(q, data.liMi[0]);
  data.oMi[0] = data.liMi[0];
  data.v[0] = v.head<6>();
  data.a[0] = a.head<6>();
  for (int i = 1; i < model.nbodies; ++i) {
    const int p = model.parent[i];
    joint_transform(model, data, i, q, data.liMi[i]);
    data.oMi[i] = data.oMi[p] * data.liMi[i];
    const Vector3 wq = model.axis[i] * v[5 + i];
    data.v[i] = data.liMi[i].act_inv_motion(data.v[p]);
    data.v[i].tail<3>() += wq;
    data.a[i] = data.liMi[i].act_inv_motion(data.a[p]) + cross_axis(data.v[i], wq);
    data.a[i].tail<3>() += model.axis[i] * a[5 + i];
  }
}

void update_frame_placements(const Model& model, Data& data) {
  for (std::size_t k = 0; k < model.frames.size(); ++k) {
    const Frame& fr = model.frames[k];
    data.oMf[k] = data.oMi[fr.body] * fr.placement;
  }
}

Transform frame_placement(const Model& model, const Data& data, int frame) {
  const Frame& fr = model.frames.at(static_cast<std::size_t>(frame));
  return data.oMi[fr.body] * fr.placement;
}

namespace {

// A body-frame motion (twist or acceleration) re-expressed for a frame.
Vector6 motion_for_frame(const Model& model, const Data& data, int frame, ReferenceFrame ref,
                         const Vector6& body_motion) {
  const Frame& fr = model.frames.at(static_cast<std::size_t>(frame));
  const Transform& oMb = data.oMi[fr.body];
  switch (ref) {
    case ReferenceFrame::local:
      return fr.placement.act_inv_motion(body_motion);
    case ReferenceFrame::world:
      return oMb.act_motion(body_motion);
    case ReferenceFrame::local_world_aligned: {
      const Vector6 local = fr.placement.act_inv_motion(body_motion);
      const Matrix3 R = oMb.R * fr.placement.R;
      Vector6 out;
      out.head<3>() = R * local.head<3>();
      out.tail<3>() = R * local.tail<3>();
      return out;
    }
  }
  return Vector6::Zero();
}

}  // namespace

Vector6 frame_velocity(const Model& model, const Data& data, int frame, ReferenceFrame ref) {
  const Frame& fr = model.frames.at(static_cast<std::size_t>(frame));
  return motion_for_frame(model, data, frame, ref, data.v[fr.body]);
}

Vector6 frame_acceleration(const Model& model, const Data& data, int frame, ReferenceFrame ref) {
  const Frame& fr = model.frames.at(static_cast<std::size_t>(frame));
  return motion_for_frame(model, data, frame, ref, data.a[fr.body]);
}

Vector6 frame_classical_acceleration(const Model& model, const Data& data, int frame,
                                     ReferenceFrame ref) {
  if (ref == ReferenceFrame::world)
    throw std::invalid_argument(
        "ref: expected local or local_world_aligned for a classical acceleration, got world");
  const Frame& fr = model.frames.at(static_cast<std::size_t>(frame));
  const Vector6 vf = fr.placement.act_inv_motion(data.v[fr.body]);
  Vector6 af = fr.placement.act_inv_motion(data.a[fr.body]);
  af.head<3>() += vf.tail<3>().cross(vf.head<3>());
  if (ref == ReferenceFrame::local) return af;
  const Matrix3 R = data.oMi[fr.body].R * fr.placement.R;
  Vector6 out;
  out.head<3>() = R * af.head<3>();
  out.tail<3>() = R * af.tail<3>();
  return out;
}

void frame_jacobian(const Model& model, Data& data, int frame, ReferenceFrame ref,
                    Eigen::Ref<Eigen::MatrixXd> J) {
  check_size("J.rows", J.rows(), 6);
  check_size("J.cols", J.cols(), model.nv);
  const Frame& fr = model.frames.at(static_cast<std::size_t>(frame));
  const Transform oMf = data.oMi[fr.body] * fr.placement;
  J.setZero();
  // Columns in the world frame (about the world origin): the base's unit twists, then the
  // joint axes of the support.
  J.leftCols<6>() = data.oMi[0].motion_matrix();
  for (int j = fr.body; j > 0; j = model.parent[j]) {
    const Transform& oMj = data.oMi[j];
    const Vector3 w = oMj.R * model.axis[j];
    J.col(5 + j).head<3>() = oMj.p.cross(w);
    J.col(5 + j).tail<3>() = w;
  }
  switch (ref) {
    case ReferenceFrame::world:
      return;
    case ReferenceFrame::local_world_aligned:
      for (Eigen::Index k = 0; k < J.cols(); ++k) {
        const Vector3 w = J.col(k).tail<3>();
        J.col(k).head<3>() -= oMf.p.cross(w);
      }
      return;
    case ReferenceFrame::local:
      for (Eigen::Index k = 0; k < J.cols(); ++k) {
        const Vector6 col = J.col(k);
        J.col(k) = oMf.act_inv_motion(col);
      }
      return;
  }
}

Vector6 frame_jdot_v(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& v, int frame, ReferenceFrame ref) {
  forward_kinematics(model, data, q, v);
  return frame_classical_acceleration(model, data, frame, ref);
}

// --------------------------------------------------------------------------------- dynamics

const Eigen::VectorXd& rnea(const Model& model, Data& data,
                            const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& v,
                            const Eigen::Ref<const Eigen::VectorXd>& a) {
  check_qv(model, q, v);
  check_size("a", a.size(), model.nv);
  rnea_passes<true>(model, data, q, v, a.data(), data.tau);
  return data.tau;
}

const Eigen::VectorXd& nonlinear_effects(const Model& model, Data& data,
                                         const Eigen::Ref<const Eigen::VectorXd>& q,
                                         const Eigen::Ref<const Eigen::VectorXd>& v) {
  check_qv(model, q, v);
  rnea_passes<false>(model, data, q, v, nullptr, data.nle);
  return data.nle;
}

const Eigen::MatrixXd& crba(const Model& model, Data& data,
                            const Eigen::Ref<const Eigen::VectorXd>& q) {
  forward_kinematics(model, data, q);
  const int n = model.nbodies;
  // Composite inertias in the world frame: Ycrb_parent += Ycrb_child needs no transform.
  for (int i = 0; i < n; ++i) transform_inertia(model.inertia[i], data.oMi[i], data.Ycrb[i]);
  for (int i = n - 1; i >= 1; --i) data.Ycrb[model.parent[i]] += data.Ycrb[i];
  return crba_from_composites(model, data);
}

const Eigen::MatrixXd& crba_from_composites(const Model& model, Data& data) {
  const int n = model.nbodies;
  Eigen::MatrixXd& M = data.M;
  const Transform& oM0 = data.oMi[0];
  for (int i = 1; i < n; ++i) {
    const Transform& oMi = data.oMi[i];
    Vector6& S = data.S_world[i];
    S.tail<3>() = oMi.R * model.axis[i];
    S.head<3>() = oMi.p.cross(S.tail<3>());
  }
  for (int i = n - 1; i >= 1; --i) {
    const Vector6& S = data.S_world[i];
    // F = Ycrb_i S_i is the momentum the subtree gets from a unit rate of joint i; projecting it
    // on each supporting axis gives column i of M (Featherstone table 6.2).
    const Vector6 F = data.Ycrb[i] * S;
    const int ci = 5 + i;
    for (int j = i; j > 0; j = model.parent[j]) {
      const double mji = data.S_world[j].dot(F);
      M(5 + j, ci) = mji;
      M(ci, 5 + j) = mji;
    }
    const Vector6 Fb = oM0.act_inv_force(F);
    M.block<6, 1>(0, ci) = Fb;
    M.block<1, 6>(ci, 0) = Fb.transpose();
  }
  M.topLeftCorner<6, 6>() = data.Ycrb[0].transformed(oM0.inverse()).matrix();
  // Entries of bodies not on a common branch stay zero from construction.
  return M;
}

const Eigen::VectorXd& aba(const Model& model, Data& data,
                           const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& v,
                           const Eigen::Ref<const Eigen::VectorXd>& tau) {
  return aba(model, data, q, v, tau, std::span<const Vector6>());
}

const Eigen::VectorXd& aba(const Model& model, Data& data,
                           const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& v,
                           const Eigen::Ref<const Eigen::VectorXd>& tau,
                           std::span<const Vector6> f_ext) {
  check_qv(model, q, v);
  check_size("tau", tau.size(), model.nv);
  if (!f_ext.empty()) check_size("f_ext", static_cast<Eigen::Index>(f_ext.size()), model.nbodies);
  const int n = model.nbodies;
  // Featherstone's ABA (table 7.1) with every quantity in the world frame about the world
  // origin: motion subspaces and inertias are transformed once per body, and articulated
  // inertias then add to their parent's without a 6x6 congruence transform. Gravity is handled
  // at the end: uniform gravity moves the whole tree like a free-falling frame, so it only adds
  // (g, 0) to the base's spatial acceleration.
  joint_sincos_pass(model, data, q);
  base_transform(q, data.liMi[0]);
  data.oMi[0] = data.liMi[0];
  data.ov[0] = data.oMi[0].act_motion(v.head<6>());
  {
    Inertia Y;
    transform_inertia(model.inertia[0], data.oMi[0], Y);
    data.IA[0] = Y.matrix();
    data.pA[0] = cross_force(data.ov[0], Y * data.ov[0]) - data.oMi[0].act_force(tau.head<6>());
    if (!f_ext.empty()) data.pA[0] -= data.oMi[0].act_force(f_ext[0]);
  }
  // Pass 1: placements, world motion axes, twists, velocity-product accelerations, bias forces.
  for (int i = 1; i < n; ++i) {
    const int p = model.parent[i];
    joint_transform(model, data, i, q, data.liMi[i]);
    const Transform& oMi = (data.oMi[i] = data.oMi[p] * data.liMi[i]);
    Vector6& S = data.S_world[i];
    S.tail<3>() = oMi.R * model.axis[i];
    S.head<3>() = oMi.p.cross(S.tail<3>());
    const double qd = v[5 + i];
    Vector6& ov = data.ov[i];
    ov = data.ov[p] + S * qd;
    data.c[i] = cross_motion(ov, S * qd);
    Inertia Y;
    transform_inertia(model.inertia[i], oMi, Y);
    data.IA[i] = Y.matrix();
    data.pA[i] = cross_force(ov, Y * ov);
    if (!f_ext.empty()) data.pA[i] -= oMi.act_force(f_ext[i]);
  }
  // Pass 2: articulated inertias and bias forces, leaves to root.
  for (int i = n - 1; i >= 1; --i) {
    const Vector6& S = data.S_world[i];
    Matrix6& IA = data.IA[i];
    Vector6& U = data.U[i];
    U.noalias() = IA * S;
    const double D = S.dot(U);
    const double u = tau[5 + i] - S.dot(data.pA[i]);
    data.D[i] = D;
    data.u[i] = u;
    const double Dinv = 1.0 / D;
    IA.noalias() -= (Dinv * U) * U.transpose();
    const int p = model.parent[i];
    data.pA[p] += data.pA[i] + IA * data.c[i] + (u * Dinv) * U;
    data.IA[p] += IA;
  }
  // Pass 3: accelerations, root to leaves.
  data.oa[0] = -(data.IA[0].llt().solve(data.pA[0]));
  for (int i = 1; i < n; ++i) {
    Vector6& oa = data.oa[i];
    oa = data.oa[model.parent[i]] + data.c[i];
    const double qdd = (data.u[i] - data.U[i].dot(oa)) / data.D[i];
    oa += data.S_world[i] * qdd;
    data.ddq[5 + i] = qdd;
  }
  Vector6 a0 = data.oa[0];
  a0.head<3>() += model.gravity;
  data.ddq.head<6>() = data.oMi[0].act_inv_motion(a0);
  return data.ddq;
}

Vector6 body_wrench_from_world_point(const Data& data, int body, const Vector3& point_world,
                                     const Vector3& force_world) {
  Vector6 w;
  w.head<3>() = force_world;
  w.tail<3>() = point_world.cross(force_world);
  return data.oMi[static_cast<std::size_t>(body)].act_inv_force(w);
}

// ------------------------------------------------------------------------- CoM and momentum

const Vector3& center_of_mass(const Model& model, Data& data) {
  Vector3 h = Vector3::Zero();
  double m = 0.0;
  for (int i = 0; i < model.nbodies; ++i) {
    const Inertia& I = model.inertia[i];
    h += data.oMi[i].R * I.h + I.mass * data.oMi[i].p;
    m += I.mass;
  }
  data.com = h / m;
  return data.com;
}

const Eigen::MatrixXd& centroidal_map(const Model& model, Data& data,
                                      const Eigen::Ref<const Eigen::VectorXd>& q) {
  forward_kinematics(model, data, q);
  const int n = model.nbodies;
  for (int i = 0; i < n; ++i) transform_inertia(model.inertia[i], data.oMi[i], data.Ycrb[i]);
  for (int i = n - 1; i >= 1; --i) data.Ycrb[model.parent[i]] += data.Ycrb[i];
  const Inertia& Y = data.Ycrb[0];
  data.com = Y.h / Y.mass;
  const Vector3& c = data.com;
  // Momentum about the world origin of the subtree of joint i per unit rate: Ycrb_i S_i; then the
  // angular rows are moved to the CoM.
  Eigen::MatrixXd& Ag = data.Ag;
  const Matrix6 X0 = data.oMi[0].motion_matrix();
  for (int k = 0; k < 6; ++k) {
    const Vector6 col = X0.col(k);
    Ag.col(k) = shift_force_to(Y * col, c);
  }
  for (int i = 1; i < n; ++i) {
    const Transform& oMi = data.oMi[i];
    Vector6 S;
    S.tail<3>() = oMi.R * model.axis[i];
    S.head<3>() = oMi.p.cross(S.tail<3>());
    Ag.col(5 + i) = shift_force_to(data.Ycrb[i] * S, c);
  }
  data.Jcom = Ag.topRows<3>() / Y.mass;
  return Ag;
}

const Vector6& centroidal_momentum(const Model& model, Data& data,
                                   const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& v) {
  forward_kinematics(model, data, q, v);
  // Sum of body momenta, accumulated toward the base like RNEA's backward pass.
  for (int i = 0; i < model.nbodies; ++i) data.f[i] = model.inertia[i] * data.v[i];
  for (int i = model.nbodies - 1; i >= 1; --i)
    data.f[model.parent[i]] += data.liMi[i].act_force(data.f[i]);
  center_of_mass(model, data);
  data.hg = shift_force_to(data.oMi[0].act_force(data.f[0]), data.com);
  data.vcom = data.hg.head<3>() / model.total_mass();
  return data.hg;
}

void centroidal(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& v) {
  check_qv(model, q, v);
  centroidal_map(model, data, q);
  const double mass = data.Ycrb[0].mass;
  data.hg.noalias() = data.Ag * v;  // noalias: no heap temporary per call
  data.vcom = data.hg.head<3>() / mass;
  // Bias: ḣ_G at v̇ = 0 (no gravity), the sum of the body momentum rates I a + v x* I v with
  // the velocity-product accelerations. Moving the reference point along the CoM adds nothing
  // because ċ is parallel to the linear momentum.
  const int n = model.nbodies;
  data.v[0] = v.head<6>();
  data.a[0].setZero();
  data.f[0] = cross_force(data.v[0], model.inertia[0] * data.v[0]);
  for (int i = 1; i < n; ++i) {
    const int p = model.parent[i];
    const Vector3 wq = model.axis[i] * v[5 + i];
    data.v[i] = data.liMi[i].act_inv_motion(data.v[p]);
    data.v[i].tail<3>() += wq;
    data.a[i] = data.liMi[i].act_inv_motion(data.a[p]) + cross_axis(data.v[i], wq);
    const Inertia& I = model.inertia[i];
    data.f[i] = I * data.a[i] + cross_force(data.v[i], I * data.v[i]);
  }
  for (int i = n - 1; i >= 1; --i) data.f[model.parent[i]] += data.liMi[i].act_force(data.f[i]);
  data.dAg_v = shift_force_to(data.oMi[0].act_force(data.f[0]), data.com);
}

const Eigen::MatrixXd& com_jacobian(const Model& model, Data& data,
                                    const Eigen::Ref<const Eigen::VectorXd>& q) {
  centroidal_map(model, data, q);
  return data.Jcom;
}

double kinetic_energy(const Model& model, const Data& data) {
  double e = 0.0;
  for (int i = 0; i < model.nbodies; ++i) e += data.v[i].dot(model.inertia[i] * data.v[i]);
  return 0.5 * e;
}

double potential_energy(const Model& model, const Data& data) {
  double e = 0.0;
  for (int i = 0; i < model.nbodies; ++i) {
    const Inertia& I = model.inertia[i];
    e -= model.gravity.dot(data.oMi[i].R * I.h + I.mass * data.oMi[i].p);
  }
  return e;
}

}  // namespace fmpc::dynamics
