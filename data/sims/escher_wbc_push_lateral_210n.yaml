# Figures 2.17 and 2.19 on the full body: escher_wbc_walk.yaml pushed 210 N lateral for 0.1 s
# midway through the third step's swing (a left swing; +y is outward), recovered by the MPC's
# step adjustment through the whole-body controller. The dissertation's ESCHER moved the step
# 14.0 cm. docs/closed_loop.md.
# Angular momentum as in the dissertation's runs (Figures 2.19, 2.23): the MPC's CMP may leave
# the support by the robot's cmp_margin (0.10 m, the default), which the whole-body
# controller realizes by turning the upper body (momentum_weight below).
# Here the pushed step moves 19.9 cm (+0.1, +19.9).
# Run: fmpc sim data/sims/escher_wbc_push_lateral_210n.yaml --out DIR
scenario: escher_wbc_push_lateral_210n
robot: data/robots/escher.urdf
reduced_model: escher
plan: {generator: straight_walking, steps: 6, step_length: 0.3, step_width: 0.18, swing_time: 1.125,
       transfer_time: 0.375, final_transfer_time: 0.5}
controller:
  type: mpc
  weights: table_2_2     # Q_xi 1e-4, Q_f 1e6, Q_v 100, Q_fp 5e-4, R_xi 1e-3, R_f 2.5, R_theta 2.5, m = 1
  solve_period: 0.05     # a solve every 0.05 s ...
  solve_latency: 0.05    # ... taking effect 0.05 s later, as in the reduced-order configs
  dcm_prediction: true
simulator:
  type: rigid_body
  integrator: semi_implicit
  fixed_step: 5.0e-5
  control_dt: 0.004
  latency: 0.0
  settle_time: 1.0
wbc:
  dt: 0.001
  straight_legs: true
  toe_off: true
  # The linear momentum rate of 5.6-5.8 (the MPC's CMP) weighted 1e4, far above the stance
  # feet's 100, the swing foot's 20 and the pelvis's 5: at the default 10 the QP traded the CMP
  # for the foot tasks at the end of every swing, the DCM drifted ahead and the MPC moved the
  # steps to catch it; at 1e3 it still kept the CMP near the foot where the MPC asks for it
  # outside (the angular momentum of Figure 2.23 comes from turning the upper body, which the
  # pelvis and chest tasks resist). docs/closed_loop.md, "The MPC on the full body".
  momentum_weight: 10000
initial:
  posture:
    l_leg_hpy: -0.3
    l_leg_kny: 0.6
    l_leg_aky: -0.3
    r_leg_hpy: -0.3
    r_leg_kny: 0.6
    r_leg_aky: -0.3
    l_arm_shx: -1.2
    r_arm_shx: 1.2
pushes:
  - {force: [0, 210], step: 2, at: mid_swing, duration: 0.1}
torque_limits: urdf
fall:
  base_height_fraction: 0.8
  tilt: 1.0
  stance_slip: 0.02
