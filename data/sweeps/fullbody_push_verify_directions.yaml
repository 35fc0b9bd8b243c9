# Full-body push sweep, the step adjustment variant of fullbody_push_variants.yaml in all 8
# directions with the bisection's check of monotonicity (docs/sweeps.md): bisection to 10 N in
# [0, 2000] N, then 5 forces 2 N apart below the result; a case where one of them falls is
# re-bisected below it and reported with max_push_n_monotone: false. 8 cases.
name: fullbody_push_verify_directions
kind: closed_loop
base_file: fullbody_push_base.yaml
parameters:
  variant:
    variants:
      step_adjustment: {controller: {step_adjustment: plan_inversion}}
  push.direction_deg: {from: 0, to: 315, step: 45}
bisection:
  name: max_push_n
  parameter: push.magnitude
  low: 0.0
  high: 2000.0
  tolerance: 10.0
  success: {field: fell, equals: false}
  fraction_of: capture_bound_push_n
  verify: {count: 5, spacing: 2.0}
