# Dissertation Figures 2.15-2.16: cinder blocks with height changes +0.075, +0.075, +0.15,
# -0.075, -0.075, -0.15 m (one 0.4 m block per step), 2.5 s steps (1.875 s swing, 0.625 s double
# support), R_f = 100 and each step kept on its block (free to move on it, ankle 0.09 m inside
# the block's front and back edges). ESCHER-like, DCM MPC. Reduced-order simulator.
scenario: escher_mpc_cinder_blocks
robot: ../robots/escher.yaml
plan:
  generator: cinder_blocks
  heights: [0.075, 0.15, 0.3, 0.225, 0.15, 0.0]
  step_length: 0.4
  step_width: 0.25
  swing_time: 1.875
  transfer_time: 0.625
  final_transfer_time: 1.0
terrain:
  type: cinder_blocks
  x_start: 0.2
  approach: 1.0
  block_length: 0.4
  height_changes: [0.075, 0.075, 0.15, -0.075, -0.075, -0.15]
controller:
  type: mpc
  weights: table_2_2     # Q_xi 1e-4, Q_f 1e6, Q_v 100, Q_fp 5e-4, R_xi 1e-3, R_f 2.5, R_theta 2.5, m = 1
  solve_period: 0.05     # a solve every 0.05 s ...
  solve_latency: 0.05    # ... taking effect 0.05 s later (simulated; the runner's latency stays 0)
  dcm_prediction: true
  r_f: 100
  terrain_regions: true
  region_margin: 0.09
