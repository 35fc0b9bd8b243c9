# Figure 3.9 analog: the Figure 3.8 variants with angular momentum off and on, fast 0.5 m
# forward steps (0.70 s swing + 0.25 s transfer), plan-inversion step adjustment. Maximum
# recoverable 0.1 s mid-swing push every 30 degrees, bisection to 2 N (atlas_push_base.yaml).
# 4 variants x 2 x 12 directions = 96 cases.
name: fig3_9_angular_momentum
kind: closed_loop
base_file: atlas_push_base.yaml
parameters:
  variant:
    variants:
      feedback_only: {controller: {speed_up: none, step_adjustment: none}}
      speed_up: {controller: {speed_up: dynamics}}
      step_adjustment: {controller: {step_adjustment: plan_inversion}}
      speed_up_step_adjustment:
        controller: {speed_up: dynamics, step_adjustment: plan_inversion}
  controller.angular_momentum: [false, true]
  plan.step_length: [0.5]
  push.direction_deg: {from: 0, to: 330, step: 30}
bisection:
  name: max_push_n
  parameter: push.magnitude
  low: 0.0
  high: 4000.0
  tolerance: 2.0
  success: {field: fell, equals: false}
  fraction_of: capture_bound_push_n   # column max_push_n_fraction = max push / bound
