# `fmpc compare data/compare/escher_mpc_vs_icp.yaml --out DIR`: the chapter 2 MPC (Table 2.2
# weights, m = 1, DCM prediction, 0.05 s simulated solve latency) against the chapter 3 ICP
# feedback QP on the same ESCHER-like 0.3 m walk with the 270 N forward push, and the largest
# recoverable 0.1 s mid-swing push of step 3 in eight directions.
controllers:
  - {name: mpc, config: ../sims/escher_mpc_push_forward_270n.yaml}
  - {name: icp, config: escher_icp_push_forward_270n.yaml}
push_directions_deg: [0, 45, 90, 135, 180, 225, 270, 315]
push_step: 2
push_duration_s: 0.1
max_force_n: 1500
tolerance_n: 2
