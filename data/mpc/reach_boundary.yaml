# Figure 2.6 analog (docs/figures.md): a turning walk (4 x 0.3 m, 0.25 rad per step, 1.5 s
# steps) solved midway through the first swing with the DCM 0.5 m ahead of and 0.3 m to the
# left of the plan's, Table 2.1 row 1 weights (m = 2). Step 0 (left, from the fixed initial
# right foot) and step 1 (right, from step 0, whose rotation is the piecewise-linear (c, s) of
# 2.32) both end on the boundary of their two-circle reach lenses (2.38). Read by `fmpc plan`.
description: "turning 4 x 0.3 m, 0.25 rad/step, t0 = 0.875 s, DCM offset (0.5, 0.3) m, Table 2.1 row 1"
robot: escher
plan: {generator: turning_walking, steps: 4, step_length: 0.3, step_width: 0.25,
       yaw_per_step: 0.25, swing_time: 1.125, transfer_time: 0.375, final_transfer_time: 0.375}
time: 0.875
dcm_offset: [0.5, 0.3]
mpc: {weights: "table_2_1:1"}
