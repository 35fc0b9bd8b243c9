# Slow steps in place (1.0 s swing + 1.0 s transfer) with the optimization-based swing speed-up
# (3.47-3.51) and a 45-degree push in the middle of the third swing. Atlas-like robot,
# reduced-order simulator.
scenario: atlas_icp_slow_speedup
robot: ../robots/atlas.yaml
plan:
  generator: stepping_in_place
  steps: 6
  step_width: 0.25
  swing_time: 1.0
  transfer_time: 1.0
  final_transfer_time: 1.0
controller:
  type: icp
  angular_momentum: true
  speed_up: optimization
  min_swing_time: 0.6
  step_adjustment: plan_inversion
simulator:
  control_dt: 0.004
pushes:
  - magnitude: 250
    direction_deg: 45
    step: 2
    duration: 0.1
