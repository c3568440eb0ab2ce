# Hydrostatic tank (method.md section 7, case 1): water 0.3 m deep at rest in a tank
# 0.6 m wide.  Check: probe A at the middle of the floor reads rho g H = 2943 Pa.
#
#   launch/run cases/hydrostatic.yaml                  # 2 ranks, 2 s of physical time
#   launch/run -n 1 cases/hydrostatic.yaml --set particles.l0=0.005
#
# This is the ORIGINAL Koshizuka-Oka scheme (classic kernel, dummy wall rows, n0 source,
# original gradient, single-radius surface rule) with the three safeguards method.md
# section 8 shows it needs: source relaxation 0.2, negative-pressure clamp, collisions.
name: hydrostatic
domain:
  lower: [-0.06, -0.06]
  upper: [0.66, 0.5]
particles:
  l0: 0.01
fluid:
  - lower: [0.0, 0.0]
    upper: [0.6, 0.3]
walls:
  - type: rectangle        # wall surfaces x = 0, x = 0.6, y = 0; open at the top
    lower: [0.0, 0.0]
    upper: [0.6, 0.4]
    open_top: true
physics:
  density: 1000.0
  viscosity: 1.0e-6
  gravity: [0.0, -9.81]
scheme:
  kernel: mps
  re_n: 2.1
  re_lap: 4.0
  wall_model: dummy
  source: original
  relaxation: 0.2
  surface_beta: 0.97
  gradient: original
  clamp_negative: true
  collision: true
  collision_distance: 0.5
  restitution: 0.2
time:
  end: 2.0
  courant: 0.2
  dt_max: 1.0e-3
output:
  interval: 0.1
probes:
  - name: A
    position: [0.3, 0.0]   # middle of the floor surface
