# Full-body push sweep: the maximum recoverable push of three ICP feedback variants on the
# rigid-body simulator (whole-body controller),
# five 0.3 m steps, a 0.1 s push from the middle of the swing of step 1, every 45 degrees;
# bisection on the force to 10 N in [0, 2000] N, each as a fraction of the capturability bound.
# The swing speed-up is left out: the whole-body controller does not follow a shortened swing
# (docs/sweeps.md). 3 variants x 8 directions = 24 cases.
name: fullbody_push_variants
kind: closed_loop
base_file: fullbody_push_base.yaml
parameters:
  variant:
    variants:
      feedback_only: {controller: {angular_momentum: false, step_adjustment: none}}
      step_adjustment: {controller: {step_adjustment: plan_inversion}}
      step_adjustment_am: {controller: {step_adjustment: plan_inversion, angular_momentum: true}}
  push.direction_deg: {from: 0, to: 315, step: 45}
bisection:
  name: max_push_n
  parameter: push.magnitude
  low: 0.0
  high: 2000.0
  tolerance: 10.0
  success: {field: fell, equals: false}
  fraction_of: capture_bound_push_n
