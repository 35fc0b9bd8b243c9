# Dissertation Table 2.1, plan 3 (Figure 2.11): 8 steps of 0.2 m turning 0.2 rad per step
# (1.6 rad in all), 1.5 s steps, R_f = 2, m = 8 (every step optimized). Read by `fmpc plan`.
description: "Table 2.1 plan 3: 8 x 0.2 m turning 0.2 rad/step, R_f = 2, m = 8"
robot: escher
plan: {generator: turning_walking, steps: 8, step_length: 0.2, step_width: 0.25, yaw_per_step: 0.2,
       swing_time: 1.125, transfer_time: 0.375, final_transfer_time: 0.375}
mpc: {weights: "table_2_1:3"}
