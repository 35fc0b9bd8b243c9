# The full stack turning in place: 90 degrees over six steps of 15 degrees (0.7 s swing, 0.4 s
# transfer), the chapter 3 ICP feedback controller (250 Hz) driving the chapter 5 whole-body
# controller (1 kHz, straight legs, toe-off) on the rigid-body Atlas-like humanoid
# (semi-implicit, 5e-5 s). The pelvis yaw follows the feet. docs/closed_loop.md.
# Run: fmpc sim data/sims/atlas_wbc_turn.yaml --out DIR
scenario: atlas_wbc_turn
robot: data/robots/atlas.urdf
reduced_model: atlas
plan:
  generator: turning_walking
  steps: 6
  step_length: 0.0
  yaw_per_step: 0.2617993877991494   # 15 degrees
  step_width: 0.178
  swing_time: 0.7
  transfer_time: 0.4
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
