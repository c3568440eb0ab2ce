# Elliptical drop (Monaghan 1994; Colagrossi & Landrini 2003): an inviscid disc of water,
# R = 1 m, no gravity, no walls, starting with the strain u = A0 x, v = -A0 y (A0 = 100
# 1/s).  It stretches into an ellipse of semi-axes a(t), b(t) with a b = R^2, the pressure
# p0(t) (1 - x^2/a^2 - y^2/b^2) inside; reference to tau = A0 t = 1:
# pmps/data/monaghan_1994_elliptical_drop_analytic.csv.  Run to tau = 0.76 (t = 7.6 ms).
#
#   launch/run cases/verify/elliptical_drop.yaml
#   launch/run cases/verify/elliptical_drop.yaml --set particles.l0=0.0125   # finer
name: elliptical_drop
domain:
  lower: [-2.5, -1.5]
  upper: [2.5, 1.5]
particles:
  l0: 0.025
fluid:
  - type: ellipse
    centre: [0.0, 0.0]
    radii: [1.0, 1.0]
    velocity_gradient: [[100.0, 0.0], [0.0, -100.0]]
physics:
  density: 1000.0
  viscosity: 0.0
  gravity: [0.0, 0.0]
scheme:
  preset: improved
  # a strained lattice reads as compressed (its n grows), so the density sources push the
  # drop apart (a b +28 % by tau = 0.76, docs/verification.md): here the PPE's source is
  # the velocity's divergence, exact for a linear field on any arrangement, with no pull
  # to n0, and a gradient that is exact for a linear pressure
  source: div+relax
  alpha: 1.0
  gamma: 0.0
  divergence: corrected
  gradient: consistent
  gradient_min_det: 0.3     # the rows under the surface corrected too
  re_n: 3.1                 # at a/R = 1.9 the lattice is 1.9 l0 apart along x
  surface_asymmetry: 0.2    # the strained surface keeps its P = 0 rows
time:
  end: 0.0076
output:
  interval: 0.00076
  probe_interval: 0.0
