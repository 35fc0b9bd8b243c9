# Dissertation Figure 2.14: 6 steps of 0.3 m, 1 s steps (0.7 s swing, 0.3 s double support),
# turning 0.15 rad per step (0.9 rad in all). ESCHER-like, DCM MPC (Table 2.2). Reduced-order.
scenario: escher_mpc_turn
robot: ../robots/escher.yaml
plan: {generator: turning_walking, steps: 6, step_length: 0.3, step_width: 0.25,
       yaw_per_step: 0.15, swing_time: 0.7, transfer_time: 0.3, final_transfer_time: 0.5}
controller:
  type: mpc
  weights: table_2_2     # Q_xi 1e-4, Q_f 1e6, Q_v 100, Q_fp 5e-4, R_xi 1e-3, R_f 2.5, R_theta 2.5, m = 1
  solve_period: 0.05     # a solve every 0.05 s ...
  solve_latency: 0.05    # ... taking effect 0.05 s later (simulated; the runner's latency stays 0)
  dcm_prediction: true
