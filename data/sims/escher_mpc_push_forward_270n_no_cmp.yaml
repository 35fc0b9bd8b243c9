# escher_mpc_push_forward_270n.yaml with the CMP kept on the CoP (cmp_margin: 0): the MPC
# without angular momentum, the like-for-like partner of an ICP controller without it
# (data/compare/escher_like_for_like.yaml). Reduced-order simulator.
scenario: escher_mpc_push_forward_270n_no_cmp
robot: ../robots/escher.yaml
plan: {generator: straight_walking, steps: 6, step_length: 0.3, step_width: 0.25, swing_time: 1.125,
       transfer_time: 0.375, final_transfer_time: 0.5}
pushes:
  - {force: [270, 0], step: 2, at: mid_swing, duration: 0.1}
controller:
  type: mpc
  weights: table_2_2
  solve_period: 0.05
  solve_latency: 0.05
  dcm_prediction: true
  cmp_margin: 0          # no angular momentum (default: the robot's 0.10 m)
