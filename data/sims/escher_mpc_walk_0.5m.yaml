# Dissertation Figure 2.13 (Table 2.2): 6 steps of 0.5 m, 1 s steps (0.8 s swing, 0.2 s double
# support), ESCHER-like robot, DCM MPC with m = 1 and the DCM prediction (2.39) on.
# Reduced-order simulator: its numbers are not the dissertation's full-body Gazebo ones.
scenario: escher_mpc_walk_0.5m
robot: ../robots/escher.yaml
plan: {generator: straight_walking, steps: 6, step_length: 0.5, step_width: 0.25, swing_time: 0.8,
       transfer_time: 0.2, final_transfer_time: 0.5}
controller:
  type: mpc
  weights: table_2_2     # Q_xi 1e-4, Q_f 1e6, Q_v 100, Q_fp 5e-4, R_xi 1e-3, R_f 2.5, R_theta 2.5, m = 1
  solve_period: 0.05     # a solve every 0.05 s ...
  solve_latency: 0.05    # ... taking effect 0.05 s later (simulated; the runner's latency stays 0)
  dcm_prediction: true
