# One MPC solve over the cinder-block plan of data/sims/escher_mpc_cinder_blocks.yaml (heights
# +0.075, +0.075, +0.15, -0.075, -0.075, -0.15 m, 2.5 s steps), m = 2, started 0.3 s into the
# first transfer with the DCM 5 cm ahead: plan.json's omega and com_height show ω(t) of the
# height plan (2.11) that the solve used. Read by `fmpc plan` (docs/mpc.md).
description: "cinder blocks, m = 2, omega(t) of the height plan"
robot: escher
plan: {generator: cinder_blocks, heights: [0.075, 0.15, 0.3, 0.225, 0.15, 0.0], step_length: 0.4,
       step_width: 0.25, swing_time: 1.875, transfer_time: 0.625, final_transfer_time: 1.0}
mpc: {weights: table_2_2, steps: 2}
time: 0.3
dcm_offset: [0.05, 0.0]
