# escher_icp_push_forward_270n.yaml without angular momentum (the CMP on the CoP): the
# like-for-like partner of the MPC with cmp_margin: 0 (escher_like_for_like.yaml).
scenario: escher_icp_push_forward_270n_no_am
robot: ../robots/escher.yaml
plan: {generator: straight_walking, steps: 6, step_length: 0.3, step_width: 0.25, swing_time: 1.125,
       transfer_time: 0.375, final_transfer_time: 0.5}
pushes:
  - {force: [270, 0], step: 2, at: mid_swing, duration: 0.1}
controller:
  type: icp
  angular_momentum: false
  step_adjustment: plan_inversion
