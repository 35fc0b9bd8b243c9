# Lateral push in the middle of the third swing, Atlas-like robot stepping in place with fast
# steps (0.70 s swing + 0.25 s transfer), every chapter 3 feature on: angular momentum,
# dynamics-based swing speed-up (minimum swing 0.6 s) and plan-inversion step adjustment.
# Reduced-order simulator.
scenario: atlas_icp_push_lateral
robot: ../robots/atlas.yaml
plan:
  generator: stepping_in_place
  steps: 6
  step_width: 0.25
  swing_time: 0.7
  transfer_time: 0.25
  final_transfer_time: 1.0
controller:
  type: icp
  angular_momentum: true
  speed_up: dynamics
  min_swing_time: 0.6
  step_adjustment: plan_inversion
  adjusted_steps: 2
simulator:
  control_dt: 0.004
pushes:
  - magnitude: 400      # N
    direction_deg: 90   # toward +y (left)
    step: 2             # starts at the middle of step 2's swing
    at: mid_swing
    duration: 0.1
