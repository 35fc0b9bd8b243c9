# Dissertation Figure 2.21 (24.6 cm adjustment on ESCHER): 6 steps of 0.3 m, 1.5 s steps (1.125 s swing, 0.375 s double
# support), a 0.1 s push of 270 N forward midway through the third step (a left swing; +y is
# outward). ESCHER-like, DCM MPC (Table 2.2). Reduced-order simulator: compare the step
# adjustment with the dissertation's full-body number only as a reduced-order analogue.
scenario: escher_mpc_push_forward_270n
robot: ../robots/escher.yaml
plan: {generator: straight_walking, steps: 6, step_length: 0.3, step_width: 0.25, swing_time: 1.125,
       transfer_time: 0.375, final_transfer_time: 0.5}
pushes:
  - {force: [270, 0], step: 2, at: mid_swing, duration: 0.1}
controller:
  type: mpc
  weights: table_2_2     # Q_xi 1e-4, Q_f 1e6, Q_v 100, Q_fp 5e-4, R_xi 1e-3, R_f 2.5, R_theta 2.5, m = 1
  solve_period: 0.05     # a solve every 0.05 s ...
  solve_latency: 0.05    # ... taking effect 0.05 s later (simulated; the runner's latency stays 0)
  dcm_prediction: true
