# Forward push in the middle of the third swing while walking 0.3 m steps (0.95 s per step) on
# the Atlas-like robot: feedback + angular momentum + simple step adjustment (CMP within 0.06 m
# of the support polygon). Reduced-order simulator.
scenario: atlas_icp_push_forward
robot: ../robots/atlas.yaml
plan:
  generator: straight_walking
  steps: 6
  step_length: 0.3
  step_width: 0.25
  swing_time: 0.7
  transfer_time: 0.25
  final_transfer_time: 1.0
controller:
  type: icp
  angular_momentum: true
  step_adjustment: simple
  cmp_expand: 0.06
simulator:
  control_dt: 0.004
pushes:
  - magnitude: 300
    direction_deg: 0
    step: 2
    at: mid_swing
    duration: 0.1
