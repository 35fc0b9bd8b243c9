# Figure 3.10 analog: dynamics-based (3.10-3.13) vs optimization-based (3.47-3.51) swing
# speed-up, with and without angular momentum, stepping in place with fast (0.70 + 0.25 s) and
# slow (1.0 + 1.0 s) steps, minimum swing 0.6 s. Maximum recoverable 0.1 s mid-swing push every
# 30 degrees, bisection to 2 N (atlas_push_base.yaml). 2 x 2 x 2 x 12 = 96 cases.
name: fig3_10_speed_up
kind: closed_loop
base_file: atlas_push_base.yaml
parameters:
  controller.speed_up: [dynamics, optimization]
  controller.angular_momentum: [false, true]
  speed:
    variants:
      fast: {plan: {swing_time: 0.7, transfer_time: 0.25}}
      slow: {plan: {swing_time: 1.0, transfer_time: 1.0}}
  push.direction_deg: {from: 0, to: 330, step: 30}
bisection:
  name: max_push_n
  parameter: push.magnitude
  low: 0.0
  high: 4000.0
  tolerance: 2.0
  success: {field: fell, equals: false}
  fraction_of: capture_bound_push_n   # column max_push_n_fraction = max push / bound
