# N-step capture margins (Koolen et al. 2012) of the LIPM for the Atlas-like robot's CoM height
# over step time, reach, foot radius and the CMP margin (how far angular momentum lets the CMP
# leave the foot); with a seeded Monte Carlo estimate of the capturable fraction of ICP offsets
# uniform on a 1 m disk, next to its closed form. 8 x 3 x 2 x 2 = 96 cases.
name: capturability_atlas
kind: capturability
base:
  com_height: 0.95       # data/robots/atlas.yaml
  max_steps: 4
  samples: 20000
  sample_radius: 1.0
parameters:
  min_step_time: {from: 0.25, to: 0.95, count: 8}
  max_step_length: [0.3, 0.5, 0.7]
  foot_radius: [0.0, 0.05]
  cmp_margin: [0.0, 0.06]
seeds: [1]
