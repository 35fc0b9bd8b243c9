# Chapter 4 (Figure 4.5's setting) in the reduced-order loop: three 0.6 m steps, the slow 2.5 s
# swing + 2.5 s transfer timing adjusted for at most 0.6 rad of knee bend at each touchdown of
# the MPC's own reference CoM (data/timing/slow_0.6m_mpc_knee0.6.yaml, written by `fmpc timing
# data/timing/slow_0.6m.yaml --max-knee-bend 0.6 --step all --reference mpc --write-plans`; the
# last touchdown reaches 1.07 rad only, its final transfer at its 2 x 0.05 s bound).
# Atlas-like robot, reduced-order simulator (not a full-body model).
# The chapter 2 DCM MPC.
scenario: atlas_mpc_timing_0.6m_mpc_adjusted
robot: ../robots/atlas.yaml
plan: ../timing/slow_0.6m_mpc_knee0.6.yaml
controller:
  type: mpc
  weights: table_2_2     # Table 2.2, m = 1
  solve_period: 0.05
  solve_latency: 0.05
  dcm_prediction: true
