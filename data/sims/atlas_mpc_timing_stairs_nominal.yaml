# Chapter 4 on uneven ground in the reduced-order loop: two 0.15 m stairs up, a landing, two
# down (data/timing/slow_stairs_0.15m.yaml), slow 2.5 s swing + 2.5 s transfer timing with the
# nominal durations; the stair touchdowns need 1.10 rad (up) and 1.35 rad (down) of knee bend.
# The _adjusted config walks the timing `fmpc timing data/timing/slow_stairs_0.15m.yaml
# --max-knee-bend 1.0 --step all --write-plans` chose. Atlas-like robot, reduced-order simulator.
# The chapter 2 DCM MPC, each step kept on its tread.
scenario: atlas_mpc_timing_stairs_nominal
robot: ../robots/atlas.yaml
plan: ../timing/slow_stairs_0.15m.yaml
controller:
  type: mpc
  weights: table_2_2     # Table 2.2, m = 1
  solve_period: 0.05
  solve_latency: 0.05
  dcm_prediction: true
  terrain_regions: true
  region_margin: 0.09
terrain: {type: stairs, x_start: 0.2, approach: 1.0, tread: 0.3, rise: 0.15, steps_up: 2, landing: 0.6,
          steps_down: 2}
