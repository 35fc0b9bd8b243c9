# The small default comparison of `fmpc demo`: the two controllers of escher_mpc_vs_icp.yaml,
# four push directions, bisection to 20 N.
controllers:
  - {name: mpc, config: ../sims/escher_mpc_push_forward_270n.yaml}
  - {name: icp, config: escher_icp_push_forward_270n.yaml}
push_directions_deg: [0, 90, 180, 270]
push_step: 2
push_duration_s: 0.1
max_force_n: 1200
tolerance_n: 20
