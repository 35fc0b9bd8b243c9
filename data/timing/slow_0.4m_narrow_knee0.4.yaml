# Adjusted by fmpc timing data/timing/slow_0.4m_narrow.yaml --max-knee-bend 0.4 --step all (QP loop, relinearized).
# Knee bend at each touchdown [rad], nominal timing: 0.694, 0.694, 0.699
# adjusted timing: 0.400, 0.400, 0.425
# transfer_split / swing_split: share of T_iniDS / T_iniSS (4.14) in each phase.
initial_left: {position: [0.0, 0.089, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.089, 0.0], yaw: 0.0}
final_transfer_time: 1.1909090909090914
final_transfer_split: 0.04198473282442769
steps:
  - {side: left, position: [0.4, 0.089, 0.0], yaw: 0.0, swing_time: 2.520311867589051, transfer_time: 2.4999896274884517, transfer_split: 0.5000000000259391, swing_split: 0.4966356815932597}
  - {side: right, position: [0.8, -0.089, 0.0], yaw: 0.0, swing_time: 2.520395395766716, transfer_time: 1.3978504777843515, transfer_split: 0.17161803476556073, swing_split: 0.49663610159777066}
  - {side: left, position: [1.2, 0.089, 0.0], yaw: 0.0, swing_time: 3.5705252000580967, transfer_time: 1.3978379139058381, transfer_split: 0.17161129221722682, swing_split: 0.375669395841273}
