# 3 stairs, tread 0.3 m, rise 0.19685 m (7.75 in), one foot per stair, the other joining on top.
# Written by save_plan from dynamics::stairs(3, 0.3, 0.25).
# Default timing: swing 0.6 s, transfer 0.2 s, final transfer 0.2 s, left foot first.
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 0.2
steps:
  - {side: left, position: [0.3, 0.125, 0.19685], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [0.6, -0.125, 0.3937], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: left, position: [0.8999999999999999, 0.125, 0.59055], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [0.8999999999999999, -0.125, 0.59055], yaw: 0.0, swing_time: 0.6, transfer_time: 0.2}
