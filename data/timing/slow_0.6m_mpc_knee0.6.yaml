# Adjusted by fmpc timing data/timing/slow_0.6m.yaml --max-knee-bend 0.6 --step all --reference mpc (QP loop, relinearized).
# Knee bend at each touchdown [rad], nominal timing: 1.537, 1.537, 1.567
# adjusted timing: 0.600, 0.600, 1.070
# (touchdown CoM of the chapter 2 MPC's reference: minimum-jerk CoP blends, reverse-time DCM.)
# transfer_split / swing_split: share of T_iniDS / T_iniSS (4.14) in each phase.
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 0.09999999999999964
final_transfer_split: 0.4999999999999911
steps:
  - {side: left, position: [0.6, 0.125, 0.0], yaw: 0.0, swing_time: 2.500000230842071, transfer_time: 2.50000006463578, transfer_split: 0.5, swing_split: 0.5}
  - {side: right, position: [1.2, -0.125, 0.0], yaw: 0.0, swing_time: 2.501564205944419, transfer_time: 0.2121639628610381, transfer_split: 0.499999999999225, swing_split: 0.5000000000000001}
  - {side: left, position: [1.8, 0.125, 0.0], yaw: 0.0, swing_time: 3.9634949984600234, transfer_time: 0.21196609863948868, transfer_split: 0.5000000000003839, swing_split: 0.4870074178004877}
