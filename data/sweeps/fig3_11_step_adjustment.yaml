# Figure 3.11 analog: simple (3.22-3.29, CMP within 0.06 m of the support polygon) vs
# plan-inversion (3.14-3.21) step adjustment, both with angular momentum, stepping in place and
# with 0.5 m forward steps, fast (0.70 + 0.25 s) and slow (1.0 + 1.0 s) steps. Maximum
# recoverable 0.1 s mid-swing push every 30 degrees, bisection to 2 N (atlas_push_base.yaml).
# 2 x 2 x 2 x 12 = 96 cases.
name: fig3_11_step_adjustment
kind: closed_loop
base_file: atlas_push_base.yaml
parameters:
  variant:
    variants:
      simple:
        controller: {angular_momentum: true, step_adjustment: simple, cmp_expand: 0.06}
      plan_inversion:
        controller: {angular_momentum: true, step_adjustment: plan_inversion}
  speed:
    variants:
      fast: {plan: {swing_time: 0.7, transfer_time: 0.25}}
      slow: {plan: {swing_time: 1.0, transfer_time: 1.0}}
  plan.step_length: [0.0, 0.5]
  push.direction_deg: {from: 0, to: 330, step: 30}
bisection:
  name: max_push_n
  parameter: push.magnitude
  low: 0.0
  high: 4000.0
  tolerance: 2.0
  success: {field: fell, equals: false}
  fraction_of: capture_bound_push_n   # column max_push_n_fraction = max push / bound
