# Adjusted by fmpc timing data/timing/slow_0.6m.yaml --max-knee-bend 0.6 --step all (QP loop, relinearized).
# Knee bend at each touchdown [rad], nominal timing: 1.340, 1.341, 1.349
# adjusted timing: 0.600, 0.600, 0.904
# transfer_split / swing_split: share of T_iniDS / T_iniSS (4.14) in each phase.
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 1.1909090909090918
final_transfer_split: 0.041984732824428043
steps:
  - {side: left, position: [0.6, 0.125, 0.0], yaw: 0.0, swing_time: 2.509565772382781, transfer_time: 2.4999955201466237, transfer_split: 0.5000000000005457, swing_split: 0.4984091557212337}
  - {side: right, position: [1.2, -0.125, 0.0], yaw: 0.0, swing_time: 2.5094866803829214, transfer_time: 1.2829614293117075, transfer_split: 0.10484602464987693, swing_split: 0.49840877424079444}
  - {side: left, position: [1.8, 0.125, 0.0], yaw: 0.0, swing_time: 4.107986429201468, transfer_time: 1.2829688824184091, transfer_split: 0.10485067836233923, swing_split: 0.33317188891717464}
