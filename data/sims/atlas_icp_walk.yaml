# ICP feedback walking on the Atlas-like robot in the reduced-order simulator (not a full-body
# model): six 0.3 m steps, 0.95 s per step (0.70 s swing + 0.25 s transfer), feedback only.
scenario: atlas_icp_walk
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
simulator:
  type: reduced
  dt: 0.001
  control_dt: 0.004      # 250 Hz, as on Atlas
  latency: 0.0
  settle_time: 1.0
