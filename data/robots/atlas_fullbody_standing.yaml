# The reduced model the full-body push sweep plans with (data/sweeps/fullbody_push_base.yaml):
# atlas.yaml with the CoM height of atlas.urdf standing in that config's initial posture
# (hip -0.3, knee 0.6, ankle -0.3 rad), which is what `reduced_model: atlas` becomes on the rigid
# body, so that the reduced-order comparison (fullbody_push_base_reduced.yaml) has the same ω,
# mass, soles, reach and CMP margins. Checked by tests/experiments/sweep_fullbody_test.cpp.
# Otherwise the numbers of dynamics::atlas_like(). SI units, foot frame x forward, y left,
# origin at the ankle projected on the sole. Reach limits are for the next step relative to,
# and in the frame of, the stance foot, for a left step (a right step mirrors y).
name: atlas_fullbody_standing
mass: 156.0               # kg
com_height: 0.98778       # m (see above)
gravity: 9.81             # m/s^2
foot:
  length: 0.26            # m, nominal (the sole extents below span 0.261 m)
  width: 0.13             # m
  sole_x: [-0.088, 0.173] # heel and toe about the ankle
  sole_y: [-0.065, 0.065]
  toe_point: [0.173, 0.0] # toe-off contact point (front middle of the sole)
leg:
  thigh: 0.374            # m, hip to knee
  shank: 0.422            # m, knee to ankle
  ankle_height: 0.0765    # m, ankle above the sole
  hip_half_width: 0.089   # m, lateral offset of each hip from the pelvis centre
reach:
  x: [-0.30, 0.70]        # backward <= 0.3 m, forward <= 0.7 m
  y: [0.15, 0.55]         # minimum and maximum step width
cmp:
  max_outside_support: 0.06                 # m, simple ICP feedback variant
  max_outside_support_plan_inversion: 0.15  # m, plan-inversion variant
