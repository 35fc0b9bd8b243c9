#pragma once
// Peer rigid-body engines (MuJoCo 2.2.2, DART 6.12) holding the same robot as an fmpc
// dynamics::Model, for the cross-validation tests and `fmpc bench dynamics`. Only the library
// fmpc_peers (experiments/peers/) includes or links MuJoCo and DART; this header exposes neither.
//
// Every input and output here is in fmpc's conventions (rigid_body.hpp): v = [base linear, base
// angular (both in the base frame), joints], tau dual to v. The peers convert:
//  - MuJoCo qvel = T v with T = diag(R, I, I) (linear velocity in the world frame); so
//    M = Tᵀ M_mj T, b = Tᵀ (b_mj + M_mj Ṫv), v̇ = T⁻¹ (qacc - Ṫv), Ṫv = [R (w x v_lin); 0].
//  - DART's free joint uses [body angular, body linear]: a permutation of fmpc's base block, and
//    its joints are mapped by name.
#include <memory>
#include <string>

#include <Eigen/Core>

#include "fmpc/dynamics/rigid_body.hpp"

namespace fmpc::experiments::peers {

/// What the bench times (each engine's own kernel for the same work).
enum class Kernel { rnea, crba, aba, centroidal };
const char* to_string(Kernel k);

class DynamicsPeer {
 public:
  virtual ~DynamicsPeer() = default;
  virtual std::string name() const = 0;
  /// Joint-space inertia in fmpc's coordinates.
  virtual Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& q) = 0;
  /// C(q, v) v + g(q) in fmpc's coordinates.
  virtual Eigen::VectorXd bias(const Eigen::VectorXd& q, const Eigen::VectorXd& v) = 0;
  /// Inverse dynamics tau(q, v, a).
  virtual Eigen::VectorXd inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                           const Eigen::VectorXd& a) = 0;
  /// Forward dynamics v̇(q, v, tau).
  virtual Eigen::VectorXd forward_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                           const Eigen::VectorXd& tau) = 0;
  /// Centroidal momentum [linear; angular about the CoM] in the world frame.
  virtual dynamics::Vector6 centroidal_momentum(const Eigen::VectorXd& q,
                                                const Eigen::VectorXd& v) = 0;

  /// Converts (q, v, a-or-tau) to the engine's native state once, for run().
  virtual void prepare(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                       const Eigen::VectorXd& a_or_tau) = 0;
  /// One call of the engine's kernel on the prepared state (what the bench times).
  virtual void run(Kernel k) = 0;
  /// The engine calls run(k) makes, for the bench's printout.
  virtual std::string describe(Kernel k) const = 0;
};

bool have_mujoco();
bool have_dart();
/// data/robots of the source tree this build was configured from.
std::string default_robots_dir();

/// MuJoCo model written as MJCF from the same numbers (free joint root, no contacts, no
/// constraints). Throws std::runtime_error when MuJoCo is unavailable or refuses the model.
std::unique_ptr<DynamicsPeer> make_mujoco_peer(const dynamics::Model& model);
/// DART skeleton loaded from the URDF file (absolute path) with a floating root; links without
/// an inertial get zero mass. Throws std::runtime_error when DART is unavailable.
std::unique_ptr<DynamicsPeer> make_dart_peer(const std::string& urdf_path,
                                             const dynamics::Model& model);

}  // namespace fmpc::experiments::peers
