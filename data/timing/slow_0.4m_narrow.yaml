# 3 steps of 0.4 m straight ahead with the rigid-body Atlas-like robot's stance width (feet
# 0.178 m apart, its soles at ±0.089 m), slow timing of Figure 4.7: 2.5 s swing and 2.5 s
# transfer (5.0 s steps), 2.5 s final transfer; left foot first. The full-body analog of
# slow_0.4m.yaml (data/sims/atlas_wbc_timing_0.4m_*.yaml).
initial_left: {position: [0.0, 0.089, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.089, 0.0], yaw: 0.0}
final_transfer_time: 2.5
steps:
  - {side: left, position: [0.4, 0.089, 0.0], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
  - {side: right, position: [0.8, -0.089, 0.0], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
  - {side: left, position: [1.2, 0.089, 0.0], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5}
