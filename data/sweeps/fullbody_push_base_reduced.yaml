# The reduced-order twin of fullbody_push_base.yaml for docs/sweeps.md's comparison: the same
# plan, controller and push on the reduced-order simulator (point-mass CoM, push at the CoM),
# with the reduced model of the full body (atlas_fullbody_standing.yaml: atlas.yaml with the
# URDF's standing CoM height), so that both simulators share one capturability bound.
scenario: fullbody_push_reduced
robot: ../robots/atlas_fullbody_standing.yaml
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
  type: reduced
  dt: 0.001
  control_dt: 0.004
  latency: 0.0
  settle_time: 1.0
push:
  magnitude: 0.0
  direction_deg: 0.0
  step: 1
  at: mid_swing
  duration: 0.1
