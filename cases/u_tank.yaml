# Still water in a U-tank (issue 14): a tank whose floor is a half circle of radius 0.3 m,
# with vertical sides, water 0.45 m deep at the bottom of the arc.  One wall, one row of
# wall particles following the arc by arc length.  Checks: every wall particle under
# water reads rho g (depth) at t = 2 s, and no fluid particle gets behind the curved row.
#
#   launch/run cases/u_tank.yaml                 # 2 ranks, 2 s of physical time
#   launch/run cases/u_tank.yaml --set particles.l0=0.005
name: u_tank
domain:
  lower: [-0.05, -0.05]
  upper: [0.65, 0.7]
particles:
  l0: 0.01
fluid:
  - lower: [0.0, 0.0]        # the bounding box of the water; the arc cuts its corners
    upper: [0.6, 0.45]
    fit_walls: true
walls:
  - type: path               # down the left side, round the floor, up the right side
    start: [0.0, 0.65]
    path:
      - line: [0.0, 0.3]
      - arc: {centre: [0.3, 0.3], sweep: 180}
      - line: [0.6, 0.65]
scheme:
  preset: improved
  # the pull of the 1 ms step at every step: still water stays still when dt_max is
  # lowered (docs/schemes.md, "The pull and the time step")
  gamma_step: 1.0e-3
time:
  end: 2.0
  courant: 0.2
  dt_max: 1.0e-3
output:
  interval: 0.1
probes:
  - name: A                  # the bottom of the arc
    position: [0.3, 0.0]
  - name: B                  # the arc 45 degrees up from the bottom
    position: [0.0878680, 0.0878680]
