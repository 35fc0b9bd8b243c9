# A short stairs walk up and down with the DCM MPC: two stairs up (0.15 m rise, 0.3 m tread),
# a one-step landing, two stairs down, one foot per stair (ESCHER-like, reduced-order
# simulator). The CoM height plan follows the stairs, so the MPC's ω(t) (2.11) departs from
# the flat-ground constant at every rise and drop. Each step is kept on its stair (free to
# move on it, ankle 0.09 m inside the stair's front and back edges).
scenario: escher_mpc_stairs
robot: ../robots/escher.yaml
plan:
  generator: cinder_blocks   # one step per tier at the given heights
  heights: [0.15, 0.3, 0.3, 0.15, 0.0, 0.0]
  step_length: 0.3
  step_width: 0.25
  swing_time: 1.2
  transfer_time: 0.4
  final_transfer_time: 1.0
terrain:
  type: stairs
  x_start: 0.15
  approach: 1.0
  tread: 0.3
  rise: 0.15
  steps_up: 2
  landing: 0.3
  steps_down: 2
controller:
  type: mpc
  weights: table_2_2     # m = 1; the tests widen the window to m = 2 and 3
  solve_period: 0.05
  solve_latency: 0.05
  dcm_prediction: true
  r_f: 100
  terrain_regions: true
  region_margin: 0.09
