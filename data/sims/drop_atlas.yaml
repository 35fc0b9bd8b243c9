# Passive drop: the Atlas-like humanoid released 5 cm above flat ground with zero joint torques
# (it lands and starts to fold: joint position limits are not modelled, so a longer passive run
# folds the limbs until the divergence check stops it), integrated by CVODE. docs/rigid_sim.md.
# Run: fmpc sim data/sims/drop_atlas.yaml --out DIR
scenario: drop_atlas
robot: data/robots/atlas.urdf
duration: 0.6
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
  sole_clearance: 0.05  # lowest sole corner 5 cm above the ground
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
  type: none
torque_limits: urdf
sensors:
  seed: 1
