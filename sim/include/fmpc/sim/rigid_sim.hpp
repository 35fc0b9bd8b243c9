#pragma once
/// @file rigid_sim.hpp
/// Rigid-body simulator with compliant point contacts (docs/rigid_sim.md).
///
/// The state y = [q; v] is integrated either by SUNDIALS CVODE (BDF, Newton iteration, dense
/// linear solver, an approximate Jacobian assembled from the contact stiffness and damping,
/// restarted with a stop time at every control tick and at every push switch), or by a
/// fixed-step semi-implicit (symplectic) Euler method for sweeps. Joint torques are held over
/// a tick (zero-order hold) and clamped to the torque limits. Sensors read the state at tick
/// boundaries, with optional seeded Gaussian noise. A run is bitwise reproducible: the wall
/// clock is never read, and save()/restore() capture everything a future step depends on.

#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fmpc/sim/contact.hpp"
#include "fmpc/sim/contact_terrain.hpp"
#include "fmpc/sim/rigid_sim_system.hpp"

namespace fmpc::sim {

enum class RigidIntegrator { cvode, semi_implicit };
std::string to_string(RigidIntegrator integrator);

/// Where a run stands. Anything but `running` is final: step() then does nothing.
enum class RigidSimStatus { running, fell, diverged, integrator_failure };
std::string to_string(RigidSimStatus status);

/// An external wrench on the base (world frame: the force acts through the base origin),
/// applied during [start, start + duration).
struct WrenchPush {
  double start = 0.0;
  double duration = 0.1;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  /// A pure force of `magnitude` [N] along `direction` (normalized here).
  static WrenchPush force_push(double start, double duration, double magnitude,
                               const Eigen::Vector3d& direction);
};

/// Standard deviations of the additive Gaussian sensor noise (0 = exact).
struct SensorNoise {
  double joint_position = 0.0;         ///< rad
  double joint_velocity = 0.0;         ///< rad/s
  double base_position = 0.0;          ///< m
  double base_orientation = 0.0;       ///< rad (a random small rotation)
  double base_linear_velocity = 0.0;   ///< m/s
  double base_angular_velocity = 0.0;  ///< rad/s
  double force = 0.0;                  ///< N (each foot force component)
  double torque = 0.0;                 ///< N m (each foot torque component)
};

struct RigidSimSettings {
  RigidIntegrator integrator = RigidIntegrator::cvode;
  double fixed_step = 2.0e-4;  ///< semi-implicit step [s]; a tick is split into equal sub-steps
  double rel_tol = 1e-6;       ///< CVODE tolerances
  double abs_tol = 1e-7;
  long max_steps = 20000;  ///< CVODE steps per restart interval
  /// First CVODE step after each restart [s] (0: CVODE's own estimate, which costs extra
  /// right-hand sides and starts tiny); clipped to the interval.
  double initial_step = 0.0;
  bool contact_jacobian = true;  ///< false: CVODE's own finite-difference dense Jacobian
  ContactParameters contact;
  Eigen::VectorXd torque_limit;  ///< per actuated joint, > 0 (empty: no limit)
  /// Divergence: a non-finite state or |v|∞ above this.
  double max_speed = 200.0;
  /// Fall: base height below `fall_height` or base z axis tilted more than `fall_tilt` [rad].
  double fall_height = -1e9;
  double fall_tilt = 3.2;  ///< > π: never
  SensorNoise noise;
  std::uint64_t seed = 1;
  /// Throws std::invalid_argument on a bad value (nv-dependent checks happen in RigidSim).
  void validate() const;
};

/// A force and torque (world frame); the torque is about `point`.
struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

/// What the sensors report at a tick boundary.
struct SensorReading {
  double t = 0.0;
  Eigen::VectorXd joint_position, joint_velocity;
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d base_linear_velocity = Eigen::Vector3d::Zero();   ///< world
  Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();  ///< world
  std::vector<Wrench> group_wrench;  ///< per contact group (foot), about its point centroid
  /// Per group centre of pressure on the horizontal plane through the wrench point (NaN when
  /// the group carries no normal force), and the CoP of all contacts together.
  std::vector<Eigen::Vector2d> group_cop;
  Eigen::Vector2d cop = Eigen::Vector2d::Constant(0.0);
  double total_normal_force = 0.0;
};

/// Counters of the integration work (accumulated over restarts: CVodeReInit resets CVODE's).
struct RigidSimCounters {
  long ticks = 0;
  long rhs_calls = 0;       ///< dynamics evaluations (CVODE right-hand sides or Euler steps)
  long jacobian_calls = 0;  ///< supplied Jacobian evaluations
  long steps = 0;           ///< integrator steps
  long restarts = 0;        ///< CVODE (re)initializations
};

/// Everything step() depends on, for save()/restore().
struct RigidSimState {
  double t = 0.0;
  Eigen::VectorXd q, v;
  RigidSimStatus status = RigidSimStatus::running;
  double event_time = -1.0;
  std::mt19937_64 rng;
  RigidSimCounters counters;
};

class RigidSim {
 public:
  /// The system is borrowed and must outlive the simulator.
  RigidSim(ContactSystem& system, ContactTerrain terrain, RigidSimSettings settings);
  ~RigidSim();
  RigidSim(const RigidSim&) = delete;
  RigidSim& operator=(const RigidSim&) = delete;

  /// Sets time, configuration and velocity; clears the status, keeps pushes and counters.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
             double t = 0.0);
  void add_push(const WrenchPush& push);
  void clear_pushes() { pushes_.clear(); }

  /// Advances by `duration` with the actuated-joint torques held (clamped to the limits).
  /// Returns the status afterwards; does nothing unless running.
  RigidSimStatus step(const Eigen::Ref<const Eigen::VectorXd>& joint_torque, double duration);

  double time() const { return t_; }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& v() const { return v_; }
  RigidSimStatus status() const { return status_; }
  /// Time the run fell or diverged (negative while running).
  double event_time() const { return event_time_; }
  const RigidSimCounters& counters() const { return counters_; }
  /// Torques applied in the last step (after clamping).
  const Eigen::VectorXd& applied_torque() const { return applied_; }

  /// Sensor outputs at the current state; noise draws advance the seeded generator.
  SensorReading sense();
  /// Exact contact forces (world) at the current state, one per contact point.
  std::vector<Eigen::Vector3d> contact_forces();
  /// Energy stored in the contact springs, Σ k δⁿ⁺¹/(n+1) (exact for plane faces).
  double contact_potential_energy();

  RigidSimState save() const;
  void restore(const RigidSimState& state);

  ContactSystem& system() { return system_; }
  const ContactTerrain& terrain() const { return terrain_; }
  const RigidSimSettings& settings() const { return settings_; }

  /// Right-hand side ẏ = f(y) with the current held torques and wrench (used by the CVODE
  /// callbacks; public for tests). y and ydot have size nq + nv.
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> ydot);
  /// The approximate Jacobian ∂f/∂y (column-major, (nq+nv)²) from the contact derivatives.
  void approximate_jacobian(const Eigen::Ref<const Eigen::VectorXd>& y,
                            Eigen::Ref<Eigen::MatrixXd> jac);

 private:
  struct Cvode;
  void generalized_force(Eigen::Ref<Eigen::VectorXd> tau, bool with_derivatives);
  void advance(double t_end);
  void check_events();

  ContactSystem& system_;
  ContactTerrain terrain_;
  RigidSimSettings settings_;
  std::vector<WrenchPush> pushes_;
  int nq_, nv_, na_;
  double t_ = 0.0;
  Eigen::VectorXd q_, v_;
  RigidSimStatus status_ = RigidSimStatus::running;
  double event_time_ = -1.0;
  std::mt19937_64 rng_;
  RigidSimCounters counters_;
  Eigen::VectorXd applied_;  // held joint torques
  Eigen::Vector3d push_force_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d push_torque_ = Eigen::Vector3d::Zero();
  // Workspace.
  Eigen::VectorXd tau_, vdot_, y_, ydot_;
  Eigen::MatrixXd jc_, map_, mass_, kq_, kv_;
  std::vector<ContactForce> forces_;
  std::vector<char> active_;
  std::unique_ptr<Cvode> cvode_;
};

}  // namespace fmpc::sim
