# Table 2.1 plan 1 (Figure 2.9) with the step positions held on the plan: R_f = 1e6 instead of
# 10, so moving a step by 1 mm costs 0.5 (the plan's whole cost is about 1e-2) and the optimum
# keeps every step within a few micrometres of its nominal position. Drawn against plan_1.yaml
# (steps free) by `fmpc figures --only fig2_9_step_adjustment` (docs/figures.md).
description: "Table 2.1 plan 1 with the steps fixed (R_f = 1e6)"
robot: escher
plan: {generator: straight_walking, steps: 4, step_length: 0.2, step_width: 0.25, swing_time: 1.125,
       transfer_time: 0.375, final_transfer_time: 0.375}
mpc: {weights: "table_2_1:1", r_f: 1.0e6}
