# Five 0.19685 m stairs up (Figure 5.12) for the rigid-body Atlas-like robot, one stair per
# step pair: the leading foot up, the trailing one joining it. Treads of 0.36 m (0.32 m let the
# lifting toe hit the riser), each foothold 2 cm behind the tread's middle (k * 0.36 - 0.02) so
# that the rolled-forward toe keeps room to the next riser. 0.8 s swing, 0.4 s transfer.
# Used by data/sims/atlas_wbc_stairs.yaml (terrain x_start 0.2225).
initial_left: {position: [0.0, 0.089, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.089, 0.0], yaw: 0.0}
final_transfer_time: 0.6
steps:
  - {side: left, position: [0.34, 0.089, 0.19685], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: right, position: [0.34, -0.089, 0.19685], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: left, position: [0.7, 0.089, 0.3937], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: right, position: [0.7, -0.089, 0.3937], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: left, position: [1.06, 0.089, 0.59055], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: right, position: [1.06, -0.089, 0.59055], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: left, position: [1.42, 0.089, 0.7874], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: right, position: [1.42, -0.089, 0.7874], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: left, position: [1.78, 0.089, 0.98425], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: right, position: [1.78, -0.089, 0.98425], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
