# Full-body push sweep: the maximum recoverable push of seven ICP feedback variants on the
# reduced-order simulator (the twin of fullbody_push_variants.yaml),
# five 0.3 m steps, a 0.1 s push from the middle of the swing of step 1, every 45 degrees;
# bisection on the force to 10 N in [0, 4000] N (the reduced-order runs recover more than the
# full body's 2000 N top), each as a fraction of the capturability bound.
# The speed-up variants allow swings down to 0.4 s, as in fullbody_push_variants.yaml; angular
# momentum alone and all three strategies combined come last, as there.
# 7 variants x 8 directions = 56 cases.
name: fullbody_push_variants_reduced
kind: closed_loop
base_file: fullbody_push_base_reduced.yaml
parameters:
  variant:
    variants:
      feedback_only: {controller: {angular_momentum: false, step_adjustment: none}}
      step_adjustment: {controller: {step_adjustment: plan_inversion}}
      step_adjustment_am: {controller: {step_adjustment: plan_inversion, angular_momentum: true}}
      speed_up:
        controller: {angular_momentum: false, step_adjustment: none, speed_up: dynamics,
                     min_swing_time: 0.4}
      speed_up_step_adjustment:
        controller: {step_adjustment: plan_inversion, speed_up: dynamics, min_swing_time: 0.4}
      angular_momentum: {controller: {angular_momentum: true, step_adjustment: none}}
      all:
        controller: {angular_momentum: true, step_adjustment: plan_inversion, speed_up: dynamics,
                     min_swing_time: 0.4}
  push.direction_deg: {from: 0, to: 315, step: 45}
bisection:
  name: max_push_n
  parameter: push.magnitude
  low: 0.0
  high: 4000.0
  tolerance: 10.0
  success: {field: fell, equals: false}
  fraction_of: capture_bound_push_n
