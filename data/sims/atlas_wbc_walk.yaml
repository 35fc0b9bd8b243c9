# The full stack on the rigid-body Atlas-like humanoid: the chapter 3 ICP feedback controller
# (planner + feedback QP, 250 Hz) drives the chapter 5 whole-body controller (1 kHz, straight
# legs with the privileged configuration and toe-off), whose joint torques the rigid-body
# simulator integrates (semi-implicit, 5e-5 s). Ten 0.4 m steps of 0.8 s (0.6 s swing, 0.2 s
# transfer). docs/closed_loop.md, docs/wbc.md.
# Run: fmpc sim data/sims/atlas_wbc_walk.yaml --out DIR
scenario: atlas_wbc_walk
robot: data/robots/atlas.urdf
reduced_model: atlas
plan:
  generator: straight_walking
  steps: 10
  step_length: 0.4
  step_width: 0.178
  swing_time: 0.6
  transfer_time: 0.2
  final_transfer_time: 0.6
controller:
  type: icp
simulator:
  type: rigid_body
  integrator: semi_implicit
  fixed_step: 5.0e-5     # at 2e-4 s the regularized friction lets the stance feet creep
  control_dt: 0.004      # the ICP controller at 250 Hz
  latency: 0.0
  settle_time: 1.0
wbc:
  dt: 0.001              # the whole-body controller at 1 kHz
  straight_legs: true
  # The momentum rows (5.6 with 5.8, or 5.7) weighted above the swing foot's: late in the
  # swing the swing knee nears its limit and, at the default weight 10, the QP moved the
  # floating base to keep the foot on its path and let the DCM run up to 9 cm ahead.
  momentum_weight: 300.0
  toe_off: true
initial:
  posture:
    l_leg_hpy: -0.3
    l_leg_kny: 0.6
    l_leg_aky: -0.3
    r_leg_hpy: -0.3
    r_leg_kny: 0.6
    r_leg_aky: -0.3
    l_arm_shx: -1.2
    r_arm_shx: 1.2
torque_limits: urdf
fall:
  base_height_fraction: 0.8
  tilt: 1.0
  stance_slip: 0.02
