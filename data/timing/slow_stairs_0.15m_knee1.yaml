# Adjusted by fmpc timing data/timing/slow_stairs_0.15m.yaml --max-knee-bend 1 --step all (QP loop, relinearized).
# Knee bend at each touchdown [rad], nominal timing: 1.096, 1.096, 0.519, 0.519, 1.350, 1.350, 0.324
# adjusted timing: 1.000, 1.000, 0.519, 0.519, 1.186, 1.186, 0.324
# transfer_split / swing_split: share of T_iniDS / T_iniSS (4.14) in each phase.
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 2.5
final_transfer_split: 0.5
steps:
  - {side: left, position: [0.3, 0.125, 0.15], yaw: 0.0, swing_time: 1.2491258426816514, transfer_time: 2.501388062476926, transfer_split: 0.5000000010474082, swing_split: 0.9190003265575586}
  - {side: right, position: [0.6, -0.125, 0.3], yaw: 0.0, swing_time: 1.2448295984788935, transfer_time: 2.5474308932032423, transfer_split: 0.5077551289520267, swing_split: 0.9174269807462173}
  - {side: left, position: [0.9, 0.125, 0.3], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5473546302126584, transfer_split: 0.5077428714014168, swing_split: 0.5}
  - {side: right, position: [1.2, -0.125, 0.3], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5, transfer_split: 0.5, swing_split: 0.5}
  - {side: left, position: [1.5, 0.125, 0.15], yaw: 0.0, swing_time: 4.244867383277717, transfer_time: 2.5, transfer_split: 0.5, swing_split: 0.3306472611016668}
  - {side: right, position: [1.8, -0.125, 0.0], yaw: 0.0, swing_time: 4.290284986681505, transfer_time: 0.09999999999999787, transfer_split: 0.5000000000000178, swing_split: 0.3373234142929234}
  - {side: left, position: [1.8, 0.125, 0.0], yaw: 0.0, swing_time: 2.5, transfer_time: 0.09999999999999787, transfer_split: 0.5000000000000178, swing_split: 0.5}
