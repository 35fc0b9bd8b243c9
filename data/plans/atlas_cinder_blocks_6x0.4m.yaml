# The cinder-block course of Figures 2.15-2.16 (0.4 m tiers: +0.075, +0.075, +0.15, -0.075,
# -0.075, -0.15 m) for the rigid-body Atlas-like robot, one tier per step pair. Footholds at
# k * 0.4, 3 cm behind the tier's middle going up (room to the next riser) and 3 cm ahead of it
# going down (room behind the heel to the edge left). 0.8 s swing, 0.4 s transfer.
# Used by data/sims/atlas_wbc_cinder_blocks.yaml (terrain x_start 0.2425).
initial_left: {position: [0.0, 0.089, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.089, 0.0], yaw: 0.0}
final_transfer_time: 0.6
steps:
  - {side: left, position: [0.37, 0.089, 0.075], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: right, position: [0.37, -0.089, 0.075], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: left, position: [0.77, 0.089, 0.15], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: right, position: [0.77, -0.089, 0.15], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: left, position: [1.17, 0.089, 0.3], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: right, position: [1.17, -0.089, 0.3], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: left, position: [1.63, 0.089, 0.225], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: right, position: [1.63, -0.089, 0.225], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: left, position: [2.03, 0.089, 0.15], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: right, position: [2.03, -0.089, 0.15], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: left, position: [2.43, 0.089, 0.0], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
  - {side: right, position: [2.43, -0.089, 0.0], yaw: 0.0, swing_time: 0.8, transfer_time: 0.4}
