# Atlas-like reduced-order description, the numbers of dynamics::atlas_like(). SI units, foot
# frame x forward, y left, origin at the ankle projected on the sole. Reach limits are for the
# next step relative to, and in the frame of, the stance foot, for a left step (a right step
# mirrors y).
name: atlas
mass: 156.0               # kg
com_height: 0.95          # m, nominal CoM height above the sole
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
