#pragma once
// Floating-base rigid-body tree (a humanoid loaded from URDF) and its algorithms: forward
// kinematics, frame placements, Jacobians and J̇v, RNEA, CRBA, ABA, nonlinear effects, CoM and
// its Jacobian, the centroidal momentum matrix and its bias. Featherstone, "Rigid Body Dynamics
// Algorithms" (2008), is the reference; see docs/rigid_body.md.
//
// Conventions (every algorithm):
//  - nq = 7 + nj, nv = 6 + nj (nj actuated revolute joints).
//  - q = [base position in the world (3), base orientation as a unit quaternion (w, x, y, z) (4),
//        joint angles (nj)].
//  - v = [base linear velocity (3), base angular velocity (3), joint rates (nj)], the base twist
//        expressed in the BASE frame (linear = velocity of the base origin in base coordinates,
//        R^T ṗ; angular = body angular velocity). v̇ is its time derivative (the base's spatial
//        acceleration in its own frame), so ṗ = R v[0:3] and Ṙ = R [v[3:6]]x.
//  - tau = [base wrench (force, moment) in the base frame (6), joint torques (nj)]: the generalized
//        forces dual to v. For a floating robot tau[0:6] must be zero unless an external agent
//        pushes on the base.
//  - Spatial 6-vectors are [linear; angular] (spatial.hpp). Body 0 is the floating base; body i
//    >= 1 is moved by joint i - 1, whose angle is q[7 + i - 1] and rate v[6 + i - 1]. Bodies are
//    ordered so that parent[i] < i and the subtree of i is the contiguous range [i,
//    subtree_end[i]).
//  - Gravity is Model::gravity (world frame, default (0, 0, -9.81)).
//
// Algorithms are free functions over a const Model and a mutable Data (Data(model) allocates
// once; no algorithm allocates). Sizes of q, v, a, tau are checked (std::invalid_argument,
// "q: expected size N, got M").

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "fmpc/dynamics/spatial.hpp"

namespace fmpc::dynamics {

/// A named point/frame rigidly attached to a body (URDF links joined by fixed joints, e.g.
/// "l_sole", "l_toe", "l_sole_fl", "pelvis", "torso").
struct Frame {
  std::string name;
  int body = 0;         ///< body the frame is attached to
  Transform placement;  ///< bodyXframe
};

/// Which frame a frame Jacobian, velocity or acceleration is expressed in.
enum class ReferenceFrame {
  local,                ///< the frame's own axes, about its origin
  world,                ///< world axes, about the world origin (spatial, Featherstone)
  local_world_aligned,  ///< world axes, about the frame's origin (linear part = point velocity)
};
const char* to_string(ReferenceFrame r);

/// Joint axis type, found at load time so the traversals avoid a general Rodrigues rotation.
enum class JointAxis { x, y, z, general };

/// The tree. Built by load_urdf / load_urdf_string; constant afterwards.
struct Model {
  std::string name;
  int nq = 7;
  int nv = 6;
  int nbodies = 1;  ///< floating base + one body per actuated joint
  Vector3 gravity{0.0, 0.0, -9.81};

  // Per body (index 0 = floating base; entries 0 of joint-only arrays are unused).
  std::vector<int> parent;                 ///< parent body (-1 for the base)
  std::vector<int> subtree_end;            ///< one past the last body of the subtree
  std::vector<Transform> joint_placement;  ///< parentXjoint at zero angle
  std::vector<Vector3> axis;               ///< unit joint axis in the body (= joint) frame
  std::vector<JointAxis> axis_type;  ///< axis aligned with x, y, z (any sign folded in) or not
  std::vector<double> axis_sign;     ///< +1 or -1 for aligned axes
  std::vector<char> placement_is_translation;  ///< joint_placement has no rotation (fast path)
  std::vector<Inertia> inertia;          ///< body inertia in the body frame (fixed children merged)
  std::vector<std::string> body_names;   ///< URDF link names
  std::vector<std::string> joint_names;  ///< [0] = "root", then the URDF joint names

  // Per actuated joint (size nj, index j = body - 1).
  Eigen::VectorXd lower_limit, upper_limit, velocity_limit, effort_limit;

  std::vector<Frame> frames;  ///< every URDF link (bodies and fixed children) as a frame

  int njoints() const { return nbodies - 1; }
  double total_mass() const;
  /// Index of a frame by name; throws std::invalid_argument if absent.
  int frame_id(std::string_view name) const;
  bool has_frame(std::string_view name) const;
  /// Index of a body by URDF link name; throws std::invalid_argument if absent.
  int body_id(std::string_view name) const;
  /// Index j (0-based, q[7 + j], v[6 + j]) of an actuated joint by URDF name; throws if absent.
  int joint_index(std::string_view name) const;
  /// q with the base at the origin, identity orientation, all joint angles zero.
  Eigen::VectorXd neutral() const;
};

/// Workspace and results. Fields are valid after the algorithm that fills them.
struct Data {
  explicit Data(const Model& model);

  // Per body.
  std::vector<Transform> liMi;  ///< parentXbody (base: worldXbase)
  std::vector<Transform> oMi;   ///< worldXbody
  std::vector<Vector6> v;       ///< body twist in the body frame
  std::vector<Vector6> a;       ///< body spatial acceleration in the body frame (no gravity)
  std::vector<Vector6> f;       ///< RNEA: body wrench transmitted by the body's joint (body frame)
  std::vector<Vector6> ov;      ///< ABA: body twist in the world frame (about the world origin)
  std::vector<Vector6> oa;      ///< ABA: spatial acceleration in the world frame, free-fall frame
  std::vector<Transform> oMf;   ///< per frame: worldXframe (update_frame_placements)

  Eigen::VectorXd tau;              ///< rnea, nonlinear_effects (nle copies it)
  Eigen::VectorXd nle;              ///< nonlinear_effects: C(q, v) v + g(q)
  Eigen::MatrixXd M;                ///< crba: joint-space inertia, both triangles
  Eigen::VectorXd ddq;              ///< aba: v̇
  Vector3 com = Vector3::Zero();    ///< center_of_mass
  Eigen::MatrixXd Jcom;             ///< com_jacobian (3 x nv), world frame
  Eigen::MatrixXd Ag;               ///< centroidal_map: 6 x nv, h_G = Ag v
  Vector6 hg = Vector6::Zero();     ///< centroidal momentum [linear; angular about the CoM]
  Vector6 dAg_v = Vector6::Zero();  ///< centroidal bias Ȧg v (ḣ_G = Ag v̇ + dAg_v)
  Vector3 vcom = Vector3::Zero();   ///< CoM velocity (centroidal_momentum, centroidal)

  // Workspaces (internal to the algorithms).
  std::vector<Inertia> Ycrb;         ///< composite inertias (CRBA: world frame)
  std::vector<Vector6> S_world;      ///< joint motion axes in the world frame
  std::vector<Matrix6> IA;           ///< ABA articulated inertias
  std::vector<Vector6> pA;           ///< ABA bias forces
  std::vector<Vector6> U;            ///< ABA IA S
  std::vector<Vector6> c;            ///< ABA velocity-product accelerations
  std::vector<double> D, u;          ///< ABA
  std::vector<double> sin_q, cos_q;  ///< per joint: sine and cosine of its angle (RNEA)
  Eigen::MatrixXd J6;                ///< 6 x nv scratch for frame Jacobians
};

// ---------------------------------------------------------------------------------- loading

/// Loads a URDF file: the root link is the floating base; revolute (and continuous) joints are
/// actuated bodies; fixed joints merge their child's inertia into the parent and become frames.
/// Throws std::invalid_argument naming the file for unreadable files, other joint types, bad
/// inertias or missing limits.
Model load_urdf(const std::string& path);
/// Same, from URDF XML text (`source` names it in error messages).
Model load_urdf_string(const std::string& xml, const std::string& source = "<string>");

// ------------------------------------------------------------------------------ configuration

/// q ⊕ v dt: p += R v_lin dt, R <- R exp([w dt]x), joints += v dt. q_out may alias q.
void integrate(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
               const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
               Eigen::Ref<Eigen::VectorXd> q_out);
/// Normalizes the base quaternion in place.
void normalize(const Model& model, Eigen::Ref<Eigen::VectorXd> q);

// ------------------------------------------------------------------------------- kinematics

/// Placements liMi, oMi.
void forward_kinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q);
/// Placements and body twists data.v; data.a is set to the accelerations for v̇ = 0 (the
/// velocity-product terms), so frame_classical_acceleration then gives J̇v.
void forward_kinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& v);
/// Placements, twists and accelerations for v̇ = a (no gravity in data.a).
void forward_kinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& v,
                        const Eigen::Ref<const Eigen::VectorXd>& a);

/// data.oMf for every frame (after forward_kinematics).
void update_frame_placements(const Model& model, Data& data);
/// worldXframe of one frame (after forward_kinematics).
Transform frame_placement(const Model& model, const Data& data, int frame);
/// Twist of a frame (after forward_kinematics with v).
Vector6 frame_velocity(const Model& model, const Data& data, int frame, ReferenceFrame ref);
/// Spatial acceleration of a frame (after forward_kinematics with v [and a]).
Vector6 frame_acceleration(const Model& model, const Data& data, int frame, ReferenceFrame ref);
/// Classical acceleration: linear part = acceleration of the frame origin point (w x v added);
/// after forward_kinematics(q, v) this is J̇v.
Vector6 frame_classical_acceleration(const Model& model, const Data& data, int frame,
                                     ReferenceFrame ref);
/// 6 x nv frame Jacobian (frame twist = J v) after forward_kinematics(q). J is overwritten
/// (columns of bodies not supporting the frame are zero).
void frame_jacobian(const Model& model, Data& data, int frame, ReferenceFrame ref,
                    Eigen::Ref<Eigen::MatrixXd> J);
/// J̇v of a frame: forward_kinematics(q, v) then frame_classical_acceleration. Convenience.
Vector6 frame_jdot_v(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& v, int frame, ReferenceFrame ref);

// --------------------------------------------------------------------------------- dynamics

/// Inverse dynamics (RNEA, Featherstone table 5.1): tau = M(q) a + C(q, v) v + g(q), including
/// forward kinematics. Returns data.tau.
const Eigen::VectorXd& rnea(const Model& model, Data& data,
                            const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& v,
                            const Eigen::Ref<const Eigen::VectorXd>& a);
/// C(q, v) v + g(q) (RNEA with a = 0). Returns data.nle.
const Eigen::VectorXd& nonlinear_effects(const Model& model, Data& data,
                                         const Eigen::Ref<const Eigen::VectorXd>& q,
                                         const Eigen::Ref<const Eigen::VectorXd>& v);
/// Joint-space inertia M(q) (CRBA, composite inertias in the world frame), both triangles,
/// including forward kinematics. Returns data.M.
const Eigen::MatrixXd& crba(const Model& model, Data& data,
                            const Eigen::Ref<const Eigen::VectorXd>& q);
/// M from what crba, centroidal_map and centroidal leave in data at the same q: the placements
/// data.oMi and the world-frame composite inertias data.Ycrb. The same numbers as crba(q) after
/// one of those, without a second kinematics and composite-inertia pass. Returns data.M.
const Eigen::MatrixXd& crba_from_composites(const Model& model, Data& data);
/// Forward dynamics (ABA, Featherstone table 7.1, floating base, in the world frame): v̇ from
/// (q, v, tau), including forward kinematics (fills liMi, oMi, ov, oa; data.v is left as is).
/// Returns data.ddq.
const Eigen::VectorXd& aba(const Model& model, Data& data,
                           const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& v,
                           const Eigen::Ref<const Eigen::VectorXd>& tau);
/// ABA with external wrenches f_ext[i] on body i (nbodies entries; force and moment about the
/// body origin, in the BODY frame). See body_wrench_from_world_point to build them.
const Eigen::VectorXd& aba(const Model& model, Data& data,
                           const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& v,
                           const Eigen::Ref<const Eigen::VectorXd>& tau,
                           std::span<const Vector6> f_ext);
/// Body-frame wrench (about the body origin) of a world force applied at a world point, using
/// data.oMi (after forward_kinematics).
Vector6 body_wrench_from_world_point(const Data& data, int body, const Vector3& point_world,
                                     const Vector3& force_world);

// ------------------------------------------------------------------------- CoM and momentum

/// Whole-body CoM in the world (after forward_kinematics(q)); returns data.com.
const Vector3& center_of_mass(const Model& model, Data& data);
/// 3 x nv CoM Jacobian in the world frame (ċ = Jcom v), including forward kinematics.
const Eigen::MatrixXd& com_jacobian(const Model& model, Data& data,
                                    const Eigen::Ref<const Eigen::VectorXd>& q);
/// Centroidal momentum matrix Ag (6 x nv; h_G = [p; k_G] = Ag v, world axes, angular momentum
/// about the CoM), including forward kinematics; also sets data.com and data.Jcom. Returns Ag.
const Eigen::MatrixXd& centroidal_map(const Model& model, Data& data,
                                      const Eigen::Ref<const Eigen::VectorXd>& q);
/// Centroidal momentum h_G (data.hg) and CoM velocity, including forward kinematics.
const Vector6& centroidal_momentum(const Model& model, Data& data,
                                   const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& v);
/// Everything centroidal: Ag, hg, dAg_v (ḣ_G = Ag v̇ + dAg_v), com, Jcom.
void centroidal(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& v);

/// Kinetic energy ½ vᵀ M v from data.v (after forward_kinematics with v).
double kinetic_energy(const Model& model, const Data& data);
/// Gravitational potential energy -m gᵀ c (after forward_kinematics).
double potential_energy(const Model& model, const Data& data);

}  // namespace fmpc::dynamics
