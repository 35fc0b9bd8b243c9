# Base scenario of the Figure 3.8-3.11 push sweeps (a `closed_loop` case: a `fmpc sim`
# configuration plus one `push`): the Atlas-like robot stepping in place in the reduced-order
# simulator with fast steps (0.70 s swing + 0.25 s transfer), the ICP feedback controller with
# a minimum swing of 0.6 s after speed-up, and a 0.1 s push at the CoM starting at the middle of
# the swing of step 2 (the dissertation's "halfway through the step" read as mid-swing).
# The sweeps vary the controller variant, the step length and timing, the push direction, and
# bisect on push.magnitude.
scenario: atlas_push
robot: ../robots/atlas.yaml
plan:
  generator: straight_walking
  steps: 6
  step_length: 0.0
  step_width: 0.25
  swing_time: 0.7
  transfer_time: 0.25
  final_transfer_time: 1.0
controller:
  type: icp
  min_swing_time: 0.6
simulator:
  type: reduced
  dt: 0.001
  control_dt: 0.004
  latency: 0.0
  settle_time: 1.0
push:
  magnitude: 0.0
  direction_deg: 0.0
  step: 2
  at: mid_swing
  duration: 0.1
