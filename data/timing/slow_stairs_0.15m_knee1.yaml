# Adjusted by fmpc timing data/timing/slow_stairs_0.15m.yaml --max-knee-bend 1 --step all (QP loop, relinearized).
# Knee bend at each touchdown [rad], nominal timing: 1.096, 1.096, 0.519, 0.519, 1.350, 1.350, 0.324
# adjusted timing: 1.000, 1.000, 0.519, 0.519, 1.186, 1.186, 0.324
# transfer_split / swing_split: share of T_iniDS / T_iniSS (4.14) in each phase.
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 2.5
final_transfer_split: 0.5
steps:
  - {side: left, position: [0.3, 0.125, 0.15], yaw: 0.0, swing_time: 1.2491258511333538, transfer_time: 2.501388071767839, transfer_split: 0.4999999993742862, swing_split: 0.9190003271099284}
  - {side: right, position: [0.6, -0.125, 0.3], yaw: 0.0, swing_time: 1.2448296273311386, transfer_time: 2.547430891625961, transfer_split: 0.5077551287503221, swing_split: 0.9174269835568872}
  - {side: left, position: [0.9, 0.125, 0.3], yaw: 0.0, swing_time: 2.5, transfer_time: 2.547354443189789, transfer_split: 0.5077429009191002, swing_split: 0.5}
  - {side: right, position: [1.2, -0.125, 0.3], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5, transfer_split: 0.5, swing_split: 0.5}
  - {side: left, position: [1.5, 0.125, 0.15], yaw: 0.0, swing_time: 4.26548891339618, transfer_time: 2.5, transfer_split: 0.5, swing_split: 0.3293171486091213}
  - {side: right, position: [1.8, -0.125, 0.0], yaw: 0.0, swing_time: 4.295806675785869, transfer_time: 0.09999999999999809, transfer_split: 0.5000000000000189, swing_split: 0.33676501380446566}
  - {side: left, position: [1.8, 0.125, 0.0], yaw: 0.0, swing_time: 2.5, transfer_time: 0.09999999999999787, transfer_split: 0.5000000000000178, swing_split: 0.5}
