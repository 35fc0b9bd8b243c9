# Adjusted by fmpc timing data/timing/slow_stairs_0.15m.yaml --max-knee-bend 1 --step all --reference mpc (QP loop, relinearized).
# Knee bend at each touchdown [rad], nominal timing: 0.984, 0.984, 0.700, 0.700, 1.441, 1.441, 0.307
# adjusted timing: 0.984, 0.984, 0.700, 0.700, 1.204, 1.204, 0.307
# (touchdown CoM of the chapter 2 MPC's reference: minimum-jerk CoP blends, reverse-time DCM.)
# transfer_split / swing_split: share of T_iniDS / T_iniSS (4.14) in each phase.
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 2.5
final_transfer_split: 0.5
steps:
  - {side: left, position: [0.3, 0.125, 0.15], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5, transfer_split: 0.5, swing_split: 0.5}
  - {side: right, position: [0.6, -0.125, 0.3], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5, transfer_split: 0.5, swing_split: 0.5}
  - {side: left, position: [0.9, 0.125, 0.3], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5, transfer_split: 0.5, swing_split: 0.5}
  - {side: right, position: [1.2, -0.125, 0.3], yaw: 0.0, swing_time: 2.5, transfer_time: 2.5, transfer_split: 0.5, swing_split: 0.5}
  - {side: left, position: [1.5, 0.125, 0.15], yaw: 0.0, swing_time: 2.883599947168474, transfer_time: 2.5, transfer_split: 0.5, swing_split: 0.49938823319989295}
  - {side: right, position: [1.8, -0.125, 0.0], yaw: 0.0, swing_time: 3.7856971004116606, transfer_time: 0.10000000000000142, transfer_split: 0.5, swing_split: 0.5000000000000001}
  - {side: left, position: [1.8, 0.125, 0.0], yaw: 0.0, swing_time: 2.5, transfer_time: 0.10000000000000142, transfer_split: 0.5, swing_split: 0.5}
