# Adjusted by fmpc timing data/timing/slow_0.4m_narrow.yaml --max-knee-bend 0.4 --step all --reference mpc (QP loop, relinearized).
# Knee bend at each touchdown [rad], nominal timing: 0.894, 0.894, 0.910
# adjusted timing: 0.400, 0.400, 0.615
# (touchdown CoM of the chapter 2 MPC's reference: minimum-jerk CoP blends, reverse-time DCM.)
# transfer_split / swing_split: share of T_iniDS / T_iniSS (4.14) in each phase.
initial_left: {position: [0.0, 0.089, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.089, 0.0], yaw: 0.0}
final_transfer_time: 0.10000000000000142
final_transfer_split: 0.5
steps:
  - {side: left, position: [0.4, 0.089, 0.0], yaw: 0.0, swing_time: 2.5000014584665724, transfer_time: 2.500000387405183, transfer_split: 0.5, swing_split: 0.5}
  - {side: right, position: [0.8, -0.089, 0.0], yaw: 0.0, swing_time: 2.5015978621392003, transfer_time: 0.2958551885088947, transfer_split: 0.4999999999999092, swing_split: 0.5}
  - {side: left, position: [1.2, 0.089, 0.0], yaw: 0.0, swing_time: 3.6873951430049168, transfer_time: 0.29563644937714106, transfer_split: 0.4999999999999628, swing_split: 0.5000000000000001}
