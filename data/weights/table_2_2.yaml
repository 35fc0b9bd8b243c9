# Dissertation Table 2.2: DCM MPC controller weights (walking and push-recovery runs).
# Plain data; the same values are built in code by fmpc::mpc::table_2_2().
# The cinder-block run raises r_f to 100 (dissertation 2.6.2).
q_xi: 1.0e-4
q_f: 1.0e6
q_v: 100
q_fp: 5.0e-4
r_xi: 1.0e-3
r_f: 2.5
r_theta: 2.5
steps: 1
