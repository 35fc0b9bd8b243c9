# 3 steps of 0.2 m straight ahead, feet 0.25 m apart, slow timing of Figure 4.7:
# 2.5 s swing and 2.5 s transfer (5.0 s steps), 2.5 s final transfer; left foot first.
# Same as dynamics::straight_walking(3, 0.2, 0.25, {2.5, 2.5, 2.5}).
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 2.5
steps:
  - {side: left, position: [0.2, 0.125, 0.0], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
  - {side: right, position: [0.4, -0.125, 0.0], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
  - {side: left, position: [0.6, 0.125, 0.0], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
