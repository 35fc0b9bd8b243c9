# ESCHER-like reduced-order description, the numbers of dynamics::escher_like(). SI units, foot
# frame x forward, y left, origin at the ankle projected on the sole. Reach limits are for the
# next step relative to, and in the frame of, the stance foot, for a left step (a right step
# mirrors y).
name: escher
mass: 77.5                # kg
com_height: 0.925         # m, nominal CoM height above the sole
gravity: 9.81             # m/s^2
foot:
  length: 0.22            # m
  width: 0.12             # m
  # Sole extents about the ankle. The issue gives only the size; the sole is taken as centred.
  sole_x: [-0.11, 0.11]
  sole_y: [-0.06, 0.06]
  toe_point: [0.11, 0.0]  # toe-off contact point (front middle of the sole)
reach:
  x: [-0.25, 0.65]        # backward (negative) and forward limits
  y: [0.15, 0.45]         # minimum and maximum step width
cmp:
  max_outside_support: 0.10  # m, CMP at most this far outside the support polygon
