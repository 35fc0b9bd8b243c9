# The chapter 2 footstep MPC driving the chapter 5 whole-body controller on the rigid-body
# Atlas-like humanoid: the MPC (m = 1, Table 2.2 weights, a solve every 0.05 s) gives the CMP
# and the footholds at 250 Hz, the whole-body controller (1 kHz, straight legs, toe-off) the
# joint torques, the rigid-body simulator (semi-implicit, 5e-5 s) the motion. Ten 0.4 m steps
# of 1.1 s (0.7 s swing, 0.4 s transfer). docs/closed_loop.md, docs/mpc.md, docs/wbc.md.
# Run: fmpc sim data/sims/atlas_mpc_wbc_walk.yaml --out DIR
scenario: atlas_mpc_wbc_walk
robot: data/robots/atlas.urdf
reduced_model: atlas
plan:
  generator: straight_walking
  steps: 10
  step_length: 0.4
  step_width: 0.178
  swing_time: 0.7
  transfer_time: 0.4
  final_transfer_time: 0.6
controller:
  type: mpc
  weights: table_2_2     # Q_xi 1e-4, Q_f 1e6, Q_v 100, Q_fp 5e-4, R_xi 1e-3, R_f 2.5, m = 1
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
torque_limits: urdf
fall:
  base_height_fraction: 0.8
  tilt: 1.0
  stance_slip: 0.02
