# Full-body push sweep subset with the bisection's check of monotonicity (docs/sweeps.md): the
# 3 ICP variants of fullbody_push_variants.yaml at 90 degrees (toward the stance foot), bisection
# to 10 N in [0, 2000] N, then 5 forces 2 N apart below the result; a case where one of them
# falls is re-bisected below it and reported with max_push_n_monotone: false. 3 cases.
name: fullbody_push_verify
kind: closed_loop
base_file: fullbody_push_base.yaml
parameters:
  variant:
    variants:
      feedback_only: {controller: {angular_momentum: false, step_adjustment: none}}
      step_adjustment: {controller: {step_adjustment: plan_inversion}}
      step_adjustment_am: {controller: {step_adjustment: plan_inversion, angular_momentum: true}}
  push.direction_deg: [90]
bisection:
  name: max_push_n
  parameter: push.magnitude
  low: 0.0
  high: 2000.0
  tolerance: 10.0
  success: {field: fell, equals: false}
  fraction_of: capture_bound_push_n
  verify: {count: 5, spacing: 2.0}
