# A forward push in swing recovered with the swing speed-up on the full body:
# atlas_wbc_push_forward.yaml (ten 0.4 m steps, straight legs, plan-inversion step adjustment
# over two steps, 300 N forward for 0.1 s from the middle of step 4's swing) with the
# dynamics-based speed-up (3.10-3.13) allowed down to 0.4 s swings. The whole-body controller
# re-times its swing to the shortened touchdown; the speed-up leaves the foot at least
# controller.speed_up_notice (rigid-body default 0.15 s) to come down. docs/closed_loop.md.
# Run: fmpc sim data/sims/atlas_wbc_push_forward_speedup.yaml --out DIR
scenario: atlas_wbc_push_forward_speedup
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
  step_adjustment: plan_inversion
  adjusted_steps: 2
  cmp_expand: 0.0        # the CMP kept in the support polygon (no angular momentum use)
  speed_up: dynamics
  min_swing_time: 0.4    # the 0.6 s swings may shorten by up to 0.2 s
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
pushes:
  - {magnitude: 300, direction_deg: 0, step: 4, at: mid_swing, duration: 0.1}
torque_limits: urdf
fall:
  base_height_fraction: 0.8
  tilt: 1.0
  stance_slip: 0.02
