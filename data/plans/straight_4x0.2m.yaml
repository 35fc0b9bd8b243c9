# 4 steps of 0.2 m straight ahead, feet 0.25 m apart: the walk of the plan-icp figures.
# Written by save_plan from dynamics::straight_walking(4, 0.2, 0.25).
# Default timing: swing 0.6 s, transfer 0.2 s, final transfer 0.2 s, left foot first.
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 0.2
steps:
  - {side: left, position: [0.2, 0.125, 0.0], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [0.4, -0.125, 0.0], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: left, position: [0.6000000000000001, 0.125, 0.0], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [0.8, -0.125, 0.0], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
