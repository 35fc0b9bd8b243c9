# Dissertation Table 2.1: DCM MPC planner weights (plain data; read by experiments/, never by mpc/).
# Q_xi weighs the DCM velocity and R_xi the DCM acceleration (Appendix B reading, ERRATA 2.25 vs 2.50).
# The same values are built in code by fmpc::mpc::table_2_1(row).
plans:
  - plan: 1
    q_xi: 1.0e-2
    q_f: 1.0e6
    q_v: 100
    q_fp: 5.0e-4
    r_xi: 5.0e-2
    r_f: 10
    r_theta: 2.5
    steps: 2
  - plan: 2
    q_xi: 1.0e-2
    q_f: 1.0e6
    q_v: 100
    q_fp: 5.0e-4
    r_xi: 5.0e-2
    r_f: 5
    r_theta: 2.5
    steps: 4
  - plan: 3
    q_xi: 1.0e-2
    q_f: 1.0e6
    q_v: 100
    q_fp: 5.0e-4
    r_xi: 5.0e-2
    r_f: 2
    r_theta: 2.5
    steps: 8
