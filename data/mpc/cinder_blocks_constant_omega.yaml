# The solve of cinder_blocks.yaml with a constant ω = sqrt(g / z) of the robot (`omega: constant`,
# the time-invariant DCM): the contrast curve of the Figure 2.5 analog (`fmpc figures --only
# fig2_5_omega_height`), which draws both plan.json files. Read by `fmpc plan` (docs/mpc.md).
description: "cinder blocks, m = 2, constant omega"
robot: escher
plan: {generator: cinder_blocks, heights: [0.075, 0.15, 0.3, 0.225, 0.15, 0.0], step_length: 0.4,
       step_width: 0.25, swing_time: 1.875, transfer_time: 0.625, final_transfer_time: 1.0}
mpc: {weights: table_2_2, steps: 2, omega: constant}
time: 0.3
dcm_offset: [0.05, 0.0]
