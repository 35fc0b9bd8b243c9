# Dissertation Table 2.1, plan 1 (Figure 2.9): 4 steps of 0.2 m, 1.5 s steps (1.125 s swing,
# 0.375 s double support, as in the walking runs of 2.6.2), the first m = 2 steps optimized,
# R_f = 10. Read by `fmpc plan` (docs/mpc.md).
description: "Table 2.1 plan 1: 4 x 0.2 m, R_f = 10, m = 2"
robot: escher
plan: {generator: straight_walking, steps: 4, step_length: 0.2, step_width: 0.25, swing_time: 1.125,
       transfer_time: 0.375, final_transfer_time: 0.375}
mpc: {weights: "table_2_1:1"}
