# Start-up of plane Couette flow (Morris, Fox & Zhu 1997, eq. 22): the plate y = 0 fixed,
# the plate y = L = 1 mm moved at V0 = 1.25e-5 m/s from t = 0 (a wall velocity: its
# particles carry it but stay put), nu = 1e-6 m^2/s, periodic in x; steady u = V0 y / L.
# Reference profiles at t = 0.0225, 0.045, 0.1125, 0.225, 1 s:
# pmps/data/morris_1997_couette_startup_analytic.csv.
#
#   launch/run cases/verify/couette.yaml
#   launch/run cases/verify/couette.yaml --set particles.l0=2.5e-5   # finer
name: couette
domain:
  lower: [0.0, -0.0005]
  upper: [0.001, 0.0015]
  periodic: [true, false]
particles:
  l0: 5.0e-5
fluid:
  - lower: [0.0, 0.0]
    upper: [0.001, 0.001]
walls:
  - {type: polyline, points: [[0.0, 0.0], [0.001, 0.0]], fluid_side: left}
  - {type: polyline, points: [[0.001, 0.001], [0.0, 0.001]], fluid_side: left,
     velocity: [1.25e-5, 0.0]}
physics:
  density: 1000.0
  viscosity: 1.0e-6
  gravity: [0.0, 0.0]
scheme:
  preset: improved
  wall_model: dummy        # rows behind the plates fill the viscous term's support
  viscous_wall: mirrored   # no slip at the plates' surfaces, not at their wall rows
  regularisation: none     # a shift would carry a particle's velocity across the shear
  surface_rule: none       # no free surface: the PPE is solved up to a constant
  gamma: 0.0               # no pull to n0: the wall rows' lattice offset would drive a flow across
time:
  end: 1.0
  dt_max: 0.01
output:
  interval: 0.0225
  probe_interval: 0.0225
