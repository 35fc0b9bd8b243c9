# Chapter 4 on uneven ground in the reduced-order loop: two 0.15 m stairs up, a landing, two
# down, the slow 2.5 s swing + 2.5 s transfer timing adjusted for at most 1.0 rad of knee bend
# (data/timing/slow_stairs_0.15m_knee1.yaml, written by `fmpc timing
# data/timing/slow_stairs_0.15m.yaml --max-knee-bend 1.0 --step all --write-plans`: 1.0 rad going
# up, 1.19 rad going down, the least the segment bounds allow). Atlas-like robot, reduced-order
# simulator.
# ICP feedback with plan-inversion step adjustment.
scenario: atlas_icp_timing_stairs_adjusted
robot: ../robots/atlas.yaml
plan: ../timing/slow_stairs_0.15m_knee1.yaml
controller:
  type: icp
  step_adjustment: plan_inversion
simulator:
  control_dt: 0.004
terrain: {type: stairs, x_start: 0.2, approach: 1.0, tread: 0.3, rise: 0.15, steps_up: 2, landing: 0.6,
          steps_down: 2}
