# Dissertation Figure 2.9 analog, the run without step adjustment: the 210 N lateral push of
# escher_mpc_push_lateral_210n_no_cmp.yaml (CMP on the CoP) with R_f raised from 2.5 to 1e6, so
# that the MPC keeps every step on the nominal plan (an adjustment of a millimetre costs more than
# the whole DCM tracking term) and can only move the VRP inside the support. `fmpc figures --only
# fig2_9_step_adjustment` overlays it on the run with step adjustment. Reduced-order simulator.
scenario: escher_mpc_push_lateral_210n_no_cmp_fixed_steps
robot: ../robots/escher.yaml
plan: {generator: straight_walking, steps: 6, step_length: 0.3, step_width: 0.25, swing_time: 1.125,
       transfer_time: 0.375, final_transfer_time: 0.5}
pushes:
  - {force: [0, 210], step: 2, at: mid_swing, duration: 0.1}
controller:
  type: mpc
  weights: table_2_2     # Q_xi 1e-4, Q_f 1e6, Q_v 100, Q_fp 5e-4, R_xi 1e-3, R_theta 2.5, m = 1
  r_f: 1.0e6             # steps pinned to the nominal plan (Table 2.2: 2.5)
  solve_period: 0.05
  solve_latency: 0.05
  dcm_prediction: true
  cmp_margin: 0          # the CMP stays on the CoP
