# Taylor-Green vortex (Taylor & Green 1937), Re = U L / nu = 100 with L = U = 1: periodic
# in both axes, no free surface, no walls.  Exact: the kinetic energy decays as
# exp(-4 nu k^2 t), k = 2 pi / L (one decay time: t = 1 / (8 pi^2 nu) = 1.27 s).
# The PPE has no P = 0 row: it is solved up to a constant (PETSc's null space).
#
#   launch/run cases/verify/taylor_green.yaml
#   launch/run cases/verify/taylor_green.yaml --set scheme.regularisation=none   # unshifted
name: taylor_green
domain:
  lower: [0.0, 0.0]
  upper: [1.0, 1.0]
  periodic: [true, true]
particles:
  l0: 0.02
fluid:
  - lower: [0.0, 0.0]
    upper: [1.0, 1.0]
    taylor_green: 1.0
physics:
  density: 1000.0
  viscosity: 0.01
  gravity: [0.0, 0.0]
scheme:
  preset: improved
  surface_rule: none       # no free surface anywhere
  # the lattice strained near the stagnation points reads as compressed to a density
  # source (rate +23 % with the preset, docs/verification.md): the velocity's divergence,
  # exact for a linear field on any arrangement, half of it each step, no pull to n0, a
  # gradient exact for a linear pressure, and shifting strong enough to keep the lattice
  # from collapsing at the stagnation points
  source: div+relax
  alpha: 0.5
  gamma: 0.0
  divergence: corrected
  gradient: consistent
  re_n: 3.1
  shifting_coefficient: 0.2
time:
  end: 1.27
  dt_max: 0.001
output:
  interval: 0.127
  probe_interval: 0.0127
monitors:
  - {name: ke, type: kinetic_energy}
