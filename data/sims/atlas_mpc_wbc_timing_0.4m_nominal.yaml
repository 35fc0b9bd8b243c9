# Chapter 4's Figure 4.5 experiment on the full body with the chapter 2 MPC: the MPC (Table 2.2,
# m = 1, 0.05 s solves) drives the whole-body controller (chapter 5, straight legs with the
# privileged configuration and toe-off) on the rigid-body Atlas-like humanoid: three 0.4 m
# steps of 2.5 s swing + 2.5 s
# transfer at the robot's stance width, nominal timing (data/timing/slow_0.4m_narrow.yaml).
# Run: fmpc sim data/sims/atlas_mpc_wbc_timing_0.4m_nominal.yaml --out DIR
scenario: atlas_mpc_wbc_timing_0.4m_nominal
robot: ../robots/atlas.urdf
reduced_model: atlas
plan: ../timing/slow_0.4m_narrow.yaml
controller:
  type: mpc
  weights: table_2_2
  solve_period: 0.05
  solve_latency: 0.0
  dcm_prediction: true
simulator:
  type: rigid_body
  integrator: semi_implicit
  fixed_step: 5.0e-5
  control_dt: 0.004
  latency: 0.0
  settle_time: 1.0
wbc:
  momentum_weight: 10000   # the MPC-driven configs realize the MPC's CMP (docs/closed_loop.md, "The MPC on the full body")
  dt: 0.001
  straight_legs: true
  toe_off: true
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
torque_limits: urdf
fall:
  base_height_fraction: 0.8
  tilt: 1.0
  stance_slip: 0.02
