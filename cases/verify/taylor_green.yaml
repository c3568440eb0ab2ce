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
time:
  end: 1.27
  dt_max: 0.001            # measured: 0.005 decays 29 % too fast at l0 = 0.02, 0.001 22 %
output:
  interval: 0.127
  probe_interval: 0.0127
monitors:
  - {name: ke, type: kinetic_energy}
