# Dissertation Table 2.1, plan 2 (Figure 2.10): the plan 1 footsteps with R_f = 5 and m = 4
# (every step of the plan optimized). Read by `fmpc plan` (docs/mpc.md).
description: "Table 2.1 plan 2: 4 x 0.2 m, R_f = 5, m = 4"
robot: escher
plan: {generator: straight_walking, steps: 4, step_length: 0.2, step_width: 0.25, swing_time: 1.125,
       transfer_time: 0.375, final_transfer_time: 0.375}
mpc: {weights: "table_2_1:2"}
