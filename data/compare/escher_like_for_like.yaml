# `fmpc compare data/compare/escher_like_for_like.yaml --out DIR`: the chapter 2 MPC and the
# chapter 3 ICP feedback QP (plan-inversion step adjustment) in like-for-like pairs on the
# ESCHER-like 0.3 m walk with the 270 N forward push: both with the CMP allowed 0.10 m outside the
# support (the robot's margin; angular momentum), and both with the CMP on the CoP. Largest
# recoverable 0.1 s mid-swing push of step 3 in eight directions.
controllers:
  - {name: mpc_cmp_0.10, config: ../sims/escher_mpc_push_forward_270n.yaml}
  - {name: icp_cmp_0.10, config: escher_icp_push_forward_270n.yaml}
  - {name: mpc_cmp_0, config: ../sims/escher_mpc_push_forward_270n_no_cmp.yaml}
  - {name: icp_cmp_0, config: escher_icp_push_forward_270n_no_am.yaml}
push_directions_deg: [0, 45, 90, 135, 180, 225, 270, 315]
push_step: 2
push_duration_s: 0.1
max_force_n: 1500
tolerance_n: 2
