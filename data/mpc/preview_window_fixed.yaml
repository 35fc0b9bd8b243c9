# Figure 2.7 analog (docs/figures.md): one solve midway through the first swing of a 6 x 0.3 m
# walk with 1.5 s steps (1.125 s swing, 0.375 s double support), Table 2.2 weights (m = 1:
# only step 0 is adjusted). The window ends at the end of the double support after step m + 1
# (2.4.7, the default).
# `fmpc figures` solves it for several initial DCM offsets (--dcm-offset).
description: "6 x 0.3 m, 1.5 s steps, t0 = 0.875 s, Table 2.2 (m = 1); fixed-end window"
robot: escher
plan: {generator: straight_walking, steps: 6, step_length: 0.3, step_width: 0.25, swing_time: 1.125,
       transfer_time: 0.375, final_transfer_time: 0.375}
time: 0.875
mpc: {weights: table_2_2, preview_window: fixed_end}
