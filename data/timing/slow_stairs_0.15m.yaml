# Two stairs up, a landing, two stairs down, at the slow timing of Figure 4.7 (2.5 s swing,
# 2.5 s transfer, 2.5 s final transfer); tread 0.3 m, rise 0.15 m, feet 0.25 m apart, one foot
# per tread, left foot first, the last step squares up. Matches the terrain of
# data/sims/atlas_*_timing_stairs*.yaml: {type: stairs, x_start: 0.2, approach: 1.0, tread: 0.3,
# rise: 0.15, steps_up: 2, landing: 0.6, steps_down: 2}.
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 2.5
steps:
  - {side: left, position: [0.3, 0.125, 0.15], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
  - {side: right, position: [0.6, -0.125, 0.3], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
  - {side: left, position: [0.9, 0.125, 0.3], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
  - {side: right, position: [1.2, -0.125, 0.3], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
  - {side: left, position: [1.5, 0.125, 0.15], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
  - {side: right, position: [1.8, -0.125, 0.0], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
  - {side: left, position: [1.8, 0.125, 0.0], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
