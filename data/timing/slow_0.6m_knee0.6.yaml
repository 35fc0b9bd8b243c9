# Adjusted by fmpc timing data/timing/slow_0.6m.yaml --max-knee-bend 0.6 --step all (QP loop, relinearized).
# Knee bend at each touchdown [rad], nominal timing: 1.340, 1.341, 1.349
# adjusted timing: 0.600, 0.600, 0.904
# transfer_split / swing_split: share of T_iniDS / T_iniSS (4.14) in each phase.
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 1.190909090909092
final_transfer_split: 0.04198473282442804
steps:
  - {side: left, position: [0.6, 0.125, 0.0], yaw: 0.0, swing_time: 2.509565773083666, transfer_time: 2.499995520149896, transfer_split: 0.5, swing_split: 0.4984091558012053}
  - {side: right, position: [1.2, -0.125, 0.0], yaw: 0.0, swing_time: 2.5094866748077584, transfer_time: 1.2829614300636127, transfer_split: 0.104846024589187, swing_split: 0.49840877491810803}
  - {side: left, position: [1.8, 0.125, 0.0], yaw: 0.0, swing_time: 4.124792881013099, transfer_time: 1.2829688856604409, transfer_split: 0.10485067807163787, swing_split: 0.33233616989313297}
