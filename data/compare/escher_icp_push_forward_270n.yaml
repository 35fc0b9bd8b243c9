# The ICP feedback QP (chapter 3: feedback + angular momentum + plan-inversion step adjustment)
# on the scenario of escher_mpc_push_forward_270n.yaml (ESCHER-like robot, 6 steps of 0.3 m,
# 1.125 s swing + 0.375 s double support, 270 N forward for 0.1 s in the third swing), for
# `fmpc compare`. Reduced-order simulator.
scenario: escher_icp_push_forward_270n
robot: ../robots/escher.yaml
plan: {generator: straight_walking, steps: 6, step_length: 0.3, step_width: 0.25, swing_time: 1.125,
       transfer_time: 0.375, final_transfer_time: 0.5}
pushes:
  - {force: [270, 0], step: 2, at: mid_swing, duration: 0.1}
controller:
  type: icp
  angular_momentum: true
  step_adjustment: plan_inversion
