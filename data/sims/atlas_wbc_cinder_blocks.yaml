# The cinder-block course of Figures 2.15-2.16 (0.4 m tiers: +0.075, +0.075, +0.15, -0.075,
# -0.075, -0.15 m) with the full stack: the chapter 3 ICP feedback controller drives the
# chapter 5 whole-body controller (straight legs, toe-off), whose torques the rigid-body
# simulator integrates. One tier per step pair, 0.8 s swing, 0.4 s transfer. A step up lifts
# before it moves horizontally, a step down moves out over the edge before it descends; toe-off
# criterion 3 of 5.5.1 is off as on the stairs. docs/closed_loop.md, docs/wbc.md.
# Run: fmpc sim data/sims/atlas_wbc_cinder_blocks.yaml --out DIR
scenario: atlas_wbc_cinder_blocks
robot: data/robots/atlas.urdf
reduced_model: atlas
plan: ../plans/atlas_cinder_blocks_6x0.4m.yaml
terrain:
  type: cinder_blocks
  x_start: 0.2425        # the first foothold's sole centre (0.0425 ahead of the ankle) mid-tier
  approach: 1.0
  block_length: 0.4
  height_changes: [0.075, 0.075, 0.15, -0.075, -0.075, -0.15]
controller:
  type: icp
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
  toe_off: {enabled: true, cop_toe_distance: 1.0}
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
