# Full-body push sweep: the maximum recoverable push of seven ICP feedback variants on the
# rigid-body simulator (whole-body controller),
# five 0.3 m steps, a 0.1 s push from the middle of the swing of step 1, every 45 degrees;
# bisection on the force to 10 N in [0, 2000] N, each as a fraction of the capturability bound.
# The speed-up variants (dynamics-based, 3.10-3.13) allow swings down to 0.4 s (the base's
# 0.6 s swing and the default min_swing_time 0.6 s would leave them no budget); the whole-body
# controller re-times its swing to the shortened touchdown. The last two are the remaining
# strategies of Figure 3.8: angular momentum alone (CMP up to the robot's cmp_margin, 0.06 m,
# outside the soles, footholds and timing of the plan) and all three combined (plan inversion's
# 0.15 m CMP margin); they come last so that the other cases keep their numbers.
# 7 variants x 8 directions = 56 cases.
name: fullbody_push_variants
kind: closed_loop
base_file: fullbody_push_base.yaml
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
  high: 2000.0
  tolerance: 10.0
  success: {field: fell, equals: false}
  fraction_of: capture_bound_push_n
