# Base scenario of the full-body push sweep (fullbody_push_variants.yaml): the Atlas-like URDF
# under the whole-body controller on the rigid-body simulator, the ICP feedback controller at
# 250 Hz, five 0.3 m steps (0.6 s swing + 0.2 s transfer), straight legs, the stack and fall
# criteria of data/sims/atlas_wbc_push_lateral.yaml. One `push` (a horizontal force on the base)
# of 0.1 s from the middle of the swing of step 1 (the second step), so that four steps remain
# to recover and a case is about 5.6 s of simulation. The sweep varies the controller variant
# and push.direction_deg and bisects on push.magnitude. fullbody_push_base_reduced.yaml is the
# same plan and controller on the reduced-order simulator. docs/sweeps.md.
scenario: fullbody_push
robot: data/robots/atlas.urdf
reduced_model: atlas
plan:
  generator: straight_walking
  steps: 5
  step_length: 0.3
  step_width: 0.178
  swing_time: 0.6
  transfer_time: 0.2
  final_transfer_time: 0.6
controller:
  type: icp
  adjusted_steps: 2
simulator:
  type: rigid_body
  integrator: semi_implicit
  fixed_step: 5.0e-5
  control_dt: 0.004
  latency: 0.0
  settle_time: 1.0
wbc:
  dt: 0.001
  straight_legs: true
  toe_off: true
  swing_target_freeze: 0.1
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
push:
  magnitude: 0.0
  direction_deg: 0.0
  step: 1
  at: mid_swing
  duration: 0.1
