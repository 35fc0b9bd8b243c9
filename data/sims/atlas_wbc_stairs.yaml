# Up five 0.19685 m stairs (Figure 5.12) with the full stack: the chapter 3 ICP feedback
# controller drives the chapter 5 whole-body controller (straight legs, toe-off), whose torques
# the rigid-body simulator integrates. One stair per step pair on 0.36 m treads, 0.8 s swing,
# 0.4 s transfer. The step-up swing lifts before it moves horizontally, and the trailing foot's
# toe-off may start wherever its CoP is (criterion 3 of 5.5.1 off: the trailing foot below
# carries little load). docs/closed_loop.md, docs/wbc.md.
# Run: fmpc sim data/sims/atlas_wbc_stairs.yaml --out DIR
scenario: atlas_wbc_stairs
robot: data/robots/atlas.urdf
reduced_model: atlas
plan: ../plans/atlas_stairs_5x0.36m.yaml
terrain:
  type: stairs
  x_start: 0.2225        # the first foothold's sole centre (0.0425 ahead of the ankle) mid-tread
  approach: 1.0
  tread: 0.36
  rise: 0.19685
  steps_up: 5
  landing: 1.0
  steps_down: 0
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
