# Figure 3.8 analog: maximum recoverable push of the chapter 3 ICP feedback variants with
# plan-inversion step adjustment, on the Atlas-like robot in the reduced-order simulator.
# A 0.1 s push at the CoM starting at the middle of the swing of step 2 (the dissertation's
# "halfway through the step": we use the middle of the swing phase), every 30 degrees, stepping
# in place and with 0.5 m forward steps, fast steps (0.70 s swing + 0.25 s transfer) and slow
# steps (1.0 s + 1.0 s), minimum swing after speed-up 0.6 s. Bisection on the force to 2 N.
# 6 variants x 12 directions x 2 step lengths x 2 speeds = 288 cases.
name: fig3_8_push_variants
kind: closed_loop
base_file: atlas_push_base.yaml
parameters:
  variant:
    variants:
      feedback_only: {controller: {angular_momentum: false}}
      angular_momentum: {controller: {angular_momentum: true}}
      speed_up: {controller: {speed_up: dynamics}}
      step_adjustment: {controller: {step_adjustment: plan_inversion}}
      speed_up_step_adjustment:
        controller: {speed_up: dynamics, step_adjustment: plan_inversion}
      all:
        controller: {angular_momentum: true, speed_up: dynamics, step_adjustment: plan_inversion}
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
