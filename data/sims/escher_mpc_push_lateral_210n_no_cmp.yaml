# Dissertation Figure 2.9 analog, the run with step adjustment: the 210 N lateral push of
# escher_mpc_push_lateral_210n.yaml with the CMP kept on the CoP (cmp_margin: 0, no angular
# momentum), so that moving the step is the only way to recover beyond the CoP in the foot.
# `fmpc figures --only fig2_9_step_adjustment` overlays it on the same run with the steps
# pinned (escher_mpc_push_lateral_210n_no_cmp_fixed_steps.yaml). Reduced-order simulator.
scenario: escher_mpc_push_lateral_210n_no_cmp
robot: ../robots/escher.yaml
plan: {generator: straight_walking, steps: 6, step_length: 0.3, step_width: 0.25, swing_time: 1.125,
       transfer_time: 0.375, final_transfer_time: 0.5}
pushes:
  - {force: [0, 210], step: 2, at: mid_swing, duration: 0.1}
controller:
  type: mpc
  weights: table_2_2     # Q_xi 1e-4, Q_f 1e6, Q_v 100, Q_fp 5e-4, R_xi 1e-3, R_f 2.5, R_theta 2.5, m = 1
  solve_period: 0.05
  solve_latency: 0.05
  dcm_prediction: true
  cmp_margin: 0          # the CMP stays on the CoP
