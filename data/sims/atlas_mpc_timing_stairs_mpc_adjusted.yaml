# Chapter 4 on uneven ground in the reduced-order loop: two 0.15 m stairs up, a landing, two
# down, the slow 2.5 s swing + 2.5 s transfer timing adjusted for at most 1.0 rad of knee bend
# at the touchdowns of the MPC's own reference CoM (data/timing/slow_stairs_0.15m_mpc_knee1.yaml,
# written by `fmpc timing data/timing/slow_stairs_0.15m.yaml --max-knee-bend 1.0 --step all
# --reference mpc --write-plans`: the MPC's reference already lands the stairs up at 0.98 rad;
# going down 1.20 rad, the least the segment bounds allow). Atlas-like robot, reduced-order
# simulator. The chapter 2 DCM MPC, each step kept on its tread.
scenario: atlas_mpc_timing_stairs_mpc_adjusted
robot: ../robots/atlas.yaml
plan: ../timing/slow_stairs_0.15m_mpc_knee1.yaml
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
