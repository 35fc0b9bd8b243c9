# Atlas-like humanoid standing on flat ground under a joint PD posture hold, integrated by
# CVODE (BDF, Newton, dense, supplied contact Jacobian, restarted every 1 ms control tick).
# Rigid-body simulator: docs/rigid_sim.md. Run: fmpc sim data/sims/stand_atlas.yaml --out DIR
scenario: stand_atlas
robot: data/robots/atlas.urdf
duration: 2.0
simulator:
  type: rigid_body
  integrator: cvode
  rel_tol: 1.0e-5
  abs_tol: 1.0e-6
  control_dt: 0.001
contact:
  stiffness: 2.0e6      # N/m^1.5 per sole corner
  exponent: 1.5
  dissipation: 20.0     # s/m
  friction: 0.8
  slip_velocity: 0.01   # m/s
terrain:
  type: flat
initial:
  sole_clearance: 0.0   # start at the static penetration
  center_com: true      # shift hip/ankle pitch so the CoM is over the feet
  posture:
    l_leg_hpy: -0.3
    l_leg_kny: 0.6
    l_leg_aky: -0.3
    r_leg_hpy: -0.3
    r_leg_kny: 0.6
    r_leg_aky: -0.3
    l_arm_shx: -1.2
    r_arm_shx: 1.2
    l_arm_elx: 0.5
    r_arm_elx: 0.5
controller:
  type: pd_posture
  kp: 100.0
  kd: 2.0
  gains:                # [kp N m/rad, kd N m s/rad] by joint-name substring, longest match wins
    _leg_: [3000.0, 20.0]
    back_: [2000.0, 40.0]
    _arm_: [200.0, 4.0]
    _arm_wr: [20.0, 0.3]
    neck: [50.0, 1.0]
torque_limits: urdf
fall:
  base_height: 0.5
  tilt: 1.0
sensors:
  seed: 1
