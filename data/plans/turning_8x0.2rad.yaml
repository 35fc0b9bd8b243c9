# 8 steps of 0.2 m, turning 0.2 rad per step, feet 0.25 m apart: the walk of the plan-icp
# figures.
# Written by save_plan from dynamics::turning_walking(8, 0.2, 0.25, 0.2).
# Default timing: swing 0.6 s, transfer 0.2 s, final transfer 0.2 s, left foot first.
initial_left: {position: [0.0, 0.125, 0.0], yaw: 0.0}
initial_right: {position: [0.0, -0.125, 0.0], yaw: 0.0}
final_transfer_time: 0.2
steps:
  - {side: left, position: [0.1711796492188657, 0.16224218838916746, 0.0], yaw: 0.2, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [0.42890280715740664, 0.002484910370381732, 0.0], yaw: 0.4, swing_time: 0.6, transfer_time: 0.2}
  - {side: left, position: [0.47471232817638154, 0.33371298116345927, 0.0], yaw: 0.6000000000000001, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [0.7743034905826345, 0.2869289088112584, 0.0], yaw: 0.8, swing_time: 0.6, transfer_time: 0.2}
  - {side: left, position: [0.687510567292835, 0.6098492326747509, 0.0], yaw: 1.0, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [0.9816708770350602, 0.6834245423250944, 0.0], yaw: 1.2, swing_time: 0.6, transfer_time: 0.2}
  - {side: left, position: [0.7759782036206475, 0.9470551004949007, 0.0], yaw: 1.4, swing_time: 0.6, transfer_time: 0.2}
  - {side: right, position: [1.0182662157891353, 1.1293738685283328, 0.0], yaw: 1.5999999999999999, swing_time: 0.6, transfer_time: 0.2}
