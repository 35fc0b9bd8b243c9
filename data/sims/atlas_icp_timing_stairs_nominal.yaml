# Chapter 4 on uneven ground in the reduced-order loop: two 0.15 m stairs up, a landing, two
# down (data/timing/slow_stairs_0.15m.yaml), slow 2.5 s swing + 2.5 s transfer timing with the
# nominal durations; the stair touchdowns need 1.10 rad (up) and 1.35 rad (down) of knee bend.
# The _adjusted config walks the timing `fmpc timing data/timing/slow_stairs_0.15m.yaml
# --max-knee-bend 1.0 --step all --write-plans` chose. Atlas-like robot, reduced-order simulator.
# ICP feedback with plan-inversion step adjustment.
scenario: atlas_icp_timing_stairs_nominal
robot: ../robots/atlas.yaml
plan: ../timing/slow_stairs_0.15m.yaml
controller:
  type: icp
  step_adjustment: plan_inversion
simulator:
  control_dt: 0.004
terrain: {type: stairs, x_start: 0.2, approach: 1.0, tread: 0.3, rise: 0.15, steps_up: 2, landing: 0.6,
          steps_down: 2}
