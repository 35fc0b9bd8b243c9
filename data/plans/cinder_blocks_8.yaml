# 8 steps of 0.3 m over cinder blocks: up to 0.15 m, up to 0.3 m, down to 0.15 m, back to the
# ground, both feet on each level.
# Written by save_plan from dynamics::cinder_blocks({0.15, 0.15, 0.3, 0.3, 0.15, 0.15, 0.0, 0.0}, 0.3, 0.25).
# Default timing: swing 0.6 s, transfer 0.2 s, final transfer 0.2 s, left foot first.
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 0.2
steps:
  - {side: left, position: [0.3, 0.125, 0.15], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [0.6, -0.125, 0.15], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: left, position: [0.8999999999999999, 0.125, 0.3], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [1.2, -0.125, 0.3], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: left, position: [1.5, 0.125, 0.15], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [1.7999999999999998, -0.125, 0.15], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: left, position: [2.1, 0.125, 0.0], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [2.4, -0.125, 0.0], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
